"""The area light (lx.AreaLight): shaded as the point light at its centre, its shadow the
mean of samples x samples shadow rays to its rectangle (POV-Ray's area_light).

References: the visibility of every pixel of a floor under a sphere, computed in NumPy
from the geometry alone (which of the grid's segments miss the sphere); the point light
at the centre, bit for bit, wherever only the shading is asked for; POV-Ray 3.7's own
area_light on the same scene (skipped without `povray`).
"""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import luxel as lx
from luxel import transforms as T

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from benchmarks.peers import povray  # noqa: E402

W, H = 40, 30
HALF_H = 2.0
CENTRE, RADIUS = np.array([0.3, 1.0, -0.2]), 0.6


def _light(**kw):
    args = dict(position=(-0.4, 3.0, 0.5), u=(2.0, 0.0, 0.0), v=(0.0, 0.4, 1.6),
                intensity=(6, 6, 6), samples=5)
    return lx.AreaLight(**{**args, **kw})


def _scene(light):
    scene = lx.Scene(ambient=(0.1,) * 3, background=(0.2, 0.2, 0.3))
    scene.add(lx.primitives.infinite_plane(), lx.Material(diffuse=0.8, specular=0.3, shininess=10))
    scene.add(lx.primitives.sphere(radius=RADIUS), lx.Material(diffuse=(0.8, 0.3, 0.2)),
              transform=T.translate(*CENTRE))
    scene.add_light(light)
    return scene


def _top():
    return lx.OrthographicCamera(eye=(0, 5, 0), target=(0, 0, 0), up=(0, 0, -1),
                                 height=2 * HALF_H, near=0.5, far=20)


def _floor_points():
    """World P (H, W, 3) of each pixel centre on y = 0 under _top() (x right, -z up)."""
    half_w = HALF_H * W / H
    P = np.zeros((H, W, 3))
    P[..., 0] = ((2.0 * (np.arange(W) + 0.5) / W - 1.0) * half_w)[None, :]
    P[..., 2] = (-(2.0 * (H - np.arange(H) - 0.5) / H - 1.0) * HALF_H)[:, None]
    return P


def _grid(light):
    """The n² sample points, from the light's own fields: cell centres of its rectangle."""
    n = light.samples
    f = (np.arange(n) + 0.5) / n - 0.5
    a, b = np.meshgrid(f, f)  # a along u (fastest), b along v
    return (light.position + a.reshape(-1, 1) * light.u + b.reshape(-1, 1) * light.v)


def _segment_hits_sphere(P, Q):
    """(H, W, K) whether the segment from each P (H, W, 3) to each Q (K, 3) meets the
    sphere: the nearest point of the segment to the centre lies inside it."""
    d = Q[None, None] - P[:, :, None]                                   # (H, W, K, 3)
    m = CENTRE - P[:, :, None]
    t = np.clip((d * m).sum(-1) / (d * d).sum(-1), 0.0, 1.0)
    nearest = P[:, :, None] + t[..., None] * d
    return ((nearest - CENTRE) ** 2).sum(-1) < RADIUS ** 2


def test_the_shadow_is_the_share_of_the_rectangles_points_the_floor_sees():
    light = _light()
    ex = lx.explain(_scene(light), _top(), W, H, renderer="raytrace", max_depth=0)
    P = _floor_points()
    seen = _segment_hits_sphere(P, _grid(light))
    expected = 1.0 - seen.mean(axis=-1)
    floor = ((P[..., [0, 2]] - CENTRE[[0, 2]]) ** 2).sum(-1) > (RADIUS + 0.05) ** 2
    got = ex.lights[0].visible
    assert np.isfinite(got[floor]).all()
    # exact shares k/n² (as float32), but a segment grazing the sphere may go either way:
    # a few pixels may differ by one sample
    diff = np.abs(got[floor] - expected[floor])
    assert (diff < 1e-6).mean() >= 0.99 and diff.max() <= 1.0 / light.samples ** 2 + 1e-6
    # a real penumbra: fully lit, fully shadowed and partly lit floor, each plenty
    share = expected[floor]
    assert (share == 1).sum() > 50 and (share == 0).sum() > 10 and ((share > 0) & (share < 1)).sum() > 50
    # the terms still sum to the colour, the diffuse term scaled by the visibility
    frame = lx.render(_scene(light), _top(), W, H, renderer="raytrace", max_depth=0)
    total = ex.ambient + ex.diffuse + ex.specular + ex.emission
    np.testing.assert_allclose(np.clip(total, 0, 1), frame.color, atol=1e-6)


