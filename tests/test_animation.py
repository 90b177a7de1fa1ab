"""luxel.animation (tracks, interpolation, Scene.at, the `animation:` section) and `luxel
animate` / `luxel render --frame` on one machine (luxel.sequence: folders, patterns,
videos, resumption). Dask is tested in test_distributed.py.

Interpolation is checked against independent references: scipy's CubicHermiteSpline for
the Hermite evaluation, the uniform Catmull-Rom basis matrix written out by hand, and
hand-worked linear values. Images are tiny (64x48): these tests take a few seconds once
the kernels are compiled.
"""

import math
import os
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

import luxel as lx
from luxel import cli
from luxel import transforms as T
from luxel.animation import Animation, Track, hermite_tangents, interpolate

ROOT = Path(__file__).resolve().parents[1]
ORBIT = ROOT / "examples" / "orbit.yaml"
W, H = 64, 48
SIZE = ["--width", str(W), "--height", str(H)]


# ================================================================ interpolation

def test_linear_interpolation_by_hand():
    frames = np.array([0.0, 10.0, 30.0])
    values = np.array([[0.0, 1.0], [10.0, 3.0], [0.0, 3.0]])
    assert interpolate(frames, values, 5) == pytest.approx([5.0, 2.0])
    assert interpolate(frames, values, 25) == pytest.approx([2.5, 3.0])
    assert list(interpolate(frames, values, -3)) == [0.0, 1.0]          # held before
    assert list(interpolate(frames, values, 99)) == [0.0, 3.0]          # and after
    for k in range(3):                                                  # exact at keys
        assert list(interpolate(frames, values, frames[k], smooth=True)) == list(values[k])


def test_smooth_is_the_hermite_spline_scipy_evaluates():
    from scipy.interpolate import CubicHermiteSpline

    rng = np.random.default_rng(3)
    frames = np.cumsum(rng.uniform(1, 9, 6))
    values = rng.normal(size=(6, 3))
    m = hermite_tangents(frames, values)
    spline = CubicHermiteSpline(frames, values, m, axis=0)
    for f in np.linspace(frames[0], frames[-1], 57):
        np.testing.assert_allclose(interpolate(frames, values, f, smooth=True), spline(f),
                                   rtol=1e-12, atol=1e-12)


def test_smooth_on_uniform_keys_is_catmull_rom():
    # p(s) = 1/2 [1 s s^2 s^3] M [p0 p1 p2 p3]^T between p1 and p2, the textbook matrix
    M = 0.5 * np.array([[0, 2, 0, 0], [-1, 0, 1, 0], [2, -5, 4, -1], [-1, 3, -3, 1]])
    frames = np.arange(5) * 4.0
    values = np.array([[0.0], [1.0], [4.0], [2.0], [3.0]])
    for s in (0.1, 0.5, 0.77):
        want = np.array([1, s, s * s, s ** 3]) @ M @ values[0:4, 0]
        assert interpolate(frames, values, 4 + 4 * s, smooth=True)[0] == pytest.approx(want)


def test_smooth_reproduces_a_parabola_on_uniform_keys_ends_included():
    # central differences and the end parabolas are exact slopes of a quadratic, and a
    # cubic Hermite segment with exact end slopes of a quadratic is that quadratic
    frames = np.arange(0.0, 50.0, 10.0)
    q = lambda t: 0.3 * t * t - 4 * t + 7  # noqa: E731
    values = q(frames)[:, None]
    for f in np.linspace(0, 40, 33):
        assert interpolate(frames, values, f, smooth=True)[0] == pytest.approx(q(f), abs=1e-9)


# ================================================================ Scene.at

