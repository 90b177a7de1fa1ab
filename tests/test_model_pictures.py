"""scripts/model_pictures.py regenerates every picture docs/model.md shows (here at a small
size), and the guide shows every picture it makes."""

import importlib.util
import re
from pathlib import Path

import pytest
from PIL import Image

pytest.importorskip("matplotlib")

ROOT = Path(__file__).resolve().parents[1]


def test_the_script_makes_every_picture_of_the_guide(tmp_path):
    spec = importlib.util.spec_from_file_location("model_pictures",
                                                  ROOT / "scripts" / "model_pictures.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    written = script.main(["--size", "48", "--out", str(tmp_path), "--dpi", "40"])
    shown = re.findall(r"\]\(model/([^)]+\.png)\)", (ROOT / "docs" / "model.md").read_text())
    assert sorted(set(shown)) == sorted(written)
    for name in written:
        with Image.open(tmp_path / name) as im:
            assert im.size[0] > 40 and im.size[1] > 40
    committed = sorted(p.name for p in (ROOT / "docs" / "model").glob("*.png"))
    assert committed == sorted(written)  # the guide's own copies, at full size
