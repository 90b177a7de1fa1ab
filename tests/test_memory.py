"""Memory: colour to bytes without float64 temporaries (the compiled to_uint8, byte for byte
NumPy's round(255 · clamp(c)) and sRGB formulas), PNGs written in bands, the estimate of a
frame's memory checked before rendering, and MemoryError as one CLI line."""

import importlib
import io

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

import luxel as lx
from luxel import cli, image

render_module = importlib.import_module("luxel.render")   # lx.render is the function


def edge_values():
    """Random colours in and around [0, 1], with the special values in the first row."""
    rng = np.random.default_rng(7)
    c = (rng.random((37, 53, 3), dtype=np.float32) * 1.4 - 0.2).astype(np.float32)
    special = [0.0, -0.0, 1.0, 0.5, 3.0, -1.0, np.inf, -np.inf, 1 / 510, 0.0031308,
               np.nextafter(np.float32(1), np.float32(0)), np.float32(1e-30)]
    c[0, :len(special), 0] = special
    return c


@pytest.mark.parametrize("srgb", [False, True])
def test_to_uint8_is_numpys_formula_byte_for_byte(srgb):
    c = edge_values()
    assert np.array_equal(lx.Frame(c, None, None).to_uint8(srgb), image.reference_uint8(c, srgb))
    # a sweep of float32 bit patterns over [0, 1] (every 1021st), and every value within
    # 2000 ulps of each sRGB step, where a table would most likely be off by one
    sweep = np.arange(0, 0x3F800001, 1021, dtype=np.uint32).view(np.float32)
    assert np.array_equal(image.to_uint8(sweep.reshape(1, -1, 1), srgb),
                          image.reference_uint8(sweep.reshape(1, -1, 1), srgb))
    if srgb:
        steps = image.srgb_tables()[1][1:256].view(np.uint32).astype(np.int64)
        near = (steps[:, None] + np.arange(-2000, 2000)).ravel()
        near = np.clip(near, 0, 0x3F800000).astype(np.uint32).view(np.float32).reshape(1, -1, 1)
        assert np.array_equal(image.to_uint8(near, True), image.reference_uint8(near, True))


def test_to_uint8_rows_and_other_inputs():
    c = edge_values()
    part = image.to_uint8(c, rows=(5, 9))
    assert np.array_equal(part, image.reference_uint8(c[5:9]))
    as_doubles = c.astype(np.float64)                       # not the kernel's input: NumPy
    assert np.array_equal(image.to_uint8(as_doubles), image.reference_uint8(as_doubles))


@pytest.mark.parametrize("channels", [3, 4])
def test_png_written_in_bands_decodes_to_the_pixels(monkeypatch, channels):
    monkeypatch.setattr(image, "BAND_ROWS", 7)              # many bands, and a short last one
    rng = np.random.default_rng(3)
    h, w = 45, 31
    y, x = np.mgrid[0:h, 0:w]
    pixels = np.empty((h, w, channels), np.uint8)        # smooth, noisy and flat regions:
    pixels[..., 0] = (x * 8 + y * 3) % 256                 # every filter gets chosen somewhere
    pixels[..., 1] = rng.integers(0, 256, (h, w))
    pixels[..., 2] = np.where(y > 20, 200, x * 5)
    if channels == 4:
        pixels[..., 3] = (y * 5) % 256
    buf = io.BytesIO()
    image.write_png(buf, h, w, channels, lambda first, end: pixels[first:end])
    decoded = np.asarray(Image.open(io.BytesIO(buf.getvalue())))
    assert decoded.shape == pixels.shape and np.array_equal(decoded, pixels)


def test_frame_save_in_bands(monkeypatch, tmp_path):
    monkeypatch.setattr(image, "BANDED_PIXELS", 0)        # band every PNG
    monkeypatch.setattr(image, "BAND_ROWS", 4)
    c = edge_values()
    frame = lx.Frame(c, None, None)
    frame.save(tmp_path / "a.png", srgb=True)
    assert np.array_equal(np.asarray(Image.open(tmp_path / "a.png")), frame.to_uint8(True))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png"]


# ------------------------------------------------------------ the estimate

def small_scene():
    scene = lx.Scene()
    scene.add(lx.primitives.cube(), lx.Material())
    return scene


def test_frame_bytes_counts_every_per_pixel_buffer():
    raster = render_module.frame_bytes(100, 50, "raster")
    assert raster >= 100 * 50 * (12 + 4 + 4 + 4)          # colour, depth, face, coverage
    traced = render_module.frame_bytes(100, 50, "raytrace", samples=4)
    assert traced >= 100 * 50 * (12 + 4 + 4)
    assert render_module.frame_bytes(200, 50, "raster") > raster


def lit_scene():
    """A cube on a floor under a point light among them: all six cube-map faces see some
    of the scene, so all six are drawn."""
    scene = small_scene()
    scene.add(lx.primitives.plane(width=8, depth=8), lx.Material())
    scene.add_light(lx.PointLight(position=(0.3, 1.5, 0.2)))
    return scene


