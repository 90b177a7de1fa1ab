"""shading.illumination's batch form against its scalar form and against NumPy (SPEC §3),
and the rasterizer's per-pixel building blocks against independent references: the
perspective barycentrics of raster/shade.py and the clip outcodes of raster/clip.py."""

import numpy as np
import pytest

import luxel as lx
from helpers.model import eq26, light_tuple
from luxel.raster import clip as clipping
from luxel.raster.shade import face_adjugate, perspective_barycentrics
from luxel.shading import illumination as il

RNG = np.random.default_rng(26)

LIGHTS = {
    "point": lx.PointLight(position=(1.0, 2.0, 3.0), intensity=(6.0, 5.0, 4.0), d0=1.0),
    "point, quadratic": lx.PointLight(position=(-2.0, 1.0, 0.5), intensity=(1.0, 2.0, 3.0),
                                      attenuation=(0.5, 0.2, 0.1)),
    "directional": lx.DirectionalLight(direction=(0.3, -1.0, -0.6), intensity=(0.9, 0.8, 0.7)),
    "spot": lx.SpotLight(position=(0.0, 3.0, 1.0), direction=(0.0, -1.0, -0.2),
                         intensity=(5.0, 5.0, 5.0), cutoff=np.radians(35), exponent=8),
}
MATERIALS = [
    lx.Material(ambient=0.2, diffuse=(0.8, 0.3, 0.2), specular=(1.0, 1.0, 1.0), shininess=40),
    lx.Material(diffuse=(0.1, 0.9, 0.4), specular=(0.5, 0.2, 0.9), shininess=7.5,
                emission=(0.05, 0.0, 0.1)),
    lx.Material(diffuse=0.6, specular=0.3, shininess=1),
    lx.Material(diffuse=0.6, specular=0.7, shininess=0),
    lx.Material(diffuse=0.6, specular=0.7, shininess=300),
]


def random_points(n):
    """Points around the origin with unit normals (a third facing away from the lights),
    unit view vectors, and one point exactly at the first light."""
    P = RNG.normal(size=(3, n))
    P[:, 0] = LIGHTS["point"].position
    N = RNG.normal(size=(3, n))
    N /= np.linalg.norm(N, axis=0)
    V = np.array([[0.0], [0.5], [5.0]]) - P
    V /= np.linalg.norm(V, axis=0)
    return P, N, V


def scalar_parts(P, N, V, rows, materials, lights, ambient, model):
    base, extra = np.empty_like(P), np.empty_like(P)
    visibility = np.ones((len(lights), 3))
    for i in range(P.shape[1]):
        b, e = il.illuminate_parts(tuple(P[:, i]), tuple(N[:, i]), tuple(V[:, i]),
                                   materials[rows[i]], lights, ambient, model, visibility)
        base[:, i], extra[:, i] = b, e
    return base, extra


def numpy_model(P, N, V, rows, materials, lights, ambient, model):
    """(base, extra) of eq. (26) by the tests' own NumPy model of SPEC §3 (helpers.model, no
    luxel code), at points (3, n) with the packed materials ``materials[rows]`` and the
    luxel ``lights``."""
    m = materials[rows]
    mat = {"ka": m[:, 0:3], "kd": m[:, 3:6], "ks": m[:, 6:9], "ke": m[:, 9:12], "n": m[:, 12]}
    base, extra = eq26(P.T, N.T, V.T, mat, [light_tuple(light) for light in lights], ambient,
                       "blinn" if model == il.SPECULAR_BLINN else "phong", parts=True)
    return base.T, extra.T


@pytest.mark.parametrize("model", [il.SPECULAR_PHONG, il.SPECULAR_BLINN], ids=["phong", "blinn"])
@pytest.mark.parametrize("light_names", [["point"], ["point, quadratic"], ["directional"],
                                         ["spot"], list(LIGHTS)], ids=lambda x: "+".join(x))
