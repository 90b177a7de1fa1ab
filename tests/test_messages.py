"""Small things a new user meets: messages that say the unit, quote what was given, and a
hint when the rasterizer is asked to show mirrors or glass."""

import importlib

import numpy as np
import pytest
from click.testing import CliRunner

import luxel as lx
from luxel import cli

render_module = importlib.import_module("luxel.render")


def test_fovy_message_says_radians_and_fovy_degrees():
    with pytest.raises(lx.LuxelError) as err:
        lx.Camera(fovy=45)
    message = str(err.value)
    assert "radians" in message and "fovy_degrees" in message and message.endswith("got 45")


def test_a_colour_is_reported_as_given():
    with pytest.raises(lx.LuxelError) as err:
        lx.Material(diffuse="red")
    assert str(err.value).endswith("got 'red'")
    with pytest.raises(lx.LuxelError) as err:
        lx.Material(diffuse=-1)
    assert str(err.value).endswith("got -1")
    with pytest.raises(lx.LuxelError) as err:
        lx.Material(specular=list(range(10_000)))
    assert len(str(err.value)) < 120                         # a long value is shortened


MIRROR = """\
camera: {eye: [0, 0, 4], target: [0, 0, 0]}
materials: {chrome: {diffuse: 0.05, reflectivity: 0.9}, plain: {diffuse: 0.5}}
meshes: {ball: {primitive: sphere, slices: 8, stacks: 4}}
nodes: [{name: mirror_ball, mesh: ball, material: chrome}, {mesh: ball, material: plain}]
"""


@pytest.mark.parametrize("renderer, hinted", [("raster", True), ("raytrace", False)])
def test_mirrors_rasterized_get_a_hint(monkeypatch, tmp_path, renderer, hinted):
    (tmp_path / "m.yaml").write_text(MIRROR)
    black = np.zeros((4, 4, 3), np.float32)
    frame = lx.Frame(black, black[..., 0], black[..., 0].astype(np.int32))
    monkeypatch.setattr(render_module, "render", lambda *a, **k: frame)   # no kernels needed
    result = CliRunner().invoke(cli.main, ["render", str(tmp_path / "m.yaml"), "-o",
                                           str(tmp_path / "m.png"), "--renderer", renderer],
                                catch_exceptions=False)
    assert result.exit_code == 0, result.stderr
    notes = [line for line in result.stderr.splitlines() if line.startswith("luxel: note:")]
    if hinted:
        assert len(notes) == 1 and "mirror_ball" in notes[0] and "--renderer raytrace" in notes[0]
    else:
        assert notes == []
