"""Analytic infinite planes and boxes (raytrace/shapes.py), in both renderers.

Expectations come from independent routes: the plane by its textbook intersection and
eq. (26) written out (tests/test_raytrace.py's reference maths), its checker as
floor(u s) + floor(v s) parity; a box against the same cube traced as its 12 triangles
(Möller–Trumbore through the BVH, ``analytic=False``), which is exact for a flat-faced
solid, under a transform that shears and scales it unevenly.
"""

import math

import numpy as np
import pytest

import luxel as lx
from luxel import transforms as T
from luxel.geometry.primitives import plane_frame
from helpers.model import eq26, unit as _unit
from test_raytrace import camera_rays, interior

W, H = 96, 72
CAMERA = dict(eye=(0.5, 2.0, 6.0), target=(0.0, 0.0, -2.0), up=(0, 1, 0), fovy=math.radians(50))
A, B = (0.9, 0.6, 0.1), (0.1, 0.3, 0.8)


def _floor_scene(material, normal=(0, 1, 0), offset=-0.5, **scene):
    s = lx.Scene(**scene)
    s.add(lx.primitives.infinite_plane(normal=normal, offset=offset), material)
    return s, lx.Camera(near=0.1, far=1e6, **CAMERA)


def _floor_hits(normal=(0, 1, 0), offset=-0.5):
    """Where each pixel's ray meets the plane n.x = offset: (P (H, W, 3), hit mask, d)."""
    n = _unit(normal)
    eye, d = camera_rays(CAMERA["eye"], CAMERA["target"], CAMERA["up"], CAMERA["fovy"], W, H)
    t = (offset - eye @ n) / (d @ n)
    hit = (t > 0.1) & (t < 1e6)
    return eye + np.where(hit, t, 0.0)[..., None] * d, hit, d


@pytest.mark.parametrize("normal, offset", [((0, 1, 0), -0.5), ((0.2, 1.0, -0.3), -0.8)])
def test_infinite_plane_is_lit_by_eq26_everywhere_up_to_the_horizon(normal, offset):
    mat = {"ka": (0.2, 0.3, 0.25), "kd": (0.6, 0.5, 0.4), "ks": 0.4, "n": 12.0}
    lights = [("point", (1.0, 3.0, 1.0), 2.0, (1.0, 0.2, 0.0))]
    scene, camera = _floor_scene(lx.Material(ambient=mat["ka"], diffuse=mat["kd"],
                                             specular=mat["ks"], shininess=mat["n"]),
                                 normal, offset, ambient=(0.3, 0.3, 0.3))
    scene.add_light(lx.PointLight(position=(1.0, 3.0, 1.0), intensity=2.0,
                                  attenuation=(1.0, 0.2, 0.0)))
    frame = lx.render(scene, camera, W, H, renderer="raytrace")
    P, hit, d = _floor_hits(normal, offset)
    N = np.broadcast_to(_unit(normal), P.shape)
    expected = np.clip(eq26(P, N, -d, mat, lights, (0.3, 0.3, 0.3)), 0, 1)
    assert hit.mean() > 0.3 and not hit.all()            # floor and sky both in view
    assert np.array_equal(frame.face_id >= 0, hit)       # the same horizon, to the pixel
    np.testing.assert_allclose(frame.color[hit], expected[hit], atol=1e-5)


def test_checker_on_the_infinite_plane_is_the_exact_pattern_with_no_blur_at_the_horizon():
    """Unlit (Ia = 1, ka = 1, no lights): every floor pixel is exactly one of the checker's
    two colours, even where a square is far smaller than a pixel — with the trilinear
    filter set, which on a texture would blur them to their mean there."""
    board = lx.Texture.checker(squares=2, colors=(A, B), texels_per_square=4)
    mat = lx.Material(ambient=1.0, diffuse=0.0, texture=board, texture_filter="trilinear",
                      uv_scale=(0.5, 0.25), uv_offset=(0.1, 0.3))
    scene, camera = _floor_scene(mat, ambient=1.0)
    frame = lx.render(scene, camera, W, H, renderer="raytrace")
    P, hit, _ = _floor_hits()
    origin, U, V = plane_frame(np.array([0.0, 1.0, 0.0]), -0.5)
    u, v = (P - origin) @ U, (P - origin) @ V              # the planar map: u = x, v = -z
    assert np.allclose(u[hit], P[hit][:, 0]) and np.allclose(v[hit], -P[hit][:, 2])
    tu, tv = 0.5 * u + 0.1, 0.25 * v + 0.3                  # the material's uv transform
    odd = (np.floor(2 * tu) + np.floor(2 * tv)) % 2 == 1
    expected = np.where(odd[..., None], B, A)
    # away from the squares' edges (a pixel centre within rounding of one may go either way)
    fu, fv = (2 * tu) % 1.0, (2 * tv) % 1.0
    clear = hit & (np.minimum(fu, 1 - fu) > 1e-6) & (np.minimum(fv, 1 - fv) > 1e-6)
    assert clear.sum() > 0.99 * hit.sum()
    np.testing.assert_allclose(frame.color[clear], expected[clear], atol=1e-6)
    far = clear & (np.linalg.norm(P - CAMERA["eye"], axis=-1) > 200)   # squares << a pixel
    assert far.sum() > 20


