"""Banded rendering (luxel.render.render_bands, render(rows=...)): a frame rendered as bands
of rows is bit for bit the whole frame's, for the rasterizer (every shading mode's step,
multisampling, shadow maps, textures, clipping, edges) and the ray tracer (jittered
samples, mirrors); the PNG is encoded as the bands come; the CLI bands large frames by
itself, and the memory estimate counts one band.

The reference is the whole-frame render (lx.render), which the rest of the suite checks
against hand-worked equations, Mesa and POV-Ray. A real 16384 x 16384 run under a 4 GB
address-space limit (about 80 s on 2 busy cores) runs only with LUXEL_LONG_TESTS=1;
benchmarks/tiles.py measures its time and peak memory.
"""

import importlib
import os
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import luxel as lx
from luxel import image
from luxel.cli import pick_camera

render_module = importlib.import_module("luxel.render")
EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _scene(name):
    scene = lx.Scene.from_file(EXAMPLES / name)
    return scene, pick_camera(scene, name, None)[1]


def _assert_bands_are_the_frame(scene, camera, width, height, rows, **options):
    whole = lx.render(scene, camera, width, height, **options)
    bands = list(lx.render_bands(scene, camera, width, height, rows=rows, **options))
    assert [first for first, _ in bands] == list(range(0, height, rows))
    assert all(f.height == min(rows, height - first) for first, f in bands)
    for name in ("color", "depth", "face_id", "coverage"):
        if getattr(whole, name) is None:
            continue
        joined = np.concatenate([getattr(f, name) for _, f in bands])
        assert np.array_equal(joined, getattr(whole, name)), name
    # some band boundary runs through a triangle: one face on both sides of it
    face = whole.face_id
    assert any(np.intersect1d(face[k - 1][face[k - 1] >= 0], face[k]).size
               for k in range(rows, height, rows))
    return whole


@pytest.mark.parametrize("example, options", [
    ("mirror_sphere.yaml", dict(edges=True)),         # phong, a checker texture, clipping
    ("bunny_shadows.yaml", dict(shading="gouraud", samples=4, shadows=True)),
    ("mirror_sphere.yaml", dict(shading="flat")),
], ids=["phong-edges", "gouraud-msaa-shadows", "flat"])
def test_raster_bands_are_the_whole_frame(example, options):
    scene, camera = _scene(example)
    _assert_bands_are_the_frame(scene, camera, 48, 37, 7, **options)


def test_ray_traced_bands_are_the_whole_frame():
    scene, camera = _scene("mirror_sphere.yaml")
    _assert_bands_are_the_frame(scene, camera, 32, 23, 5, renderer="raytrace", samples=4)


def test_one_band_by_rows_and_bad_rows():
    scene, camera = _scene("mirror_sphere.yaml")
    whole = lx.render(scene, camera, 40, 30)
    part = lx.render(scene, camera, 40, 30, rows=(11, 19))
    assert np.array_equal(part.color, whole.color[11:19])
    for rows in ((5, 5), (-1, 3), (0, 31), "ab"):
        with pytest.raises(lx.LuxelError, match="rows must be"):
            lx.render(scene, camera, 40, 30, rows=rows)
    with pytest.raises(lx.LuxelError, match="render_bands: .*unexpected keyword"):
        next(lx.render_bands(scene, camera, 40, 30, colour="red"))


def test_png_from_bands_is_the_frames_png(tmp_path, monkeypatch):
    monkeypatch.setattr(image, "BAND_ROWS", 4)        # bands split again by the encoder
    scene, camera = _scene("mirror_sphere.yaml")
    whole = lx.render(scene, camera, 40, 30)
    blocks = (f.to_uint8(True) for _, f in lx.render_bands(scene, camera, 40, 30, rows=9))
    image.save_png_bands(tmp_path / "bands.png", 30, 40, blocks)
    with Image.open(tmp_path / "bands.png") as im:
        assert np.array_equal(np.asarray(im), whole.to_uint8(True))
    with pytest.raises(lx.LuxelError, match="bands held 9 rows"):
        image.save_png_bands(tmp_path / "short.png", 30, 40, [whole.to_uint8()[:9]])
    assert not list(tmp_path.glob(".short*")) and not (tmp_path / "short.png").exists()