def _little_scene():
    scene = lx.Scene()
    mat = lx.Material(diffuse=(0.5, 0.5, 0.5))
    node = scene.add(lx.primitives.cube(), mat, transform=T.translate(1, 0, 0), name="box")
    light = scene.add_light(lx.PointLight(position=(0, 5, 0)))
    cam = lx.Camera(eye=(0, 0, 5))
    scene.cameras["default"] = cam
    scene.animation = Animation(11, fps=10, tracks=[
        Track(node, "rotate", [(0, 0.0), (10, math.pi)], axis=(0, 1, 0)),
        Track(node, "translate", [(0, (0, 0, 0)), (10, (0, 2, 0))]),
        Track(cam, "eye", [(0, (0, 0, 5)), (10, (5, 0, 5))], interpolation="smooth"),
        Track(light, "intensity", [(0, 1.0), (10, 0.0)]),
        Track(mat, "diffuse", [(0, 0.5), (10, (1, 0, 0))]),
    ])
    return scene, node, mat, light, cam


def test_scene_at_a_frame_and_the_original_untouched():
    scene, node, mat, light, cam = _little_scene()
    at = scene.at(5)
    box = at.root.children[0]
    want = T.translate(0, 1, 0) @ T.rotate(math.pi / 2, (0, 1, 0)) @ T.translate(1, 0, 0)
    np.testing.assert_allclose(box.transform, want, atol=1e-15)
    assert box.mesh is node.mesh                                     # meshes are shared
    np.testing.assert_allclose(at.cameras["default"].eye, (2.5, 0, 5))   # 2 keys: Hermite = lerp
    np.testing.assert_allclose(at.lights[0].intensity, (0.5, 0.5, 0.5))
    np.testing.assert_allclose(box.material.diffuse, (0.75, 0.25, 0.25))
    np.testing.assert_allclose(box.material.ambient, (0.75, 0.25, 0.25))  # ka follows kd
    # the original is what it was
    np.testing.assert_array_equal(node.transform, T.translate(1, 0, 0))
    np.testing.assert_array_equal(cam.eye, (0, 0, 5))
    np.testing.assert_array_equal(mat.diffuse, (0.5, 0.5, 0.5))
    np.testing.assert_array_equal(light.intensity, (1, 1, 1))
    # a frame renders what the same scene built by hand renders
    hand = lx.Scene()
    hand.add(node.mesh, lx.Material(diffuse=(0.75, 0.25, 0.25)), transform=want)
    hand.add_light(lx.PointLight(position=(0, 5, 0), intensity=0.5))
    a = lx.render(at, at.cameras["default"], W, H).color
    b = lx.render(hand, lx.Camera(eye=(2.5, 0, 5)), W, H).color
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("frame, message", [
    (11, "frame 11 is outside the animation (frames 0 to 10)"),
    (-1, "frame -1 is outside"), (2.5, "whole number")])
def test_scene_at_refuses_other_frames(frame, message):
    scene = _little_scene()[0]
    with pytest.raises(lx.LuxelError, match=message.replace("(", r"\(").replace(")", r"\)")):
        scene.at(frame)


def test_track_errors():
    node = lx.Node(name="n")
    with pytest.raises(lx.LuxelError, match="keys out of order"):
        Track(node, "translate", [(5, (0, 0, 0)), (2, (1, 1, 1))])
    with pytest.raises(lx.LuxelError, match="did you mean 'translate'"):
        Track(node, "translat", [(0, (0, 0, 0))])
    with pytest.raises(lx.LuxelError, match="needs an axis"):
        Track(node, "rotate", [(0, 0.0)])
    with pytest.raises(lx.LuxelError, match="outside the animation's frames 0 to 9"):
        Animation(10, tracks=[Track(node, "scale", [(0, 1.0), (10, 2.0)])])


# ================================================================ scene files

BASE = """\
camera: {eye: [0, 0, 5], target: [0, 0, 0]}
lights: [{type: point, position: [0, 4, 4]}]
materials: {red: {diffuse: [1, 0, 0]}}
meshes: {ball: {primitive: sphere, slices: 8, stacks: 4}}
nodes: [{name: ball, mesh: ball, material: red}]
animation:
  frames: 10
  tracks:
"""