@pytest.mark.parametrize("runs", [False, True], ids=["material per point", "runs of materials"])
def test_batch_matches_scalar_bit_for_bit_and_numpy(light_names, model, runs):
    n = 1500
    P, N, V = random_points(n)
    rows = RNG.integers(0, len(MATERIALS), n).astype(np.int32)
    if runs:  # as a batch of fragments usually is: long runs of one material
        rows = np.sort(rows)
    materials = np.array([m.pack() for m in MATERIALS])
    lights = np.array([LIGHTS[name].pack() for name in light_names])
    ambient = np.array([0.3, 0.2, 0.1])
    base, extra = np.empty_like(P), np.empty_like(P)
    il.illuminate_batch(P, N, V, rows, materials, lights, ambient, model, base, extra,
                        il.NO_TERMS)
    b_ref, e_ref = scalar_parts(P, N, V, rows, materials, lights, ambient, model)
    assert np.array_equal(base, b_ref) and np.array_equal(extra, e_ref)
    b_np, e_np = numpy_model(P, N, V, rows, materials, [LIGHTS[name] for name in light_names],
                             ambient, model)
    np.testing.assert_allclose(base, b_np, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(extra, e_np, rtol=1e-10, atol=1e-12)
    assert (base > ambient.min() * 0.2).any() and (extra > 0.01).any()  # lights do reach


def test_power_is_pow_within_a_few_ulp():
    x = RNG.uniform(0, 1, 2000)
    for n in (0, 1, 2, 3, 5, 40, 127, 128, 1000, 4096):
        got = np.array([il.power(v, float(n)) for v in x])
        np.testing.assert_allclose(got, x ** n, rtol=1e-12, atol=1e-300)
    for n in (0.5, 7.25, 4097.0, 1e6):  # not small integers: pow itself
        np.testing.assert_allclose([il.power(v, n) for v in x[:50]], x[:50] ** n, rtol=1e-15,
                                   atol=1e-300)
    assert il.power(0.0, 0.0) == 1.0 and il.power(0.0, 3.0) == 0.0


@pytest.mark.parametrize("exponent", [0.0, 1.0, 2.0, 40.0, 127.0, 4096.0, 7.5, 5000.0])
def test_power_batch_matches_power(exponent):
    x = RNG.uniform(0, 1, 777)
    result = np.empty(777)
    il.power_batch(x.copy(), exponent, result)
    assert np.array_equal(result, [il.power(a, exponent) for a in x])


def _clip_of(points, camera, aspect):
    M = camera.projection_matrix(aspect) @ camera.view_matrix()
    return np.c_[points, np.ones(len(points))] @ M.T


def test_perspective_barycentrics_recover_the_surface_point():
    """Pick points on random faces by their barycentrics, project them with an independent
    matrix product, and recover the barycentrics from the NDC point alone."""
    camera = lx.Camera(eye=(0.3, 0.2, 4.0), target=(0, 0, 0), fovy=np.radians(50))
    corners = RNG.uniform(-1.5, 1.5, size=(200, 3, 3))
    clip = _clip_of(corners.reshape(-1, 3), camera, 1.5)
    faces = np.arange(600, dtype=np.int32).reshape(200, 3)
    b = RNG.dirichlet([1, 1, 1], size=200)
    world = np.einsum("fk,fkd->fd", b, corners)
    c = _clip_of(world, camera, 1.5)
    ndc = c[:, :2] / c[:, 3:4]
    for f in range(200):
        got = perspective_barycentrics(face_adjugate(clip, faces, f), *ndc[f])
        np.testing.assert_allclose(got[:3], b[f], atol=1e-9)
        assert got[3] != 0.0


def test_perspective_barycentrics_outside_the_face_and_degenerate_faces():
    adj = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, -1.0, 1.0)  # b = (px, py, 1 − px − py)
    np.testing.assert_allclose(perspective_barycentrics(adj, 0.2, 0.3)[:3], (0.2, 0.3, 0.5))
    # just outside the face (an edge pixel): extrapolated, as OpenGL's plane equations
    np.testing.assert_allclose(perspective_barycentrics(adj, -0.1, 0.5)[:3], (-0.1, 0.5, 0.6))
    assert perspective_barycentrics((0.0,) * 9, 0.2, 0.3)[:3] == (1 / 3, 1 / 3, 1 / 3)


def test_outcodes_classify_like_a_per_face_plane_test():
    clip = RNG.normal(size=(3000, 4)) * (2, 2, 2, 1) + (0, 0, 0, 1.2)
    faces = RNG.integers(0, 3000, size=(5000, 3)).astype(np.int32)
    guard = 1.5
    codes = np.array([clipping.outcode(*c, guard) for c in clip], np.uint8)
    status = clipping.classify_triangles(codes, faces)
    x, y, z, w = clip.T
    inside = np.stack([z + w, w - z, guard * w + x, guard * w - x, guard * w + y,
                       guard * w - y], axis=1) >= 0  # (V, 6)
    corner_in = inside[faces]  # (F, 3, 6)
    expect = np.where((~corner_in).all(axis=1).any(axis=1), clipping.OUTSIDE,
                      np.where(corner_in.all(axis=(1, 2)), clipping.INSIDE, clipping.CLIPPED))
    assert np.array_equal(status, expect)
    assert len(set(status.tolist())) == 3  # all three cases occur


