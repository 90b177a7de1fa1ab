"""The test suite's shared set-up: `helpers` (tests/helpers/) is importable from every test
module whatever pytest's --import-mode (the default, prepend, puts this folder on sys.path
itself; importlib does not)."""

import sys
from pathlib import Path

HERE = str(Path(__file__).resolve().parent)
if HERE not in sys.path:
    sys.path.insert(0, HERE)