@pytest.mark.parametrize("track, where, message", [
    ("- {target: nodes.bal.translate, keys: [{frame: 0, value: [0, 0, 0]}]}",
     "9:16: animation.tracks[0].target", "no node 'bal'; did you mean 'ball'?"),
    ("- {target: materials.red.diffuse, keys: [{frame: 5, value: 1}, {frame: 2, value: 0}]}",
     "9:76: animation.tracks[0].keys[1].frame", "keys out of order"),
    ("- {target: camera.eye, keys: [{frame: 12, value: [0, 0, 1]}]}",
     "9:43: animation.tracks[0].keys[0].frame", "frame 12 is outside the animation (frames 0 to 9)"),
    ('- {target: "lights[3].position", keys: [{frame: 0, value: [0, 0, 1]}]}',
     "9:16: animation.tracks[0].target", "there are 1 lights"),
    ("- {target: camera.ey, keys: [{frame: 0, value: [0, 0, 1]}]}",
     "9:16: animation.tracks[0].target", "did you mean 'eye'?"),
    ("- {target: camera.eye, keys: [{frame: 0, value: [0, 1]}]}",
     "9:53: animation.tracks[0].keys[0].value", "expected 3 numbers"),
    ("- {target: nodes.ball.rotate, keys: [{frame: 0, value: 0}]}",
     "9:7: animation.tracks[0]", "missing required key 'axis'"),
    ("- {target: materials.red.shininess, keys: [{frame: 0, value: -2}]}",
     "9:66: animation.tracks[0].keys[0].value", "must be in [0, inf]"),
    ("- {target: camera.eye, interpolation: cubic, keys: [{frame: 0, value: 1}]}",
     "9:43: animation.tracks[0].interpolation", "unknown interpolation 'cubic'"),
])
def test_file_errors_are_located(tmp_path, track, where, message):
    path = tmp_path / "s.yaml"
    path.write_text(BASE + "    " + track + "\n")
    with pytest.raises(lx.LuxelError) as info:
        lx.Scene.from_file(path)
    text = str(info.value)
    assert text.startswith(f"{path}:{where}: "), text
    assert message in text


def test_a_second_track_for_one_target(tmp_path):
    path = tmp_path / "s.yaml"
    key = "keys: [{frame: 0, value: [0, 0, 1]}]"
    path.write_text(BASE + f"    - {{target: camera.eye, {key}}}\n    - {{target: camera.eye, {key}}}\n")
    with pytest.raises(lx.LuxelError, match=r":10:16: animation\.tracks\[1\]\.target: a second "
                                            r"track for 'camera.eye' \(the first is at line 9\)"):
        lx.Scene.from_file(path)


def test_orbit_example_moves_what_it_says():
    scene = lx.Scene.from_file(ORBIT)
    a = scene.animation
    assert (a.frames, a.fps, len(a.tracks)) == (97, 24, 4)
    eye0, eye24 = scene.at(0).cameras["default"].eye, scene.at(24).cameras["default"].eye
    np.testing.assert_allclose(eye0, (0, 3, 7))
    np.testing.assert_allclose(eye24, (7, 3, 0))
    np.testing.assert_allclose(scene.at(96).cameras["default"].eye, eye0)
    radii = [np.hypot(*scene.at(k).cameras["default"].eye[[0, 2]]) for k in range(97)]
    assert 0.985 * 7 < min(radii) and max(radii) < 1.001 * 7       # smooth: round, not an octagon
    np.testing.assert_allclose(scene.at(48).lights[0].position, (5, 4, 4))
    ring = lambda k: next(n for n in scene.at(k).root.children if n.name == "ring")  # noqa: E731
    np.testing.assert_allclose(ring(48).transform, ring(0).transform, atol=1e-12)  # 360 degrees
    assert not np.allclose(ring(12).transform, ring(0).transform)


# ================================================================ the command line

def _run(*args):
    result = CliRunner().invoke(cli.main, [str(a) for a in args])
    return result.exit_code, result.output


def _pixels(path):
    return np.asarray(Image.open(path).convert("RGB"))