def test_frame_bytes_counts_sample_buffers_and_shadow_maps(monkeypatch):
    """The estimate grows by the multisampled buffers (a face per sample, a flag per pixel)
    and by the shadow maps (4 bytes a texel of every map, kept while the frame is shaded,
    and a raster frame's 24 of the one being drawn), and what shadow maps add to a frame's allocations
    (NumPy's arrays, traced, from new memory as a first frame gets, once the kernels are
    compiled) is within what they add to the estimate."""
    import tracemalloc
    from luxel._numba import buffers
    from luxel.raster import pipeline, shadows

    scene, camera = lit_scene(), lx.Camera(eye=(0, 3, 6), target=(0, 0, 0))
    draw = scene.flatten()
    w, h, size = 321, 203, 700
    base = render_module.frame_bytes(w, h, "raster")
    assert render_module.frame_bytes(w, h, "raster", samples=4) - base >= w * h * (4 * 4 + 1)
    assert shadows.map_count(draw.lights) == 6
    maps = render_module.frame_bytes(w, h, "raster", maps=6, map_size=size) - base
    assert maps == (6 * 4 + 24) * size * size

    def peak(**options):
        pool = buffers.BufferPool(max_bytes=1 << 30)
        for module in (pipeline, shadows):
            monkeypatch.setattr(module, "frame_buffers", pool)
        tracemalloc.start()
        try:
            lx.render(scene, camera, w, h, samples=4, **options)
            return tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()

    for options in ({}, dict(shadows=True, shadow_map_size=size)):  # compiled, not traced
        lx.render(scene, camera, w, h, samples=4, **options)
    # The least of three peaks: tracemalloc also counts what other Python threads (the
    # xdist worker's I/O) allocate meanwhile, which only ever adds to one.
    plain = min(peak() for _ in range(3))
    shadowed = min(peak(shadows=True, shadow_map_size=size) for _ in range(3))
    # All six maps were drawn (five would be 1.96 MB less). The two frames' small Python
    # objects differ by a few KB either way (CI measured the difference 3.3 KB under the
    # maps' 11.76 MB, in one of four runs), so the lower end allows 64 KiB of them.
    assert 6 * size * size * 4 - (64 << 10) < shadowed - plain <= maps


def test_a_frame_whose_shadow_maps_do_not_fit_is_refused(monkeypatch):
    """Shadow maps of 4096² texels, six for the point light (400 MB of depth), are refused
    in one line, before they are drawn, where the frame alone would fit; render, its bands
    and explain alike."""
    scene, camera = lit_scene(), lx.Camera(eye=(0, 3, 6), target=(0, 0, 0))
    draw = scene.flatten()
    frame = render_module.frame_bytes(64, 48, "raster", 1, len(draw.positions), len(draw.faces))
    monkeypatch.setattr(render_module, "available_memory",
                        lambda: (frame + (32 << 20), "a test limit"))
    calls = {"render": lambda: lx.render(scene, camera, 64, 48, shadows=True,
                                         shadow_map_size=4096),
             "render_bands": lambda: next(lx.render_bands(scene, camera, 64, 48, rows=16,
                                                          shadows=True, shadow_map_size=4096)),
             "explain": lambda: lx.explain(scene, camera, 64, 48, shadows=True,
                                           shadow_map_size=4096)}
    for caller, call in calls.items():
        with pytest.raises(lx.LuxelError) as err:
            call()
        message = str(err.value)
        assert message.startswith(caller + ": a 64x48 frame")
        assert "with 6 shadow maps of 4096x4096" in message and "a test limit" in message
        assert "\n" not in message


def test_a_frame_larger_than_the_memory_is_refused(monkeypatch):
    monkeypatch.setattr(render_module, "available_memory", lambda: (10 << 20, "a test limit"))
    with pytest.raises(lx.LuxelError) as err:
        lx.render(small_scene(), lx.Camera(), 4000, 3000)
    message = str(err.value)
    assert "4000x3000" in message and "a test limit" in message and "\n" not in message


def test_available_memory_reads_the_system(monkeypatch):
    amount, source = render_module.available_memory()
    assert amount > 0 and isinstance(source, str)
    import resource
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    if soft == resource.RLIM_INFINITY:
        monkeypatch.setattr(resource, "getrlimit", lambda which: (1 << 30, hard)
                            if which == resource.RLIMIT_AS else (soft, hard))
        amount, source = render_module.available_memory()
        assert amount < 1 << 30 and "RLIMIT_AS" in source


def test_memory_error_in_the_cli_is_one_line(monkeypatch, tmp_path):
    (tmp_path / "s.yaml").write_text("meshes: {c: {primitive: cube}}\nnodes: [{mesh: c}]\n")

    def no_memory(*args, **kwargs):
        raise MemoryError("Unable to allocate 3.00 GiB for an array with shape (16384, 16384, 3)")

    monkeypatch.setattr(render_module, "render", no_memory)
    result = CliRunner().invoke(cli.main, ["render", str(tmp_path / "s.yaml"), "-o",
                                           str(tmp_path / "o.png")], catch_exceptions=False)
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("luxel: error: out of memory")
    assert "Traceback" not in result.output


@pytest.mark.skipif(not hasattr(__import__("os"), "fork"), reason="POSIX resource limits")
def test_a_real_address_space_limit_refuses_before_rendering(tmp_path):
    """Under `ulimit -v` (RLIMIT_AS) of 4 GB, a 16384x16384 render is refused in one line
    with exit 2, before any buffer is allocated or kernel compiled. (A JPEG: it needs the
    whole frame, 6.4 GB; a PNG that large is rendered in bands and fits, which
    tests/test_bands.py shows under the same limit with LUXEL_LONG_TESTS=1.)"""
    import os
    import resource
    import subprocess
    import sys
    from pathlib import Path

    (tmp_path / "s.yaml").write_text("meshes: {c: {primitive: cube}}\nnodes: [{mesh: c}]\n")
    limit = 4 << 30

    def limited():
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")}
    proc = subprocess.run([sys.executable, "-m", "luxel", "render", "s.yaml", "-o", "o.jpg",
                           "--width", "16384", "--height", "16384"], cwd=tmp_path, env=env,
                          preexec_fn=limited, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "16384x16384" in lines[0] and "RLIMIT_AS" in lines[0], lines
    assert not (tmp_path / "o.jpg").exists()