def test_band_rows_and_the_memory_estimate_of_a_banded_frame(monkeypatch):
    rows = render_module.band_rows(16384, 16384)
    assert rows % 16 == 0 and 16384 * rows * 24 <= render_module.BAND_BYTES
    whole = render_module.frame_bytes(16384, 16384)
    banded = render_module.frame_bytes(16384, 16384, rows=rows)
    assert whole > 6 << 30 and banded < 1 << 30
    assert render_module.band_rows(100, 50) == 50               # a small frame: one band
    # refused only when one band does not fit, and the message says it was banded
    monkeypatch.setattr(render_module, "available_memory", lambda: (banded - 1, "a test"))
    scene, camera = _scene("mirror_sphere.yaml")
    with pytest.raises(lx.LuxelError, match=rf"16384x16384 frame in bands of {rows} rows "
                                            r"needs about .*\(a test\)"):
        next(lx.render_bands(scene, camera, 16384, 16384))
    monkeypatch.setattr(render_module, "available_memory", lambda: (banded + (16 << 20), "x"))
    monkeypatch.setattr(render_module, "run_bands", lambda job, bands, progress: iter(bands))
    assert next(lx.render_bands(scene, camera, 16384, 16384)) == (0, rows)


def test_cli_bands_a_large_png_by_itself(tmp_path, monkeypatch):
    """Above image.BANDED_PIXELS (made small here) `luxel render` renders in bands and
    writes them as they come: the same pixels as the frame in one piece."""
    from click.testing import CliRunner

    from luxel import cli

    scene = str(EXAMPLES / "mirror_sphere.yaml")
    args = ["--width", "40", "--height", "30", "--srgb"]
    runner = CliRunner()
    result = runner.invoke(cli.main, ["render", scene, "-o", str(tmp_path / "one.png"), *args])
    assert result.exit_code == 0, result.output
    monkeypatch.setattr(image, "BANDED_PIXELS", 1000)
    monkeypatch.setattr(render_module, "BAND_BYTES", 40 * 16 * 24)      # bands of 16 rows
    real, heights = image.write_png_blocks, []

    def counted(fh, height, width, channels, blocks, level=6):
        def each():
            for block in blocks:
                heights.append(len(block))
                yield block
        return real(fh, height, width, channels, each(), level)

    monkeypatch.setattr(image, "write_png_blocks", counted)
    result = runner.invoke(cli.main, ["render", scene, "-o", str(tmp_path / "bands.png"), *args])
    assert result.exit_code == 0, result.output
    assert heights == [16, 14]                          # two bands came to the encoder
    with Image.open(tmp_path / "one.png") as a, Image.open(tmp_path / "bands.png") as b:
        assert np.array_equal(np.asarray(a), np.asarray(b))



@pytest.mark.skipif(not os.environ.get("LUXEL_LONG_TESTS"), reason="LUXEL_LONG_TESTS=1: a "
                    "16384x16384 render (about 80 s)")
@pytest.mark.skipif(not hasattr(os, "fork"), reason="POSIX resource limits")
def test_a_16384_squared_png_renders_under_a_4_gb_address_space_limit(tmp_path):
    """The frame's own buffers would be 6.4 GB; in bands, `luxel render` fits under
    `ulimit -v` 4 GB (address space: more than the resident memory it uses)."""
    import resource
    import subprocess

    (tmp_path / "s.yaml").write_text("meshes: {c: {primitive: sphere}}\nnodes: [{mesh: c}]\n")

    def limited():
        resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")}
    proc = subprocess.run([sys.executable, "-m", "luxel", "render", "s.yaml", "-o", "o.png",
                           "--width", "16384", "--height", "16384"], cwd=tmp_path, env=env,
                          preexec_fn=limited, capture_output=True, text=True, timeout=1200)
    assert proc.returncode == 0, proc.stderr
    Image.MAX_IMAGE_PIXELS = None
    with Image.open(tmp_path / "o.png") as im:
        assert im.size == (16384, 16384)
        small = np.asarray(im.reduce(64))
    assert small[128, 128].max() > 0 and not small[0, 0].any()     # the sphere, centred
