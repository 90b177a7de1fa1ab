"""../shared/data, the large models that do not ship in luxel.data (the README there gives
their origin and licence): found beside the repository, or beside any folder above it (a
git worktree's), so tests that need them run wherever the checkout is, and skip when it
is absent."""

from pathlib import Path

import pytest

_HERE = Path(__file__).resolve()

#: The folder: the first shared/data (with its README) beside a folder above this one,
#: else where it would be beside the repository (then it does not exist).
DATA = next((p / "shared" / "data" for p in _HERE.parents
             if (p / "shared" / "data" / "README.md").is_file()),
            _HERE.parents[2].parent / "shared" / "data")

needs_data = pytest.mark.skipif(
    not DATA.is_dir(), reason="../shared/data (the models that do not ship in luxel.data: the "
    "dragon, Suzanne, the cube) not found beside the repository")