def test_rasterizer_draws_the_infinite_plane_up_to_the_far_plane():
    """The rasterizer's quad over the view covers what the ray tracer's exact plane does
    (shadows off, no secondary rays: the same eq. (26) per pixel, SPEC §6)."""
    scene, _ = _floor_scene(lx.Material(ambient=0.2, diffuse=(0.6, 0.5, 0.4), specular=0.3),
                            ambient=0.5)
    scene.add_light(lx.PointLight(position=(1.0, 3.0, 1.0), intensity=2.0, d0=1.0))
    scene.add(lx.primitives.sphere(radius=0.5), lx.Material(diffuse=(0.8, 0.2, 0.2)),
              transform=T.translate(0, 0, -2))
    for far in (50.0, 1e5):
        camera = lx.Camera(near=0.1, far=far, **CAMERA)
        ras = lx.render(scene, camera, W, H, shading="phong")
        ray = lx.render(scene, camera, W, H, renderer="raytrace", shadows=False, max_depth=0,
                        analytic=False)
        # which object each pixel sees: -1 nothing, 0 the plane (faces 0, 1), 1 the sphere
        objects = [np.where(f.face_id < 0, -1, np.where(f.face_id <= 1, 0, 1)) for f in (ras, ray)]
        # the same horizon and far edge (edge pixels: snapped vertices vs exact rays)
        assert (objects[0] != objects[1]).mean() < 0.01
        both = interior(objects[0]) & (objects[0] == 0)
        assert both.sum() > 0.4 * W * H
        assert np.abs(ras.color[both] - ray.color[both]).max() <= 1 / 255
        assert np.abs(ras.depth[both] - ray.depth[both]).max() <= 1e-5
    # the scene's own DrawList keeps its stand-in square
    draw = scene.flatten()
    assert np.abs(draw.positions[:4]).max() <= 1.0


@pytest.mark.parametrize("textured", [False, True])
def test_box_under_an_affine_transform_is_traced_as_its_exact_solid(textured):
    """A sheared, unevenly scaled, rotated cube: exact box (analytic) and its triangles
    give the same picture — the same face ids, colours, depths — with shadows and a
    mirror floor (secondary rays) and, textured, the cube's own UVs."""
    M = (T.translate(0.2, 0.1, -2.0) @ T.rotate_y(0.6) @ T.rotate_x(0.3)
         @ np.array([[1.0, 0.4, 0.0, 0.0], [0.0, 0.7, 0.0, 0.0], [0.0, 0.2, 1.3, 0.0],
                     [0.0, 0.0, 0.0, 1.0]]))
    tex = {} if not textured else dict(texture=lx.Texture.checker(squares=4, colors=(A, B)),
                                       texture_filter="nearest")
    scene = lx.Scene(ambient=0.3)
    scene.add(lx.primitives.plane(width=8, depth=8),
              lx.Material(diffuse=0.4, reflectivity=0.4), transform=T.translate(0, -1.0, 0))
    scene.add(lx.primitives.cube(size=1.4), lx.Material(diffuse=(0.7, 0.5, 0.3), specular=0.5,
                                                        shininess=20, **tex), transform=M)
    scene.add_light(lx.PointLight(position=(2.0, 4.0, 3.0), intensity=1.5, d0=1.0))
    camera = lx.Camera(near=0.1, far=100, **CAMERA)
    exact = lx.render(scene, camera, W, H, renderer="raytrace")
    mesh = lx.render(scene, camera, W, H, renderer="raytrace", analytic=False)
    on_box = (exact.face_id >= 2) & (exact.face_id < 14)
    assert on_box.sum() > 200 and len(np.unique(exact.face_id[on_box] // 2)) == 3  # 3 sides
    inner = interior(exact.face_id) & interior(mesh.face_id)
    assert inner.mean() > 0.7
    assert np.array_equal(exact.face_id[inner], mesh.face_id[inner])
    np.testing.assert_allclose(exact.color[inner], mesh.color[inner], atol=1e-5)
    np.testing.assert_allclose(exact.depth[inner], mesh.depth[inner], atol=1e-6)
    assert (exact.face_id != mesh.face_id).mean() < 0.05    # only along the edges


def test_infinite_plane_in_a_scene_file_round_trips(tmp_path):
    text = """
camera: {eye: [0, 2, 5], target: [0, 0, 0]}
ambient: 0.3
lights: [{type: point, position: [0, 4, 2], intensity: 2}]
materials: {floor: {diffuse: 0.8}}
meshes: {floor: {primitive: infinite_plane, normal: [0, 2, 0.5], offset: -1}}
nodes: [{mesh: floor, material: floor}]
"""
    (tmp_path / "s.yaml").write_text(text)
    scene = lx.Scene.from_file(tmp_path / "s.yaml")
    source = scene.flatten().parts[0][0].mesh.source
    assert source["primitive"] == "infinite_plane" and source["offset"] == -1.0
    assert np.allclose(source["normal"], _unit((0, 2, 0.5)))
    scene.to_file(tmp_path / "back.yaml")
    again = lx.Scene.from_file(tmp_path / "back.yaml")
    camera = next(iter(scene.cameras.values()))
    a = lx.render(scene, camera, 32, 24, renderer="raytrace")
    b = lx.render(again, camera, 32, 24, renderer="raytrace")
    assert (a.face_id >= 0).mean() > 0.3
    np.testing.assert_array_equal(a.color, b.color)
    with pytest.raises(lx.LuxelError, match="normal"):
        lx.primitives.infinite_plane(normal=(0, 0, 0))