def test_binning_lists_each_tile_its_overlapping_triangles_in_submission_order():
    from luxel.raster.binning import RANGES, bin_triangles, range_size
    from luxel.raster.rasterize import SKIP, TILE_HEIGHT as TH, TILE_WIDTH as TW
    n, tiles_x, tiles_y = 20011, 3, 7  # not a multiple of the parallel ranges
    x0 = RNG.integers(0, tiles_x * TW, n)
    y0 = RNG.integers(0, tiles_y * TH, n)
    box = np.stack([x0, y0, np.minimum(x0 + RNG.integers(0, 3 * TW // 2, n), tiles_x * TW - 1),
                    np.minimum(y0 + RNG.integers(0, 5 * TH // 2, n), tiles_y * TH - 1)], 1)
    order = RNG.integers(0, 3, n).astype(np.int8)  # SKIP, AS_IS, SWAPPED
    size = range_size(n)  # setup_triangles' lists of drawn triangles, range by range
    drawn, n_drawn = np.full(n, -1, np.int32), np.zeros(RANGES, np.int64)
    for r in range(RANGES):
        mine = np.flatnonzero(order[r * size:(r + 1) * size] != SKIP) + r * size
        drawn[r * size:r * size + len(mine)], n_drawn[r] = mine, len(mine)
    count = np.zeros((RANGES, tiles_x * tiles_y), np.int64)  # ... and their tiles
    for r in range(RANGES):
        for t in drawn[r * size:r * size + n_drawn[r]]:
            for ty in range(box[t, 1] // TH, box[t, 3] // TH + 1):
                count[r, ty * tiles_x + box[t, 0] // TW:ty * tiles_x + box[t, 2] // TW + 1] += 1
    start, items = bin_triangles(drawn, n_drawn, count, box.astype(np.int32), tiles_x)
    for k in range(tiles_x * tiles_y):
        tx, ty = k % tiles_x, k // tiles_x
        overlaps = ((box[:, 0] // TW <= tx) & (tx <= box[:, 2] // TW)
                    & (box[:, 1] // TH <= ty) & (ty <= box[:, 3] // TH) & (order != SKIP))
        assert np.array_equal(items[start[k]:start[k + 1]], np.flatnonzero(overlaps))


def test_setup_lists_the_drawn_triangles_range_by_range():
    from luxel.raster.binning import RANGES, range_size, setup_triangles
    from luxel.raster.rasterize import (AS_IS, SKIP, SWAPPED, TILE_HEIGHT as TH,
                                        TILE_WIDTH as TW)
    n, width, height = 5003, TW + 300, 240  # two columns of tiles
    fixed = np.c_[RNG.integers(-20 * 256, (width + 20) * 256, 900),
                  RNG.integers(-20 * 256, (height + 20) * 256, 900)].astype(np.int32)
    tris = RNG.integers(0, 900, size=(n, 3)).astype(np.int32)
    skip = RNG.random(n) < 0.1
    order, box = np.empty(n, np.int8), np.empty((n, 4), np.int32)
    drawn, n_drawn = np.empty(n, np.int32), np.empty(RANGES, np.int64)
    tiles_x, tiles_y = -(-width // TW), -(-height // TH)
    count = np.zeros((RANGES, tiles_x * tiles_y), np.int64)
    setup_triangles(fixed, tris, skip, width, height, True, order, box, drawn, n_drawn, tiles_x,
                    count)
    a, b, c = (fixed[tris[:, k]].astype(np.int64) for k in range(3))
    area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    assert not (order[(area <= 0) | skip] != SKIP).any()  # culled, degenerate or skipped
    assert set(order[area > 0].tolist()) <= {SKIP, AS_IS} and (order == AS_IS).sum() > n // 4
    assert not (order == SWAPPED).any()
    size = range_size(n)
    for r in range(RANGES):
        expect = np.flatnonzero(order[r * size:(r + 1) * size] != SKIP) + r * size
        assert np.array_equal(drawn[r * size:r * size + n_drawn[r]], expect)
        tiles = np.zeros(tiles_x * tiles_y, np.int64)
        for t in expect:
            for ty in range(box[t, 1] // TH, box[t, 3] // TH + 1):
                tiles[ty * tiles_x + box[t, 0] // TW:ty * tiles_x + box[t, 2] // TW + 1] += 1
        assert np.array_equal(count[r], tiles)
