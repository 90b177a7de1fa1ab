"""Golden images: every example in examples/, rendered small, against the PNGs in
tests/golden/.

Each example's header says how it is meant to be rendered (its `luxel render
examples/NAME.yaml ...` lines). For each renderer those lines use, the first such line is
rendered here as `luxel render` renders it (its camera, shading, samples, shadows, edges,
frame, ...) at GOLDEN_SIZE (96x72) and compared with tests/golden/NAME-RENDERER.png: at
least 99.9 % of the pixels must be within 2/255 in every channel; the message gives the
worst pixel and how many are outside. So a change that alters any example's picture fails
here, while a last-bit difference of floating point (another CPU, another LLVM) does not.

After a change that is meant to alter pictures, look at the new ones and regenerate:

    LUXEL_UPDATE_GOLDEN=1 python -m pytest tests/test_golden.py

which writes every golden PNG afresh (the tests then pass, saying they wrote them) — commit
tests/golden/ with the change. A golden PNG that is missing fails the test, saying how to
make it.
"""

import os
import shlex
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from luxel import cli

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
GOLDEN = Path(__file__).resolve().parent / "golden"
GOLDEN_SIZE = (96, 72)
TOLERANCE = 2            # levels of 255, per channel
SHARE = 0.999            # of the pixels, at least, within TOLERANCE
UPDATE = os.environ.get("LUXEL_UPDATE_GOLDEN") == "1"

#: Options of a header line that are not the picture's: size and file are the test's own.
_NOT_THE_PICTURE = {"-o", "--output", "--width", "--height"}


def _header_renders(path):
    """{renderer: the first header line's `luxel render` arguments (after the scene),
    without its size and output} of an example."""
    found = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        text = line.lstrip("# ").split("#")[0].strip()
        if not text.startswith(f"luxel render examples/{path.name}"):
            continue
        args, words = [], shlex.split(text)[3:]
        while words:
            word = words.pop(0)
            if word in _NOT_THE_PICTURE:
                words.pop(0)
            else:
                args.append(word)
        renderer = args[args.index("--renderer") + 1] if "--renderer" in args else "raster"
        found.setdefault(renderer, args)
    return found


CASES = [(path, renderer, args) for path in EXAMPLES
         for renderer, args in _header_renders(path).items()]


def test_every_example_has_a_golden_render():
    assert {path for path, _, _ in CASES} == set(EXAMPLES)


def _render(path, args, out):
    width, height = GOLDEN_SIZE
    result = CliRunner().invoke(cli.main, ["render", str(path), *args, "--width", str(width),
                                           "--height", str(height), "-o", str(out)])
    assert result.exit_code == 0, result.output
    with Image.open(out) as image:
        return np.asarray(image.convert("RGB"))


def compare(got, want):
    """(share of pixels within TOLERANCE in every channel, the worst channel difference,
    its pixel (row, column)) of two uint8 images of one size."""
    diff = np.abs(got.astype(np.int16) - want.astype(np.int16)).max(axis=2)
    worst = np.unravel_index(np.argmax(diff), diff.shape)
    return float((diff <= TOLERANCE).mean()), int(diff[worst]), tuple(int(i) for i in worst)


@pytest.mark.parametrize("path, renderer, args", CASES,
                         ids=[f"{p.stem}-{r}" for p, r, _ in CASES])
def test_example_matches_its_golden_image(path, renderer, args, tmp_path):
    golden = GOLDEN / f"{path.stem}-{renderer}.png"
    got = _render(path, args, tmp_path / "got.png")
    if UPDATE:
        GOLDEN.mkdir(exist_ok=True)
        Image.fromarray(got).save(golden)
        return
    assert golden.is_file(), (f"no golden image {golden.name}: make it with "
                              f"LUXEL_UPDATE_GOLDEN=1 python -m pytest tests/test_golden.py")
    with Image.open(golden) as image:
        want = np.asarray(image.convert("RGB"))
    assert got.shape == want.shape, f"{golden.name}: {got.shape} against {want.shape}"
    share, worst, where = compare(got, want)
    assert share >= SHARE, (
        f"{golden.name} ({' '.join(args) or 'default options'}): {100 * share:.2f} % of the "
        f"pixels within {TOLERANCE}/255, {SHARE:.1%} needed; worst {worst}/255 at row "
        f"{where[0]}, column {where[1]}. If the change is meant, regenerate: "
        f"LUXEL_UPDATE_GOLDEN=1 python -m pytest tests/test_golden.py")


def test_compare_counts_what_differs():
    """The comparison itself, by hand: one pixel 3 levels off in one channel, another 2."""
    a = np.zeros((4, 5, 3), np.uint8)
    b = a.copy()
    b[1, 2, 0] = 3
    b[3, 4, 2] = 2
    share, worst, where = compare(b, a)
    assert (share, worst, where) == (19 / 20, 3, (1, 2))
