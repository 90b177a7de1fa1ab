"""Tests for the ``luxel`` command line (luxel.cli) and the demo strip it renders (luxel.demo)."""

import errno
import os
import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

import luxel
from luxel import cli
from luxel.demo import render_demo, strip_size
from luxel.errors import LuxelError

W, H = 64, 64  # small panels keep every render fast


def runner():
    """A CliRunner that keeps stderr apart from stdout (click 8.1 needs mix_stderr=False)."""
    try:
        return CliRunner(mix_stderr=False)
    except TypeError:  # click >= 8.2: always separate
        return CliRunner()


def run(*args):
    return runner().invoke(cli.main, list(args), catch_exceptions=False)


def one_line_error(result):
    """The result is exit 2 with exactly one 'luxel: error: ...' line on stderr, no traceback."""
    assert result.exit_code == 2, (result.exit_code, result.stdout, result.stderr)
    err = result.stderr
    assert "Traceback" not in err and "Traceback" not in result.stdout
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("luxel: error: "), err
    assert result.stdout == ""
    return lines[0]


def panels(pixels, width=W, height=H):
    """The three panels (flat, Gouraud, Phong) of a strip."""
    return [pixels[:height, i * width:(i + 1) * width] for i in range(3)]


def load(path):
    with Image.open(path) as im:
        assert im.mode == "RGB"
        return np.asarray(im)


@pytest.fixture(scope="module")
def strip(tmp_path_factory):
    """The demo strip written by `luxel demo` at 64 x 64 panels, as an array."""
    out = tmp_path_factory.mktemp("demo") / "demo.png"
    result = run("demo", "-o", str(out), "--width", str(W), "--height", str(H))
    assert result.exit_code == 0, result.stderr
    return load(out)


# ------------------------------------------------------------ the picture
def test_strip_size_is_three_panels_plus_label_band(strip):
    height, width = strip.shape[:2]
    assert width == 3 * W
    assert height > H                      # label band under the panels
    assert (width, height) == strip_size(W, H)


def test_label_band_has_text(strip):
    band = strip[H:].astype(int)
    background = np.median(band.reshape(-1, 3), axis=0)
    ink = np.abs(band - background).max(-1) > 60
    for i in range(3):                     # a label under each panel
        assert ink[:, i * W:(i + 1) * W].sum() > 10


def test_three_panels_differ(strip):
    flat, gouraud, phong = (p.astype(int) for p in panels(strip))
    for a, b in ((flat, gouraud), (flat, phong), (gouraud, phong)):
        assert np.abs(a - b).mean() > 0.5
        assert (np.abs(a - b).max(-1) > 8).sum() > 20


def _object_mask(panel):
    return ~(panel == panel[0, 0]).all(-1)  # the corner pixel is background


def test_flat_panel_is_faceted(strip):
    flat, gouraud, phong = panels(strip)
    colours = [len(np.unique(p[_object_mask(p)], axis=0)) for p in (flat, gouraud, phong)]
    # One colour per visible triangle: many facets, but far fewer colours than smooth shading.
    assert 30 <= colours[0] <= 400
    assert colours[0] * 3 < colours[2]
    assert colours[0] * 3 < colours[1]

    def same_as_right_neighbour(p):
        m = _object_mask(p)
        both = m[:, 1:] & m[:, :-1]
        return (p[:, 1:] == p[:, :-1]).all(-1)[both].mean()

    # Piecewise constant: most neighbours inside a facet are identical; not so in Phong.
    assert same_as_right_neighbour(flat) > 0.4
    assert same_as_right_neighbour(flat) > 3 * same_as_right_neighbour(phong)


def test_phong_keeps_the_highlight_gouraud_smears(strip):
    _, gouraud, phong = (p.astype(int) for p in panels(strip))
    whitest = lambda p: p.min(-1).max()  # noqa: E731  (a highlight is bright in every channel)
    assert whitest(phong) > 150
    assert whitest(phong) > whitest(gouraud) + 60


def test_picture_is_well_exposed(strip):
    phong = panels(strip)[2]
    obj = phong[_object_mask(phong)].astype(int)
    assert obj.max() >= 230                # the lit side gets bright
    assert obj.mean() > 45                 # not a dim image
    assert (obj.max(-1) >= 255).mean() < 0.2  # and not blown out


def test_single_shading_is_the_strip_panel(tmp_path, strip):
    for i, mode in enumerate(("flat", "gouraud", "phong")):
        out = tmp_path / f"{mode}.png"
        result = run("demo", "--shading", mode, "-o", str(out), "--width", str(W), "--height", str(H))
        assert result.exit_code == 0, result.stderr
        single = load(out)
        assert single.shape == (H, W, 3)   # a plain image, no label band
        assert np.array_equal(single, panels(strip)[i])


def test_shading_is_case_insensitive(tmp_path):
    out = tmp_path / "p.png"
    result = run("demo", "--shading", "Gouraud", "-o", str(out), "--width", "24", "--height", "20")
    assert result.exit_code == 0, result.stderr
    assert load(out).shape == (20, 24, 3)


def test_specular_and_srgb_options_change_the_picture(tmp_path, strip):
    blinn, srgb = tmp_path / "blinn.png", tmp_path / "srgb.png"
    assert run("demo", "-o", str(blinn), "--width", str(W), "--height", str(H),
               "--specular", "blinn").exit_code == 0
    assert run("demo", "-o", str(srgb), "--width", str(W), "--height", str(H),
               "--srgb").exit_code == 0
    b, s = load(blinn), load(srgb)
    assert b.shape == s.shape == strip.shape
    assert not np.array_equal(panels(b)[2], panels(strip)[2])
    assert panels(s)[2].mean() > panels(strip)[2].mean() + 10   # sRGB encoding brightens