def test_it_shades_as_the_point_light_at_its_centre():
    """Without shadows (either renderer), and with one sample, bit for bit."""
    area = _light()
    point = lx.PointLight(position=area.position, intensity=area.intensity, d0=area.d0)
    one = _light(samples=1)
    camera = lx.Camera(eye=(0.5, 3, 5), target=(0, 0.5, 0), fovy=math.radians(45))
    for kw in ({"renderer": "raytrace", "shadows": False}, {"renderer": "raster"},
               {"renderer": "raster", "shadows": True}):
        a = lx.render(_scene(area), camera, W, H, **kw).color
        b = lx.render(_scene(point), camera, W, H, **kw).color
        assert np.array_equal(a, b), kw
    a = lx.render(_scene(one), camera, W, H, renderer="raytrace").color
    b = lx.render(_scene(point), camera, W, H, renderer="raytrace").color
    assert np.array_equal(a, b)
    assert not np.array_equal(lx.render(_scene(area), camera, W, H, renderer="raytrace").color, b)


def test_sample_points_are_the_grids_cell_centres():
    light = _light(samples=3)
    np.testing.assert_allclose(light.sample_points(), _grid(light), atol=1e-15)
    assert np.allclose(light.sample_points().mean(axis=0), light.position)


@pytest.mark.parametrize("bad, message", [
    ({"samples": 0}, "samples must be in [1, 32]"), ({"samples": 2.5}, "whole number"),
    ({"samples": True}, "whole number"), ({"u": (1, 2)}, "u must be 3 numbers")])
def test_bad_arguments_are_one_line(bad, message):
    with pytest.raises(lx.LuxelError, match=message.replace("[", r"\[").replace("]", r"\]")):
        _light(**bad)


def test_scene_files_round_trip_and_refuse_a_fractional_count(tmp_path):
    path = tmp_path / "area.yaml"
    _scene(_light(samples=3)).to_file(path)
    text = path.read_text()
    assert "type: area" in text and "samples: 3" in text
    back = lx.Scene.from_file(path)
    assert back.lights == [_light(samples=3)]
    path.write_text(text.replace("samples: 3", "samples: 2.5"))
    with pytest.raises(lx.LuxelError) as err:
        lx.Scene.from_file(path)
    message = str(err.value)
    assert "\n" not in message and "samples" in message and f"{path}:" in message


@pytest.mark.skipif(not povray.available()[0], reason="POV-Ray (povray) is not installed")
def test_a_narrow_penumbra_agrees_with_pov_ray():
    """POV-Ray's area_light on a light far from its occluder (the penumbra a few pixels
    wide): the same shading from the centre, fall-off and grid. Where the penumbra is wide,
    POV-Ray's estimate is not the plain mean of its grid (it samples the grid by recursive
    subdivision of blocks), and 91-96 % of the pixels agree within 2/255 (n = 5-17)."""
    scene = lx.Scene(ambient=(0.12,) * 3, background=(0.3, 0.35, 0.45))
    board = lx.Texture.checker(squares=2, colors=((0.85, 0.85, 0.8), (0.55, 0.55, 0.5)),
                               texels_per_square=1)
    scene.add(lx.primitives.infinite_plane(),
              lx.Material(diffuse=1, specular=0.2, shininess=20, texture=board,
                          texture_filter="nearest", uv_scale=(0.5, 0.5)))
    scene.add(lx.primitives.sphere(radius=0.8),
              lx.Material(diffuse=(0.8, 0.2, 0.2), specular=0.4, shininess=30),
              transform=T.translate(-0.6, 0.8, 0.0))
    scene.add_light(lx.AreaLight(position=(-1.5, 5, 2), u=(2.5, 0, 0), v=(0, 0, 2.5),
                                 intensity=(7, 7, 7), samples=8))
    camera = lx.Camera(eye=(0.4, 2.6, 6.5), target=(0, 0.8, 0), fovy=math.radians(40), near=0.1,
                       far=1e7)
    ours = lx.render(scene, camera, 160, 120, renderer="raytrace", max_depth=1).to_uint8()
    theirs, _, _ = povray.render(povray.scene_to_pov(scene, camera, 160, 120, 1), 160, 120)
    close = (np.abs(ours.astype(int) - theirs.astype(int)) <= 2).all(axis=-1)
    assert close.mean() >= 0.999, f"{100 * close.mean():.3f} % within 2/255 of POV-Ray"
    # and the penumbra is there: a point light at the centre gives another picture
    scene.lights[0] = lx.PointLight(position=(-1.5, 5, 2), intensity=(7, 7, 7))
    hard = lx.render(scene, camera, 160, 120, renderer="raytrace", max_depth=1).to_uint8()
    assert (np.abs(ours.astype(int) - hard.astype(int)) > 2).any(axis=-1).sum() > 30
