"""Secondary rays' offsets do not depend on the size of the scene (SPEC §6).

A unit sphere stands on a floor 10⁵ units across. Every expectation is worked out again
with NumPy (camera rays, the sphere and the floor by their textbook formulas, eq. (26)
written out in tests/test_raytrace.py): a floor pixel is lit exactly when the segment to
the light misses the sphere (no light leaks under the sphere, no shadow where there is
none), and a lit point of the sphere has its whole light (no acne). The same scene
scaled by 10⁻³ and by 10³ (camera and light included, the light without fall-off) gives
the same picture.

An offset proportional to the scene's extent (as luxel had: 10⁻⁶ times the bounding
box's diagonal, 0.14 here, 14 % of the sphere's radius) fails all three: the floor's
shadow rays start 0.14 above it and pass under the sphere's contact point.
"""

import math

import numpy as np
import pytest

import luxel as lx
from helpers.model import dot as _dot, eq26, unit as _unit
from test_raytrace import camera_rays, interior, segment_meets_sphere, sphere_hit

W, H = 160, 120
FLOOR = {"ka": (0.2, 0.25, 0.2), "kd": (0.6, 0.7, 0.5), "ks": 0.0}
BALL = {"ka": (0.3, 0.1, 0.1), "kd": (0.8, 0.3, 0.2), "ks": 0.5, "n": 20.0}
LIGHT = (3.0, 4.0, 2.0)  # no fall-off: the picture cannot depend on the scale
AMBIENT = (0.3, 0.3, 0.3)


def _scene(scale):
    half = 0.5e5 * scale
    scene = lx.Scene(ambient=AMBIENT, background=(0.1, 0.1, 0.2))
    floor = lx.Mesh([[-half, 0, half], [half, 0, half], [half, 0, -half], [-half, 0, -half]],
                    [[0, 1, 2], [0, 2, 3]])
    scene.add(floor, lx.Material(ambient=FLOOR["ka"], diffuse=FLOOR["kd"], specular=0.0))
    M = np.diag([scale, scale, scale, 1.0])
    M[1, 3] = scale
    scene.add(lx.primitives.sphere(radius=1.0),
              lx.Material(ambient=BALL["ka"], diffuse=BALL["kd"], specular=BALL["ks"],
                          shininess=BALL["n"]), transform=M)
    scene.add_light(lx.PointLight(position=np.multiply(LIGHT, scale), intensity=0.9,
                                  attenuation=(1.0, 0.0, 0.0)))
    camera = lx.Camera(eye=np.multiply((0.5, 2.5, 6.0), scale),
                       target=np.multiply((0.2, 0.6, 0.0), scale), fovy=math.radians(40),
                       near=0.1 * scale, far=1e6 * scale)
    return scene, camera


def _expected():
    """The picture by hand at scale 1: (colour (H, W, 3), which pixels to check)."""
    light = [("point", LIGHT, 0.9, (1.0, 0.0, 0.0))]
    eye, d = camera_rays((0.5, 2.5, 6.0), (0.2, 0.6, 0.0), (0, 1, 0), math.radians(40), W, H)
    centre = np.array([0.0, 1.0, 0.0])
    ts, dist = sphere_hit(eye, d, centre, 1.0)
    tf = np.where(d[..., 1] < 0, -eye[1] / d[..., 1], np.inf)
    on_ball = ts < tf
    t = np.where(on_ball, ts, tf)[..., None]
    P = eye + t * d
    V = -_unit(d)
    N = np.where(on_ball[..., None], P - centre, (0.0, 1.0, 0.0))
    # Shadows: only the sphere casts one (the light is above the floor).
    miss = segment_meets_sphere(P, LIGHT, centre, 1.0)
    to_light = _unit(np.asarray(LIGHT) - P)
    lit = np.where(on_ball, True, miss > 1.0)[..., None] * 1.0
    colour = np.where(on_ball[..., None], eq26(P, N, V, BALL, light, AMBIENT, visibility=[lit]),
                      eq26(P, N, V, FLOOR, light, AMBIENT, visibility=[lit]))
    # Check away from the silhouette, the shadow's edge and the terminator (a pixel's ray
    # there may fall either side in float), and short of the horizon.
    keep = np.abs(dist - 1.0) > 0.02
    keep &= np.where(on_ball, np.abs(_dot(_unit(N), to_light)) > 0.02, np.abs(miss - 1.0) > 0.01)
    keep &= t[..., 0] < 200.0
    return np.clip(colour, 0.0, 1.0), keep, on_ball


def test_unit_sphere_on_a_huge_floor_has_exact_shadows_and_no_acne():
    scene, camera = _scene(1.0)
    frame = lx.render(scene, camera, W, H, renderer="raytrace")
    expected, keep, on_ball = _expected()
    keep &= interior(frame.face_id)
    assert keep.sum() > 0.6 * W * H
    # both shadowed floor pixels and the sphere's dark side are among those checked
    shadowed = keep & ~on_ball & (expected[..., 1] < 0.2)
    assert shadowed.sum() > 300 and (keep & on_ball).sum() > 1500
    np.testing.assert_allclose(frame.color[keep], expected[keep], atol=1e-5)


@pytest.mark.parametrize("scale", [1e-3, 1e3])
def test_the_same_scene_scaled_gives_the_same_picture(scale):
    base = lx.render(*_scene(1.0), W, H, renderer="raytrace")
    scaled = lx.render(*_scene(scale), W, H, renderer="raytrace")
    np.testing.assert_array_equal(scaled.face_id, base.face_id)
    np.testing.assert_allclose(scaled.color, base.color, atol=1e-5)
