"""Tests for ``luxel explain`` and ``luxel plot-transforms`` (luxel.cli)."""

import textwrap

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from luxel import cli

pytest.importorskip("matplotlib")

SCENE = textwrap.dedent("""\
    camera: {eye: [0, 1, 6], target: [0, 0.5, 0], fovy_degrees: 40}
    ambient: 0.1
    lights:
      - {type: point, position: [3, 5, 5], intensity: 8, d0: 1}
      - {type: directional, direction: [0, -1, 0], intensity: 0.3}
    materials:
      red: {diffuse: [0.8, 0.1, 0.1], specular: 1, shininess: 40}
    meshes:
      ball: {primitive: sphere, radius: 1, slices: 12, stacks: 6}
    nodes:
      - {mesh: ball, material: red, transforms: [translate: [0, 1, 0]]}
    """)


def run(*args):
    try:
        runner = CliRunner(mix_stderr=False)
    except TypeError:  # click >= 8.2
        runner = CliRunner()
    return runner.invoke(cli.main, [str(a) for a in args], catch_exceptions=False)


def one_line_error(result):
    assert result.exit_code == 2, (result.exit_code, result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("luxel: error: "), result.stderr
    assert "Traceback" not in result.stderr
    return lines[0]


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text(SCENE)
    return path


def test_explain_writes_a_contact_sheet(tmp_path, scene_file):
    out = tmp_path / "terms.png"
    result = run("explain", scene_file, "-o", out, "--width", 48, "--height", 36)
    assert result.exit_code == 0, result.stderr
    assert "wrote" in result.stdout and "2 of 2 lights" in result.stdout
    with Image.open(out) as im:
        wide = im.size
    one = tmp_path / "one.png"
    result = run("explain", scene_file, "-o", one, "--width", 48, "--height", 36,
                 "--light", 1, "--renderer", "raytrace", "--srgb")
    assert result.exit_code == 0, result.stderr
    assert "1 of 2 lights" in result.stdout
    with Image.open(one) as im:
        assert im.size[1] < wide[1] + 200  # one light row (plus the ray tracer's paths)
    assert not list(tmp_path.glob(".*.tmp"))


def test_explain_raster_shadows_add_each_lights_visibility(tmp_path, scene_file):
    plain, shadowed = tmp_path / "plain.png", tmp_path / "shadowed.png"
    for out, flags in ((plain, ()), (shadowed, ("--shadows", "--shadow-map-size", 256))):
        result = run("explain", scene_file, "-o", out, "--width", 48, "--height", 36, *flags)
        assert result.exit_code == 0, result.stderr
    with Image.open(plain) as a, Image.open(shadowed) as b:
        assert b.size[0] > a.size[0]  # one more column: each light's visible s
    line = one_line_error(run("explain", scene_file, "-o", tmp_path / "t.png", "--shadows",
                              "--shadow-map-size", 0))
    assert "explain: shadow_map_size must be" in line


def test_explain_light_out_of_range(tmp_path, scene_file):
    line = one_line_error(run("explain", scene_file, "-o", tmp_path / "t.png", "--light", 2))
    assert "--light 2" in line and "has 2 lights (lights 0 to 1)" in line
    assert not (tmp_path / "t.png").exists()


def test_explain_bad_input(tmp_path, scene_file):
    one_line_error(run("explain", tmp_path / "missing.yaml", "-o", tmp_path / "t.png"))
    assert "unknown image format" in one_line_error(run("explain", scene_file, "-o",
                                                        tmp_path / "t.xyz"))
    one_line_error(run("explain", scene_file, "--shading", "toon"))


def test_plot_transforms(tmp_path):
    out = tmp_path / "steps.png"
    result = run("plot-transforms", "rotate2d(30deg, about=(1, 1))", "scale2d(2, 1)", "-o", out)
    assert result.exit_code == 0, result.stderr
    assert "2 steps, 2D" in result.stdout
    assert np.asarray(Image.open(out)).shape[2] == 3
    out3 = tmp_path / "steps3.png"
    result = run("plot-transforms", "rotate_x(90deg) @ translate(1, 0, 0)", "-o", out3)
    assert result.exit_code == 0 and "2 steps, 3D" in result.stdout


@pytest.mark.parametrize("text, says", [
    ("rotate2d(30deg", "expected ',' or ')' at column 15"),
    ("spin(3)", "unknown step 'spin'"),
    ("__import__('os').system('true')", "unexpected"),
    ("scale2d(2deg)", "deg / ° only on a rotation's angle"),
    ("rotate2d(30deg) @", "expected a step"),
    ("translate2d(1)", "missing 1 required positional argument"),
])
def test_plot_transforms_malformed(tmp_path, text, says):
    line = one_line_error(run("plot-transforms", text, "-o", tmp_path / "s.png"))
    assert says in line
    assert not (tmp_path / "s.png").exists()


def test_plot_transforms_mixed_dimensions(tmp_path):
    line = one_line_error(run("plot-transforms", "rotate2d(1)", "rotate_x(1)", "-o",
                              tmp_path / "s.png"))
    assert "mix 2D" in line
