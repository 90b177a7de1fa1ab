"""The source's layout (issue 22): one concept per module, none past 500 lines."""

from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "luxel"
MAX_LINES = 500


def test_no_module_is_longer_than_500_lines():
    long = {str(p.relative_to(SRC)): n for p in SRC.rglob("*.py")
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    assert not long, f"split these modules: {long}"
