"""The ray tracer's shortcuts give the answers of the general code they stand in for.

- shadow rays when every triangle is opaque and no texel is cut out
  (``trace._through_spheres``): the same transmission as the general walk of nearest
  hits (``trace.transmission`` with the shortcut off), bit for bit;
- pixels outside ``pipeline.seen_tiles`` (rays that meet nothing, not traced): the
  same pixels as when every pixel is traced, bit for bit, and no pixel outside them
  sees anything in the full trace;
- ``borrow.borrow``: views that read the same data and leave the owners' reference
  counts as they were.
"""

import math
import sys

import numpy as np
import pytest
from numba import njit

import luxel as lx
from luxel.raytrace import pipeline, trace
from luxel.raytrace.records import TILE_BITS
from luxel._numba.borrow import borrow
from luxel.raytrace.bvh import STACK_SIZE
from luxel.shading.textures import pack_textures


def _translate(x, y, z):
    M = np.eye(4)
    M[:3, 3] = (x, y, z)
    return M


def _shadow_scene():
    """Glass spheres (one inside another, one touching the floor), opaque boxes, a floor."""
    scene = lx.Scene()
    glass = lambda kt: lx.Material(diffuse=0.0, transparency=kt, ior=1.5)
    scene.add(lx.primitives.plane(width=8, depth=8), lx.Material(diffuse=0.8))
    scene.add(lx.primitives.sphere(radius=1.0), glass(0.9), transform=_translate(0, 1, 0))
    scene.add(lx.primitives.sphere(radius=0.4), glass((0.5, 0.7, 0.0)),
              transform=_translate(0, 1, 0))
    scene.add(lx.primitives.sphere(radius=0.5), glass(0.6), transform=_translate(1.8, 0.5, 0.3))
    scene.add(lx.primitives.cube(size=0.6), lx.Material(diffuse=(0.8, 0.2, 0.1)),
              transform=_translate(-1.5, 0.3, 0.8))
    scene.add(lx.primitives.cube(size=0.5), lx.Material(diffuse=0.5),
              transform=_translate(0.9, 2.6, -0.4))
    return scene


@njit
def _transmissions(points, light, geometry, materials, textures, eps, see_through):
    out = np.empty((points.shape[0], 3))
    scratch = (np.empty(STACK_SIZE, np.int32), np.empty(STACK_SIZE))
    for i in range(points.shape[0]):
        P = (points[i, 0], points[i, 1], points[i, 2])
        out[i] = trace.transmission(P, light, geometry, materials, textures, eps, scratch,
                                    see_through, True)
    return out


@pytest.mark.parametrize("light_position", [(0.3, 6.0, 0.2), (4.0, 1.0, -0.5), (-2.0, 3.0, 3.0)])
def test_opaque_triangle_shortcut_equals_the_general_shadow_walk(light_position):
    scene = _shadow_scene()
    scene.add_light(lx.PointLight(position=light_position, intensity=1.0))
    draw = scene.flatten()
    geometry, _ = pipeline.prepare_geometry(draw, True)
    assert len(geometry[13]) == 3 and len(geometry[10]) > 0  # analytic spheres and triangles
    texels, table, n_levels = pack_textures(draw.textures)
    textures = (texels, table, n_levels, np.zeros(1, bool))
    rng = np.random.default_rng(5)
    points = np.concatenate([
        np.column_stack([rng.uniform(-4, 4, 3000), np.full(3000, 1e-6), rng.uniform(-4, 4, 3000)]),
        rng.uniform((-3, 0, -3), (3, 3, 3), (3000, 3)),          # anywhere, inside spheres too
    ])
    args = (points, draw.lights[0], geometry, draw.materials, textures, 1e-6)
    fast = _transmissions(*args, False)
    general = _transmissions(*args, True)  # "see through" turns the shortcut off
    np.testing.assert_array_equal(fast, general)
    # the cases the shortcut must handle all occur: blocked, free, and through glass
    assert (fast == 0).all(axis=1).mean() > 0.01
    assert (fast == 1).all(axis=1).mean() > 0.01
    partial = ~((fast == 0).all(axis=1) | (fast == 1).all(axis=1))
    assert partial.mean() > 0.01


def test_opaque_triangle_shortcut_renders_as_the_general_walk():
    """The same picture when the shortcut is on (nothing cut out) and off (an alpha
    texture in the scene, on a tiny triangle inside an opaque box, where no ray reaches)."""
    scene = _shadow_scene()
    scene.add_light(lx.PointLight(position=(0.3, 6.0, 0.2), intensity=(20, 20, 20)))
    cam = lx.Camera(eye=(0, 3, 6), target=(0, 0.8, 0), fovy=math.radians(45))
    plain = lx.render(scene, cam, 64, 48, renderer="raytrace")
    rgba = np.zeros((2, 2, 4), np.uint8)
    rgba[..., 3] = 255
    rgba[0, 0, 3] = 0
    hidden = lx.primitives.plane(width=0.01, depth=0.01)
    scene.add(hidden, lx.Material(texture=lx.Texture(rgba)), transform=_translate(-1.5, 0.3, 0.8))
    assert scene.flatten().textures[-1].has_alpha
    other = lx.render(scene, cam, 64, 48, renderer="raytrace")
    np.testing.assert_array_equal(plain.color, other.color)