def test_render_frame_equals_animate_frame_bit_for_bit(tmp_path):
    code, out = _run("animate", ORBIT, "-o", tmp_path / "frames", "--frames", "10:31:10", *SIZE)
    assert code == 0, out
    assert sorted(os.listdir(tmp_path / "frames")) == [".luxel-animate.json", "0010.png",
                                                       "0020.png", "0030.png"]
    code, out = _run("render", ORBIT, "--frame", 20, "-o", tmp_path / "still.png", *SIZE)
    assert code == 0, out
    assert (tmp_path / "still.png").read_bytes() == (tmp_path / "frames" / "0020.png").read_bytes()
    scene = lx.Scene.from_file(ORBIT)
    np.testing.assert_array_equal(_pixels(tmp_path / "still.png"),
                                  lx.render(scene.at(20), scene.at(20).cameras["default"], W, H)
                                  .to_uint8())


def test_an_interrupted_run_resumes(tmp_path, monkeypatch):
    import luxel.animation as animation

    real, calls = animation.render_frame, []

    def interrupted(*args, **kwargs):
        calls.append(args[1])
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(animation, "render_frame", interrupted)
    out = tmp_path / "f"
    code, _ = _run("animate", ORBIT, "-o", out, "--frames", "0:5", *SIZE)
    assert code != 0 and calls == [0, 1, 2]
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == \
        ["0000.png", "0001.png"]                                  # complete files only
    assert not [p for p in out.iterdir() if p.suffix == ".tmp"]
    before = {p.name: p.stat().st_mtime_ns for p in out.glob("*.png")}
    monkeypatch.setattr(animation, "render_frame", real)
    code, text = _run("animate", ORBIT, "-o", out, "--frames", "0:5", *SIZE)
    assert code == 0 and "3 rendered, 2 already done" in text, text
    assert all(out.joinpath(n).stat().st_mtime_ns == t for n, t in before.items())
    # other options: nothing reused
    code, text = _run("animate", ORBIT, "-o", out, "--frames", "0:5", *SIZE, "--srgb")
    assert code == 0 and "5 rendered," in text, text


def test_videos_and_patterns(tmp_path):
    import imageio.v3 as iio

    code, out = _run("animate", ORBIT, "-o", tmp_path / "o.gif", "--frames", "0:4", *SIZE)
    assert code == 0, out
    gif = iio.imread(tmp_path / "o.gif", index=None)
    assert gif.shape[:3] == (4, H, W)
    code, out = _run("animate", ORBIT, "-o", tmp_path / "o.mp4", "--frames", "0:4", *SIZE,
                     "--fps", 12)
    assert code == 0, out
    video = iio.imread(tmp_path / "o.mp4", plugin="FFMPEG", index=None)
    assert video.shape[:3] == (4, H, W)
    code, out = _run("animate", ORBIT, "-o", tmp_path / "shot_%03d.png", "--frames", "2", *SIZE)
    assert code == 0, out
    stills = sorted(p.name for p in tmp_path.iterdir() if not p.name.startswith("."))
    assert stills == ["o.gif", "o.mp4", "shot_002.png"]        # the videos' frame folders are gone
    # H.264 (4:2:0 chroma) is lossy: close to the frame, not equal
    assert np.abs(video[2].astype(float) - _pixels(tmp_path / "shot_002.png")).mean() < 4


@pytest.mark.parametrize("args, message", [
    (["-o", "{tmp}/x.png"], "OUT must be a folder (frames/), an .mp4 or .gif file, or a frame pattern"),
    (["-o", "{tmp}/f", "--frames", "0:98"], "outside the frames (the animation has frames 0 to 96"),
    (["-o", "{tmp}/f", "--frames", "1:x"], "expected A:B or A:B:STEP"),
    (["-o", "{tmp}/no/f.mp4"], "does not exist"),
    (["-o", "{tmp}/f", "--camera", "side"], "no camera 'side'"),
])
def test_bad_animate_input_is_one_line_and_writes_nothing(tmp_path, args, message):
    code, out = _run("animate", ORBIT, *[a.format(tmp=tmp_path) for a in args], *SIZE)
    assert code == 2 and message in out and out.count("\n") == 1, out
    assert [p for p in tmp_path.rglob("*") if p.suffix in (".png", ".mp4", ".gif")] == []


