"""Tests for ``luxel render`` and ``luxel info`` (luxel.cli): scene files on the command line."""

import errno
import io
import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from luxel import cli

W, H = 48, 36  # small images keep every render fast

SCENE = textwrap.dedent("""\
    # two cameras, a red sphere on a grey floor, one light
    cameras:
      front: {eye: [0, 1, 6], target: [0, 0.5, 0], fovy_degrees: 40}
      top: {eye: [0, 8, 0.01], target: [0, 0, 0], fovy_degrees: 40}
    ambient: 0.1
    background: [0.1, 0.2, 0.3]
    lights:
      - {type: point, position: [3, 5, 5], intensity: 8, d0: 1}
    materials:
      red: {diffuse: [0.8, 0.1, 0.1], specular: 1, shininess: 40}
      grey: {diffuse: 0.5}
      spare: {diffuse: 0.3}
    meshes:
      ball: {primitive: sphere, radius: 1, slices: 12, stacks: 6}
      floor: {primitive: plane, width: 6, depth: 6}
    nodes:
      - {name: floor, mesh: floor, material: grey}
      - name: group
        material: red
        transforms: [translate: [0, 1, 0]]
        children:
          - {name: ball, mesh: ball}
    """)

NO_CAMERA = textwrap.dedent("""\
    lights: [{type: point, position: [3, 4, 5], intensity: 8}]
    meshes: {ball: {primitive: sphere, radius: 1}}
    nodes: [{mesh: ball, transforms: [translate: [10, 0, 0]]}]
    """)

BROKEN = textwrap.dedent("""\
    camera: {eye: [0, 0, 5], target: [0, 0, 0]}
    meshes:
      ball: {primitive: sphere, radius: 1}
    nodes:
      - {mesh: bal}
    """)


def runner():
    """A CliRunner that keeps stderr apart from stdout (click 8.1 needs mix_stderr=False)."""
    try:
        return CliRunner(mix_stderr=False)
    except TypeError:  # click >= 8.2: always separate
        return CliRunner()


def run(*args):
    return runner().invoke(cli.main, [str(a) for a in args], catch_exceptions=False)


def one_line_error(result):
    """Exit 2 with exactly one 'luxel: error: ...' line on stderr, no traceback."""
    assert result.exit_code == 2, (result.exit_code, result.stdout, result.stderr)
    assert "Traceback" not in result.stderr and "Traceback" not in result.stdout
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("luxel: error: "), result.stderr
    assert result.stdout == ""
    return lines[0]


def load(path):
    with Image.open(path) as im:
        assert im.mode == "RGB"
        return np.asarray(im).copy()


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text(SCENE)
    return path


def render_to(tmp_path, scene, *options, name="out.png"):
    out = tmp_path / name
    result = run("render", scene, "-o", out, "--width", W, "--height", H, *options)
    assert result.exit_code == 0, result.stderr
    return load(out), result


def background_mask(pixels, colour=(0.1, 0.2, 0.3)):
    return (pixels == np.rint(np.array(colour) * 255).astype(np.uint8)).all(-1)


# ------------------------------------------------------------ luxel render
def test_render_writes_the_requested_size(tmp_path, scene_file):
    pixels, result = render_to(tmp_path, scene_file)
    assert pixels.shape == (H, W, 3)
    assert 0.05 < (~background_mask(pixels)).mean() < 0.95     # the scene is in the picture
    assert result.stderr == ""                                 # not a terminal: no progress


def test_render_default_size_is_640x480(tmp_path, scene_file):
    out = tmp_path / "big.png"
    assert run("render", scene_file, "-o", out).exit_code == 0
    assert load(out).shape == (480, 640, 3)


def test_stdout_is_one_line_with_path_size_triangles_time(tmp_path, scene_file):
    _, result = render_to(tmp_path, scene_file)
    lines = result.stdout.strip().splitlines()
    assert len(lines) == 1
    line = lines[0]
    assert str(tmp_path / "out.png") in line
    assert f"{W}x{H}" in line
    assert "122 triangles" in line                     # 12 x 6 sphere (120) + plane (2)
    assert "camera 'front'" in line
    assert line.endswith(" s)") and " in " in line