def _window_scene(primitive):
    """A small model off the centre of the view: a small part of the image sees it."""
    scene = lx.Scene(background=(0.2, 0.3, 0.4))
    shape = {"mesh": lx.primitives.torus(), "sphere": lx.primitives.sphere(),
             "box": lx.primitives.cube()}[primitive]
    scene.add(shape, lx.Material(diffuse=(0.8, 0.5, 0.2), reflectivity=0.3),
              transform=_translate(1.4, 0.6, 0.0) @ np.diag([0.6, 0.6, 0.6, 1.0]))
    scene.add_light(lx.PointLight(position=(2, 4, 5), intensity=(20, 20, 20)))
    return scene


WINDOW_CAMERAS = {
    "perspective": lx.Camera(eye=(0, 0, 5), target=(0, 0, 0), fovy=math.radians(50)),
    "orthographic": lx.OrthographicCamera(eye=(0, 0, 5), target=(0, 0, 0), height=5.0),
    "beside": lx.Camera(eye=(1.4, 0.6, 0.9), target=(3, 2, -4), fovy=math.radians(70)),
    "behind": lx.Camera(eye=(1.4, 0.6, 3), target=(1.4, 0.6, 9)),
}


@pytest.mark.parametrize("primitive", ["mesh", "sphere", "box"])
@pytest.mark.parametrize("view", list(WINDOW_CAMERAS))
@pytest.mark.parametrize("samples", [1, 4])
def test_pixels_outside_the_seen_tiles_are_those_of_a_full_trace(primitive, view, samples,
                                                                 monkeypatch):
    scene, camera = _window_scene(primitive), WINDOW_CAMERAS[view]
    W, H = 52, 36   # not whole tiles
    seen = pipeline.seen_tiles(pipeline.cached_geometry(scene.flatten(), True)[0], camera, W, H)
    windowed = lx.render(scene, camera, W, H, renderer="raytrace", samples=samples)
    monkeypatch.setattr(pipeline, "seen_tiles", lambda geometry, camera, w, h: np.ones_like(seen))
    full = lx.render(scene, camera, W, H, renderer="raytrace", samples=samples)
    for a, b in ((windowed.color, full.color), (windowed.depth, full.depth),
                 (windowed.face_id, full.face_id)):
        np.testing.assert_array_equal(a, b)
    T = 1 << TILE_BITS
    assert seen.shape == (-(-H // T), -(-W // T))
    inside = np.repeat(np.repeat(seen, T, 0), T, 1)[:H, :W][::-1] == 1  # rows from the top
    assert not (full.face_id[~inside] != -1).any()
    if view in ("perspective", "orthographic"):  # the model is seen, in a part of the view
        assert 0 < inside.mean() < 0.5 and (full.face_id[inside] != -1).any()
    if view == "behind":   # the model is behind the eye: nothing is traced
        assert not seen.any()
    if view == "beside" and primitive != "mesh":  # its one box reaches behind the eye:
        assert seen.all()                           # everything is traced


def test_seen_tiles_follow_a_mesh_closer_than_its_bounding_box():
    """A torus seen face on: the tiles in its hole and its box's corners are not traced
    (the BVH's boxes below the root hug it), and every pixel that sees it is."""
    scene = lx.Scene()
    scene.add(lx.primitives.torus(major_radius=1.0, minor_radius=0.2), lx.Material(),
              transform=lx.transforms.rotate_x(math.pi / 2))
    camera = lx.Camera(eye=(0, 0, 4), target=(0, 0, 0), fovy=math.radians(45))
    W = H = 128
    seen = pipeline.seen_tiles(pipeline.cached_geometry(scene.flatten(), True)[0], camera, W, H)
    frame = lx.render(scene, camera, W, H, renderer="raytrace")
    inside = np.repeat(np.repeat(seen, 8, 0), 8, 1)[::-1] == 1
    assert not (frame.face_id[~inside] != -1).any()
    assert not inside[H // 2, W // 2] and not inside[8, 8] and not inside[-8, -8]


@njit
def _sum_borrowed(arrays):
    a, (b, k) = borrow(arrays)
    return a.sum() + k * b.sum()


def test_borrowed_views_read_the_same_data_and_count_nothing():
    a, b = np.arange(5.0), np.arange(6.0).reshape(2, 3)
    before = sys.getrefcount(a), sys.getrefcount(b)
    for _ in range(100):
        assert _sum_borrowed((a, (b, 2.0))) == a.sum() + 2.0 * b.sum()
    assert (sys.getrefcount(a), sys.getrefcount(b)) == before
    assert borrow.__name__ == "borrow" and borrow(a) is a  # plain Python: the identity