def test_render_frame_outside_and_a_still_without_animation(tmp_path):
    code, out = _run("render", ORBIT, "--frame", 97, "-o", tmp_path / "x.png", *SIZE)
    assert code == 2 and "--frame 97: frame 97 is outside the animation (frames 0 to 96)" in out
    code, out = _run("animate", ROOT / "examples" / "shading_modes.yaml", "-o", tmp_path / "f")
    assert code == 2 and "no 'animation:' section" in out
    assert not (tmp_path / "x.png").exists() and not (tmp_path / "f").exists()


# ================================================================ Scene.to_file

def _tracks(scene):
    """Each track as plain data that does not depend on object identity."""
    return [(t.prop, t.interpolation, t.frames.tolist(), t.values.tolist(),
             None if t.axis is None else t.axis.tolist(),
             None if t.about is None else t.about.tolist()) for t in scene.animation.tracks]


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_to_file_keeps_the_animation(tmp_path, suffix):
    """orbit.yaml and a scene built in Python (a rotate track about an odd axis, a spot's
    direction, a camera's fovy, a material whose ka follows its animated kd) written by
    Scene.to_file and read back: the same tracks, and the same scene at every frame tried
    (the same bits rendered)."""
    orbit = lx.Scene.from_file(ORBIT)
    scene, node, mat, light, cam = _little_scene()
    spot = lx.SpotLight(position=(0, 4, 0), direction=(0.1, -1, 0.2), cutoff=0.5)
    scene.add_light(spot)
    scene.animation = Animation(11, 12, scene.animation.tracks + [
        Track(cam, "fovy", [(0, 0.7), (10, 1.1)], "smooth"),
        Track(spot, "direction", [(0, (0.3, -1, 0)), (7.5, (0, -1, 0.3))])])
    for original in (orbit, scene):
        path = tmp_path / f"s{suffix}"
        original.to_file(path)
        again = lx.Scene.from_file(path)
        assert again.animation.frames == original.animation.frames
        assert again.animation.fps == original.animation.fps
        assert _tracks(again) == _tracks(original)
        for k in (0, 3, 7, original.animation.frames - 1):
            a, b = original.at(k), again.at(k)
            ca, cb = (next(iter(s.cameras.values())) for s in (a, b))
            assert (ca.eye.tolist(), ca.fovy) == (cb.eye.tolist(), cb.fovy)
            assert [(M.tolist(), m.ambient.tolist(), m.diffuse.tolist()) for _, M, m in a.nodes()] \
                == [(M.tolist(), m.ambient.tolist(), m.diffuse.tolist()) for _, M, m in b.nodes()]
            assert [light.pack().tolist() for light in a.lights] == \
                [light.pack().tolist() for light in b.lights]
        a, b = original.at(5), again.at(5)
        np.testing.assert_array_equal(lx.render(a, next(iter(a.cameras.values())), 24, 18).color,
                                      lx.render(b, next(iter(b.cameras.values())), 24, 18).color)


def test_to_file_refuses_a_track_it_cannot_name(tmp_path):
    scene, node, *_ = _little_scene()
    node.name = None
    with pytest.raises(lx.LuxelError, match=r"animation.tracks\[0\] .* by its name, and this "
                                            r"node has none"):
        scene.to_file(tmp_path / "s.yaml")
    stray = lx.PointLight(position=(0, 1, 0))
    scene = lx.Scene()
    scene.animation = Animation(3, tracks=[Track(stray, "intensity", [(0, 1.0)])])
    with pytest.raises(lx.LuxelError, match="the animated PointLight is not in the scene"):
        scene.to_file(tmp_path / "s.yaml")
    assert not (tmp_path / "s.yaml").exists()