def test_default_output_is_the_scene_name_in_the_current_folder(tmp_path, scene_file):
    r = runner()
    with r.isolated_filesystem(temp_dir=tmp_path) as here:
        result = r.invoke(cli.main, ["render", str(scene_file), "--width", "16", "--height", "12"])
        assert result.exit_code == 0, result.stderr
        assert os.listdir(here) == ["scene.png"]
        assert load(os.path.join(here, "scene.png")).shape == (12, 16, 3)


def test_camera_choice(tmp_path, scene_file):
    default, _ = render_to(tmp_path, scene_file, name="default.png")
    front, _ = render_to(tmp_path, scene_file, "--camera", "front", name="front.png")
    top, result = render_to(tmp_path, scene_file, "--camera", "top", name="top.png")
    assert np.array_equal(default, front)                      # the first camera is the default
    assert not np.array_equal(front, top)
    assert "camera 'top'" in result.stdout
    # From above, the floor (6 x 6, seen from 8 units) covers the middle of the picture.
    assert not background_mask(top)[H // 2, W // 2]


@pytest.mark.parametrize("name, words", [
    ("frnt", ["'frnt'", "did you mean 'front'?", "front, top"]),
    ("side", ["'side'", "front, top"]),
])
def test_unknown_camera_is_one_line_with_the_names(tmp_path, scene_file, name, words):
    out = tmp_path / "x.png"
    line = one_line_error(run("render", scene_file, "-o", out, "--camera", name))
    assert str(scene_file) in line
    for w in words:
        assert w in line
    assert not out.exists()


def test_shading_choice(tmp_path, scene_file):
    images = {m: render_to(tmp_path, scene_file, "--shading", m, name=f"{m}.png")[0]
              for m in ("flat", "gouraud", "phong")}
    for a, b in (("flat", "gouraud"), ("flat", "phong"), ("gouraud", "phong")):
        assert not np.array_equal(images[a], images[b]), (a, b)

    def colours(p):
        return len(np.unique(p[~background_mask(p)], axis=0))

    assert colours(images["flat"]) * 2 < colours(images["phong"])   # one colour per facet
    upper, _ = render_to(tmp_path, scene_file, "--shading", "GOURAUD", name="upper.png")
    assert np.array_equal(upper, images["gouraud"])                 # case-insensitive


def test_specular_srgb_and_cull_options(tmp_path, scene_file):
    phong, _ = render_to(tmp_path, scene_file, name="phong.png")
    blinn, _ = render_to(tmp_path, scene_file, "--specular", "blinn", name="blinn.png")
    srgb, _ = render_to(tmp_path, scene_file, "--srgb", name="srgb.png")
    assert not np.array_equal(phong, blinn)
    assert srgb.mean() > phong.mean() + 10                          # sRGB encoding brightens
    # A plane seen from below is all back faces: culled, nothing; --no-cull draws it.
    below = tmp_path / "below.yaml"
    below.write_text("camera: {eye: [0, -3, 0.01], target: [0, 0, 0]}\n"
                     "background: [0.1, 0.2, 0.3]\n"
                     "meshes: {floor: {primitive: plane, width: 4, depth: 4}}\n"
                     "nodes: [{mesh: floor}]\n")
    culled, _ = render_to(tmp_path, below, name="culled.png")
    drawn, _ = render_to(tmp_path, below, "--no-cull", name="drawn.png")
    assert background_mask(culled).all()
    assert not background_mask(drawn)[H // 2, W // 2]


def test_scene_without_camera_is_framed_automatically(tmp_path):
    scene = tmp_path / "nocam.yaml"
    scene.write_text(NO_CAMERA)
    pixels, result = render_to(tmp_path, scene)
    assert "camera 'auto'" in result.stdout
    obj = ~(pixels == pixels[0, 0]).all(-1)
    assert 0.1 < obj.mean() < 0.9                         # the sphere, away from the origin
    ys, xs = np.nonzero(obj)
    assert abs(xs.mean() - W / 2) < W * 0.15 and abs(ys.mean() - H / 2) < H * 0.15  # centred


def test_scene_without_camera_or_meshes_is_an_error(tmp_path):
    scene = tmp_path / "empty.yaml"
    scene.write_text("lights: []\n")
    out = tmp_path / "x.png"
    line = one_line_error(run("render", scene, "-o", out))
    assert "no camera" in line and str(scene) in line
    assert not out.exists()
    line = one_line_error(run("render", scene, "-o", out, "--camera", "top"))
    assert "'top'" in line and "no cameras" in line


@pytest.mark.parametrize("text, where, words", [
    (BROKEN, ":5:12: nodes[0].mesh:", "unknown mesh 'bal'; did you mean 'ball'?"),
    ("camera: {eye: [0, 0, 5], target: [0, 0, 0]\n", ":1:9: (document):", "not valid YAML"),
    ("camera: {eye: [0, 0, 5], taget: [0, 0, 0]}\n", ":1:26: camera.taget:",
     "did you mean 'target'?"),
    ("lights:\n  - {type: pointy, position: [0, 0, 0]}\n", ":2:12: lights[0].type:",
     "unknown light type 'pointy'"),
], ids=["unknown-mesh", "yaml-syntax", "unknown-key", "unknown-light-type"])
def test_broken_scene_file_is_its_own_one_line_error(tmp_path, text, where, words):
    scene = tmp_path / "broken.yaml"
    scene.write_text(text)
    out = tmp_path / "x.png"
    line = one_line_error(run("render", scene, "-o", out))
    assert line.startswith(f"luxel: error: {scene}{where}"), line
    assert words in line
    assert not out.exists()
    # `luxel info` reports the same line: a validator.
    assert one_line_error(run("info", scene)) == line


def test_missing_scene_file(tmp_path):
    line = one_line_error(run("render", tmp_path / "nope.yaml", "-o", tmp_path / "x.png"))
    assert "nope.yaml: no such scene file" in line
    assert "no such scene file" in one_line_error(run("info", tmp_path / "nope.yaml"))


@pytest.mark.parametrize("args, words", [
    (["--width", "0"], "--width"),
    (["--height", "abc"], "--height"),
    (["--shading", "toon"], "--shading"),
    (["--specular", "foo"], "--specular"),
    (["--bogus"], "--bogus"),
])
def test_bad_option_is_one_line(tmp_path, scene_file, args, words):
    out = tmp_path / "x.png"
    assert words in one_line_error(run("render", scene_file, "-o", out, *args))
    assert not out.exists()


def test_missing_scene_argument():
    assert "SCENE" in one_line_error(run("render"))


@pytest.mark.parametrize("name", ["missing/folder/x.png", "x.notaformat", "noextension"])
def test_unwritable_output_fails_before_rendering(tmp_path, scene_file, name):
    line = one_line_error(run("render", scene_file, "-o", tmp_path / name))
    assert str(tmp_path / name) in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.yaml"]


def test_failed_write_leaves_no_partial_file(monkeypatch, tmp_path, scene_file):
    out = tmp_path / "out.png"
    out.write_bytes(b"previous image")

    def disk_full(self, fp, *args, **kwargs):
        fp.write(b"\x89PNG half an image")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Image.Image, "save", disk_full)
    line = one_line_error(run("render", scene_file, "-o", out, "--width", W, "--height", H))
    assert "No space left on device" in line and str(out) in line
    assert out.read_bytes() == b"previous image"                   # the old file is untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.png", "scene.yaml"]


# ------------------------------------------------------------ luxel info
def test_info_lists_what_the_file_holds(scene_file):
    result = run("info", scene_file)
    assert result.exit_code == 0, result.stderr
    text = result.stdout
    assert result.stderr == ""
    assert text.startswith(f"{scene_file}: a valid luxel scene")
    assert "cameras (2)" in text
    front = next(l for l in text.splitlines() if "front" in l)
    assert front.lstrip().startswith("* front")                    # the default is marked
    assert "eye (0, 1, 6)" in front and "target (0, 0.5, 0)" in front and "fovy 40°" in front
    assert "top" in text and "eye (0, 8, 0.01)" in text
    light = next(l for l in text.splitlines() if l.strip().startswith("point"))
    assert "position (3, 5, 5)" in light and "intensity (8, 8, 8)" in light
    assert "1/(d + 1)" in light
    assert "materials (3)" in text
    red = next(l for l in text.splitlines() if l.strip().startswith("red"))
    assert "kd (0.8, 0.1, 0.1)" in red and "n 40" in red
    assert "spare" in text and "no node uses it" in text
    floor = next(l for l in text.splitlines() if l.strip().startswith("floor ")
                 and "material" in l)
    assert "2 triangles" in floor and "material grey" in floor
    ball = next(l for l in text.splitlines() if l.strip().startswith("group/ball"))
    assert "120 triangles" in ball and "material red (inherited)" in ball
    assert "total: 2 meshes drawn, 122 triangles" in text
    assert "bounding box (world): min (-3, 0, -3)  max (3, 2, 3)" in text


def test_info_json(scene_file):
    result = run("info", "--json", scene_file)
    assert result.exit_code == 0, result.stderr
    info = json.loads(result.stdout)
    assert [c["name"] for c in info["cameras"]] == ["front", "top"]
    assert info["cameras"][0]["default"] and not info["cameras"][1]["default"]
    assert info["cameras"][0]["fovy_degrees"] == pytest.approx(40)
    assert info["lights"] == [{"type": "point", "position": [3, 5, 5], "intensity": [8, 8, 8],
                               "attenuation": {"d0": 1.0}}]
    assert [(n["path"], n["mesh"], n["triangles"], n["material"], n["material_inherited"])
            for n in info["nodes"]] == [("floor", "floor", 2, "grey", False),
                                        ("group/ball", "ball", 120, "red", True)]
    assert info["totals"]["triangles"] == 122
    assert info["totals"]["vertices"] == sum(n["vertices"] for n in info["nodes"])
    assert info["bounds"]["min"] == pytest.approx([-3, 0, -3])
    assert info["bounds"]["max"] == pytest.approx([3, 2, 3])
    assert info["auto_camera"] is None


def test_info_on_a_file_without_camera_shows_the_automatic_one(tmp_path):
    scene = tmp_path / "nocam.yaml"
    scene.write_text(NO_CAMERA)
    result = run("info", scene)
    assert result.exit_code == 0, result.stderr
    assert "cameras (0)" in result.stdout and "frames the scene" in result.stdout
    assert "target (10, 0, 0)" in result.stdout
    assert "material (default)" in result.stdout
    assert json.loads(run("info", "--json", scene).stdout)["auto_camera"]["target"] == [10, 0, 0]


def test_info_on_an_empty_scene(tmp_path):
    scene = tmp_path / "empty.yaml"
    scene.write_text("ambient: 0.3\n")
    result = run("info", scene)
    assert result.exit_code == 0, result.stderr
    assert "0 triangles" in result.stdout and "bounding box: empty" in result.stdout
    assert "lights (0)" in result.stdout


def test_info_instances_are_listed_once_per_placement(tmp_path):
    scene = tmp_path / "inst.yaml"
    scene.write_text(textwrap.dedent("""\
        materials: {a: {diffuse: 0.2}, b: {diffuse: 0.9}}
        meshes: {cube: {primitive: cube}}
        nodes:
          - {name: one, material: a, children: [{name: box, mesh: cube}]}
          - {name: two, material: b, instance: box, transforms: [translate: [3, 0, 0]]}
        """))
    info = json.loads(run("info", "--json", scene).stdout)
    assert [(n["path"], n["material"]) for n in info["nodes"]] == [("one/box", "a"),
                                                                   ("two/box", "b")]
    assert info["bounds"]["max"] == pytest.approx([4, 1, 1])


def test_json_scene_files_work_too(tmp_path, scene_file):
    import luxel as lx

    as_json = tmp_path / "scene.json"
    lx.Scene.from_file(scene_file).to_file(as_json)
    yaml_pixels, _ = render_to(tmp_path, scene_file, name="yaml.png")
    json_pixels, _ = render_to(tmp_path, as_json, name="json.png")
    assert np.array_equal(yaml_pixels, json_pixels)
    info = json.loads(run("info", "--json", as_json).stdout)
    assert info["totals"]["triangles"] == 122
    assert all(n["material"].startswith("material_") for n in info["nodes"])  # to_file's names


# ------------------------------------------------------------ progress, help
def test_spinner_is_silent_without_a_terminal_and_for_quick_work():
    with cli._Spinner(None) as spinner:                 # stderr not a terminal
        spinner.update("working")
    from rich.console import Console

    buffer = io.StringIO()
    console = Console(file=buffer, force_terminal=True)
    with cli._Spinner(console, delay=10) as spinner:    # done before the delay
        spinner.update("working")
    assert buffer.getvalue() == ""
    import time

    with cli._Spinner(console, delay=0) as spinner:     # slow work: the spinner shows
        spinner.update("working hard")
        time.sleep(0.3)
    assert "working hard" in buffer.getvalue()


def test_help_lists_the_new_commands():
    result = run("--help")
    assert result.exit_code == 0
    for command in ("demo", "render", "info"):
        line = next(l for l in result.stdout.splitlines() if l.strip().startswith(command))
        assert len(line.split()) > 3                    # a one-line description beside it


def test_render_help_describes_every_option():
    result = run("render", "--help")
    assert result.exit_code == 0
    text = " ".join(result.stdout.split())
    for option in ("SCENE", "--output", "-o", "--width", "--height", "--shading", "--specular",
                   "--camera", "--srgb", "--cull / --no-cull"):
        assert option in text, option
    for word in ("flat", "gouraud", "phong", "blinn", "atomically", "first one", "frames"):
        assert word in text, word
    for param in cli.render.params:
        if isinstance(param, cli.click.Option):
            assert param.help, f"{param.name} has no help text"


def test_info_help_describes_every_option():
    result = run("info", "--help")
    assert result.exit_code == 0
    text = " ".join(result.stdout.split())
    assert "--json" in text and "validator" in text and "bounding box" in text
    for param in cli.info.params:
        if isinstance(param, cli.click.Option):
            assert param.help, f"{param.name} has no help text"


# ------------------------------------------------------------ a real process
def _subprocess(*args, cwd):
    env = dict(os.environ, NO_COLOR="1")
    return subprocess.run([sys.executable, "-m", "luxel", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def test_real_process_renders_a_scene_file(tmp_path, scene_file):
    proc = _subprocess("render", "scene.yaml", "-o", "out.png", "--width", W, "--height", H,
                       "--camera", "top", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""                            # not a terminal: no progress output
    assert len(proc.stdout.strip().splitlines()) == 1 and "out.png" in proc.stdout
    with Image.open(tmp_path / "out.png") as im:
        assert im.size == (W, H)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.png", "scene.yaml"]


def test_real_process_broken_file_is_one_line(tmp_path):
    (tmp_path / "broken.yaml").write_text(BROKEN)
    proc = _subprocess("render", "broken.yaml", "-o", "out.png", cwd=tmp_path)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert lines == ["luxel: error: broken.yaml:5:12: nodes[0].mesh: unknown mesh 'bal'; "
                     "did you mean 'ball'?"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.yaml"]


def test_compiled_tells_a_first_call_apart(tmp_path, monkeypatch):
    """jitcache.compiled: False for a cached kernel never compiled (its first call will
    compile: the CLI says so), True once it has machine code, in memory or on disk."""
    import importlib
    import sys

    from luxel._numba.jitcache import compiled

    (tmp_path / "fresh_kernels.py").write_text(
        "from numba import njit\n\n@njit(cache=True)\ndef twice(x):\n    return 2 * x\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    module = importlib.import_module("fresh_kernels")
    assert compiled(module.twice) is False
    assert module.twice(21) == 42
    assert compiled(module.twice) is True
    del sys.modules["fresh_kernels"]
    reloaded = importlib.import_module("fresh_kernels")       # a new process, as it were
    assert not reloaded.twice.overloads and compiled(reloaded.twice) is True


def test_first_run_hint_names_the_wait_only_when_kernels_must_compile(monkeypatch):
    import luxel._numba.jitcache as jitcache

    monkeypatch.setattr(jitcache, "compiled", lambda kernel: False)
    from luxel.commands.progress import FIRST_COMPILE_SECONDS
    for renderer in ("raster", "raytrace"):
        seconds = FIRST_COMPILE_SECONDS[renderer]
        hint = cli._first_run_hint(renderer, "gouraud")
        assert hint == f" (first run: compiling, ~{seconds} s)"
    assert cli._first_run_hint("raster", "phong", seconds=20) == " (first run: compiling, ~20 s)"
    monkeypatch.setattr(jitcache, "compiled", lambda kernel: True)
    assert cli._first_run_hint("raster", "flat") == ""