def test_render_demo_api_and_progress():
    calls = []
    pixels = render_demo(width=40, height=30, progress=lambda *a: calls.append(a))
    assert pixels.dtype == np.uint8 and pixels.shape == (strip_size(40, 30)[1], 120, 3)
    assert [c[:2] for c in calls] == [(0, 3), (1, 3), (2, 3), (3, 3)]
    with pytest.raises(LuxelError):
        render_demo(width=0)


def test_different_panel_sizes(tmp_path):
    out = tmp_path / "wide.png"
    assert run("demo", "-o", str(out), "--width", "50", "--height", "30").exit_code == 0
    assert load(out).shape == (strip_size(50, 30)[1], 150, 3)


def test_default_output_is_demo_png_and_stdout_reports_it(tmp_path):
    r = runner()
    with r.isolated_filesystem(temp_dir=tmp_path):
        result = r.invoke(cli.main, ["demo", "--width", "24", "--height", "24"])
        assert result.exit_code == 0, result.stderr
        assert os.path.exists("demo.png")
        lines = result.stdout.strip().splitlines()
        assert len(lines) == 1 and "demo.png" in lines[0] and lines[0].endswith(" s")
        assert result.stderr == ""         # no progress noise when not a terminal


# ------------------------------------------------------------ help, version
def test_main_help_lists_commands():
    result = run("--help")
    assert result.exit_code == 0
    assert "demo" in result.stdout and "Commands:" in result.stdout
    assert "--version" in result.stdout
    line = next(l for l in result.stdout.splitlines() if l.strip().startswith("demo"))
    assert len(line.split()) > 3            # a one-line description beside the name


def test_demo_help_explains_every_option():
    result = run("demo", "--help")
    assert result.exit_code == 0
    for option in ("--output", "-o", "--width", "--height", "--specular", "--srgb", "--shading"):
        assert option in result.stdout
    assert "phong" in result.stdout and "blinn" in result.stdout and "gouraud" in result.stdout
    assert "EACH panel" in result.stdout
    for param in cli.demo.params:
        if isinstance(param, cli.click.Option):
            assert param.help, f"{param.name} has no help text"


def test_version():
    result = run("--version")
    assert result.exit_code == 0
    assert luxel.__version__ in result.stdout


def test_commands_can_be_added_to_main():
    assert isinstance(cli.main, cli.click.Group) and "demo" in cli.main.commands


# ------------------------------------------------------------ errors
@pytest.mark.parametrize("args, words", [
    (["--width", "0"], "--width"),
    (["--height", "-3"], "--height"),
    (["--width", "abc"], "--width"),
    (["--width", "100000"], "--width"),
    (["--specular", "foo"], "--specular"),
    (["--shading", "toon"], "--shading"),
    (["--bogus"], "--bogus"),
])
def test_bad_option_is_one_line_exit_2(tmp_path, args, words):
    out = tmp_path / "x.png"
    line = one_line_error(run("demo", "-o", str(out), *args))
    assert words in line
    assert not out.exists()


def test_unknown_command_is_one_line_exit_2():
    assert "frob" in one_line_error(run("frob"))


@pytest.mark.parametrize("name", ["missing/folder/x.png", "x.notaformat", "noextension"])
def test_unwritable_output_is_one_line_exit_2(tmp_path, name):
    line = one_line_error(run("demo", "-o", str(tmp_path / name), "--width", "8", "--height", "8"))
    assert str(tmp_path / name) in line
    assert list(tmp_path.iterdir()) == []


def test_output_is_a_folder(tmp_path):
    one_line_error(run("demo", "-o", str(tmp_path), "--width", "8", "--height", "8"))


def test_luxel_error_while_rendering_is_one_line(monkeypatch, tmp_path):
    import luxel.demo

    def broken(*args, **kwargs):
        raise LuxelError("render: something the user can fix")

    monkeypatch.setattr(luxel.demo, "render_demo", broken)
    line = one_line_error(run("demo", "-o", str(tmp_path / "x.png")))
    assert line == "luxel: error: render: something the user can fix"
    assert list(tmp_path.iterdir()) == []


def test_failed_write_leaves_no_partial_file(monkeypatch, tmp_path):
    out = tmp_path / "demo.png"
    out.write_bytes(b"previous image")

    def disk_full(self, fp, *args, **kwargs):
        fp.write(b"\x89PNG half an image")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Image.Image, "save", disk_full)
    line = one_line_error(run("demo", "-o", str(out), "--width", "16", "--height", "16"))
    assert "No space left on device" in line and str(out) in line
    assert out.read_bytes() == b"previous image"          # the old file is untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo.png"]  # no temporary left


# ------------------------------------------------------------ a real process
def _subprocess(*args, cwd):
    env = dict(os.environ, NO_COLOR="1")
    return subprocess.run([sys.executable, "-m", "luxel", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def test_real_process_writes_the_demo(tmp_path):
    proc = _subprocess("demo", "-o", "out.png", "--width", str(W), "--height", "48", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""                               # not a terminal: no progress output
    assert "out.png" in proc.stdout and len(proc.stdout.strip().splitlines()) == 1
    with Image.open(tmp_path / "out.png") as im:
        assert im.size == strip_size(W, 48)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.png"]


def test_real_process_error_is_one_line(tmp_path):
    proc = _subprocess("demo", "--width", "0", "-o", "out.png", cwd=tmp_path)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("luxel: error: ") and "--width" in lines[0]
    assert proc.stdout == ""
    assert list(tmp_path.iterdir()) == []
