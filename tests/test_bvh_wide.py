"""Tests of the 4-wide BVH (luxel.raytrace.bvh.wide): its structure against the binary
tree it collapses, and its queries against the binary queries (the same hit, bit for bit,
ties included) and against a brute force over every triangle."""

import math

import numpy as np
import pytest
from numba import njit

import luxel as lx
from luxel.raytrace import bvh as B
from luxel.raytrace.bvh.traverse import _row
from luxel.raytrace.bvh.wide import _lane_entries, _lane_entries_simd
from luxel.raytrace.intersect import inverse_direction, ray_box_interval, ray_triangle

INF = math.inf


@njit
def _queries(bvh, wide, O, D, tmin, tmax):
    """(t, face, b1, b2, any hit) per ray: through the BVH4 `wide` with one reused (dirty)
    stack pair, or when wide is None through the binary `bvh` (closest_hit_bvh, any_hit_bvh)."""
    R = O.shape[0]
    t = np.empty(R)
    f = np.empty(R, np.int32)
    b1 = np.empty(R)
    b2 = np.empty(R)
    hit = np.empty(R, np.bool_)
    stack = np.full(B.STACK_SIZE, 12345, np.int32)
    stack_t = np.full(B.STACK_SIZE, -1.0)
    for r in range(R):
        o, d = _row(O, r), _row(D, r)
        if wide is None:
            t[r], f[r], b1[r], b2[r] = B.closest_hit_bvh(bvh, o, d, tmin, tmax)
            hit[r] = B.any_hit_bvh(bvh, o, d, tmin, tmax)
        else:
            w = (wide.bounds, wide.child, wide.size, wide.split, bvh.lo, bvh.hi, bvh.first,
                 bvh.count)
            t[r], f[r], b1[r], b2[r] = B.closest_hit_wide(w[0], w[1], w[2], w[3], w[4], w[5],
                                                          w[6], w[7], bvh.order, bvh.tri, o, d,
                                                          tmin, tmax, stack, stack_t)
            hit[r] = B.any_hit_wide(w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7], bvh.tri, o,
                                    d, tmin, tmax, stack, stack_t)
    return t, f, b1, b2, hit


@njit
def _brute_t(P, F, O, D, tmin, tmax):
    """The least t in (tmin, tmax) over every triangle, per ray (inf: none)."""
    best = np.full(O.shape[0], INF)
    for r in range(O.shape[0]):
        for f in range(F.shape[0]):
            t = ray_triangle(_row(O, r), _row(D, r), _row(P, F[f, 0]), _row(P, F[f, 1]),
                             _row(P, F[f, 2]))[0]
            if t > tmin and t < tmax and t < best[r]:
                best[r] = t
    return best


def rays(rng, P, n):
    """Rays from around and inside the triangles' box, half towards a random point of a
    random triangle (P's rows taken three by three), some with zero direction components (inverse ±inf), some starting
    exactly on a vertex's coordinate planes."""
    lo, hi = P.min(axis=0), P.max(axis=0)
    o = lo + (rng.random((n, 3)) * 1.6 - 0.3) * (hi - lo + 1e-3)
    d = rng.normal(size=(n, 3))
    corners = P[: len(P) // 3 * 3].reshape(-1, 3, 3)[rng.integers(len(P) // 3, size=n // 2)]
    b = rng.dirichlet((1.0, 1.0, 1.0), size=n // 2)
    aim = np.einsum("rk,rka->ra", b, corners)
    d[: n // 2] = aim - o[: n // 2]
    d[rng.random((n, 3)) < 0.12] = 0.0
    d[~d.any(axis=1), 0] = -1.0
    on_plane = rng.random(n) < 0.1              # origin on a vertex's x (or y, z) plane
    axis = rng.integers(3, size=n)
    o[on_plane, axis[on_plane]] = P[rng.integers(len(P), size=on_plane.sum()), axis[on_plane]]
    return np.ascontiguousarray(o), np.ascontiguousarray(d)


def assert_same_as_binary(P, Fc, o, d, tmin=0.0, tmax=INF, **build):
    """The wide queries' answers equal the binary ones exactly, and the nearest t equals
    the brute force's (so neither is right by accident)."""
    bvh = B.build_bvh(P, Fc, **build)
    wide = B.build_wide(bvh)
    got = _queries(bvh, wide, o, d, tmin, tmax)
    ref = _queries(bvh, None, o, d, tmin, tmax)
    for name, a, b in zip(("t", "face", "b1", "b2", "any"), got, ref):
        np.testing.assert_array_equal(a, b, err_msg=name)
    brute = _brute_t(np.ascontiguousarray(P, np.float64), np.asarray(Fc, np.int64), o, d,
                     tmin, tmax)
    np.testing.assert_array_equal(got[0], brute)
    np.testing.assert_array_equal(got[4], brute < INF)
    return bvh, wide, got


def check_wide(bvh, wide):
    """Structure: every binary leaf appears in exactly one lane with its slots, each lane's
    float32 box contains its binary node's box, empty lanes are +inf boxes, the tree is
    a tree rooted at 0, and its depth keeps the stack within STACK_SIZE."""
    M = wide.node_count
    assert wide.bounds.dtype == np.float32 and wide.bounds.shape == (M, 6, B.WIDTH)
    assert wide.child.dtype == wide.size.dtype == wide.split.dtype == np.int32
    assert wide.child.shape == wide.size.shape == (M, B.WIDTH)
    leaves = sorted(zip(bvh.first[bvh.count > 0], bvh.count[bvh.count > 0]))
    lanes, parents, depth = [], np.full(M, -1), np.zeros(M, int)
    for w in range(M):
        for k in range(B.WIDTH):
            box = wide.bounds[w, :, k]
            if np.isinf(box).all() and (box > 0).all():
                continue                                   # an empty lane
            assert np.all(box[:3] <= box[3:])
            if wide.size[w, k] > 0:
                lanes.append((wide.child[w, k], wide.size[w, k]))
                s = slice(wide.child[w, k], wide.child[w, k] + wide.size[w, k])
                corners = bvh.tri[s].reshape(-1, 3)
                assert np.all(corners >= box[:3]) and np.all(corners <= box[3:])
            else:
                c = wide.child[w, k]
                assert w < c < M and parents[c] == -1
                parents[c] = w
                depth[c] = depth[w] + 1
                # the child's boxes lie in this lane's box
                inner = wide.bounds[c][:, np.isfinite(wide.bounds[c]).all(axis=0)]
                assert np.all(inner[:3] >= box[:3, None]) and np.all(inner[3:] <= box[3:, None])
    assert sorted(lanes) == leaves
    if M:
        assert parents[0] == -1 and np.all(parents[1:] >= 0)
        assert 3 * depth.max() + B.WIDTH <= B.STACK_SIZE


def soup(rng, n):
    centres = rng.random((n, 1, 3)) * 4 - 2
    size = np.exp(rng.uniform(np.log(0.01), np.log(1.0), size=(n, 1, 1)))
    P = centres + size * rng.normal(size=(n, 3, 3))
    P[1::37, 2] = P[1::37, 0]                            # zero-area: two equal corners
    P[5::41, 2] = 0.5 * (P[5::41, 0] + P[5::41, 1])      # and collinear ones
    return P.reshape(-1, 3), np.arange(3 * n, dtype=np.int32).reshape(n, 3)


@pytest.mark.parametrize("n", [1, 2, 3, 5, 9, 40, 700])
def test_random_soups_equal_binary_and_brute_force(n):
    rng = np.random.default_rng(n)
    P, Fc = soup(rng, n)
    o, d = rays(rng, P, 3000)
    bvh, wide, got = assert_same_as_binary(P, Fc, o, d)
    check_wide(bvh, wide)
    assert (got[1] >= 0).mean() > 0.01


def test_ray_intervals_and_other_build_parameters():
    rng = np.random.default_rng(3)
    P, Fc = soup(rng, 300)
    o, d = rays(rng, P, 2000)
    assert_same_as_binary(P, Fc, o, d, 0.5, 2.0)
    assert_same_as_binary(P, Fc, o, d, 1.0, 1.0)                  # an empty interval misses
    for leaf_size, bins in ((2, 2), (8, 32)):
        bvh, wide, _ = assert_same_as_binary(P, Fc, o, d, 0.1, 3.0, leaf_size=leaf_size,
                                             bins=bins)
        check_wide(bvh, wide)


def test_empty_and_single_triangle():
    empty = B.build_bvh(np.eye(3), np.zeros((0, 3), np.int32))
    wide = B.build_wide(empty)
    assert wide.node_count == 0
    o, d = np.zeros((2, 3)), np.ones((2, 3))
    t, f, b1, b2, hit = _queries(empty, wide, o, d, 0.0, INF)
    assert list(f) == [-1, -1] and np.all(t == INF) and not hit.any()
    P = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    one = B.build_bvh(P, [[0, 1, 2]])
    wide = B.build_wide(one)
    check_wide(one, wide)
    o = np.array([[0.25, 0.5, 1.0], [0.25, 0.5, 1.0], [2.0, 2.0, 1.0]])
    d = np.array([[0, 0, -1.0], [0, 0, 1.0], [0, 0, -1.0]])
    t, f, b1, b2, hit = _queries(one, wide, o, d, 0.0, INF)
    assert (t[0], f[0], b1[0], b2[0]) == (1.0, 0, 0.25, 0.5)
    assert list(f[1:]) == [-1, -1] and list(hit) == [True, False, False]


def test_ties_are_resolved_as_the_binary_traversal_does():
    """Exact ties: 60 copies of each of three triangles (every copy is hit at the same t),
    and rays through the shared vertices and edges of a grid. The wide traversal reaches
    leaves in another order, yet reports the face the binary traversal reports."""
    P = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 0.5], [1, 0, 0.5], [0, 1, 0.5]], float)
    Fc = np.tile(np.array([[0, 1, 2], [3, 4, 5], [2, 1, 0]], np.int32), (60, 1))
    rng = np.random.default_rng(11)
    o = np.column_stack([rng.random(500) * 0.6, rng.random(500) * 0.6, np.full(500, 2.0)])
    d = np.column_stack([rng.normal(size=(500, 2)) * 0.1, -np.ones(500)])
    _, _, got = assert_same_as_binary(P, Fc, o, d, leaf_size=2)
    assert (got[1] >= 0).mean() > 0.5
    m = lx.primitives.plane(width=2, depth=2, segments=8)
    x, z = np.meshgrid(np.linspace(-1, 1, 33), np.linspace(-1, 1, 33))
    o = np.column_stack([x.ravel(), np.full(x.size, 1.0), z.ravel()])
    d = np.column_stack([0.01 * np.sin(np.arange(x.size)), -np.ones(x.size), np.zeros(x.size)])
    d[::2, 0] = 0.0                                 # straight down through vertices and edges
    _, _, got = assert_same_as_binary(m.positions, m.faces, o, d)
    assert (got[1] >= 0).mean() > 0.9


def test_deep_chain_and_near_ties():
    """Planes at x = 2^-i (test_bvh's deep tree): many nodes deep, hits 2^-40 apart."""
    corner = np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    P = (corner + (2.0 ** -np.arange(1000))[:, None, None] * [1.0, 0.0, 0.0]).reshape(-1, 3)
    Fc = np.arange(len(P), dtype=np.int32).reshape(-1, 3)
    rng = np.random.default_rng(5)
    o = np.column_stack([rng.uniform(-0.1, 1.1, 400), rng.uniform(-0.2, 0.8, 400),
                         rng.uniform(-0.2, 0.8, 400)])
    d = rng.normal(size=(400, 3))
    bvh, wide, _ = assert_same_as_binary(P, Fc, o, d)
    check_wide(bvh, wide)


def test_axis_parallel_rays_in_box_planes_are_not_culled():
    """A ray parallel to an axis lying exactly in a box's boundary plane (0 * inf in the
    slab test) still meets what stands on that plane: walls on the floor y = 0 along rays
    at y = 0, and cubes' faces along rays in their face planes."""
    walls = []
    for i in range(50):
        x = i * 0.1
        walls.append([[x, 0.0, -1.0], [x, 0.0, 1.0], [x, 1.0, 0.0]])
    P = np.array(walls).reshape(-1, 3)
    Fc = np.arange(len(P), dtype=np.int32).reshape(-1, 3)
    z = np.linspace(-0.9, 0.9, 37)
    o = np.column_stack([np.full(z.size, -1.0), np.zeros(z.size), z])
    d = np.tile([1.0, 0.0, 0.0], (z.size, 1))
    _, _, got = assert_same_as_binary(P, Fc, o, d)
    assert (got[1] == 0).all() and (got[0] == 1.0).all()
    cube = lx.primitives.cube()
    rng = np.random.default_rng(2)
    o, d = rays(rng, cube.positions, 2000)
    o[::2, 1] = 1.0                                 # in the top face's plane
    d[::2, 1] = 0.0
    assert_same_as_binary(cube.positions, cube.faces, o, d)


def test_vector_lane_test_equals_the_plain_form_and_ray_box_interval():
    """The SIMD lane test computes what its plain-Python form does, and agrees with
    intersect.ray_box_interval box by box (hit or miss, and the entry distance)."""
    rng = np.random.default_rng(7)
    lo = rng.choice([-1.0, 0.0, 0.25, 1.0], size=(64, 3))
    hi = lo + rng.choice([0.0, 0.5, 2.0], size=(64, 3))
    bounds = np.concatenate([lo, hi], axis=1).reshape(16, 4, 6).transpose(0, 2, 1)
    bounds = np.ascontiguousarray(bounds, np.float32)      # exact: quarters

    @njit
    def simd(bounds, node, o, inv, t0, t1):
        return _lane_entries_simd(bounds, node, o, inv, t0, t1)

    for _ in range(400):
        o = tuple(rng.choice([-2.0, -1.0, 0.0, 0.25, 0.5, 1.0, 3.0], size=3))
        d = rng.normal(size=3)
        d[rng.random(3) < 0.3] = rng.choice([0.0, -0.0])
        inv = inverse_direction(tuple(d))
        t0, t1 = (0.0, INF) if rng.random() < 0.5 else (0.5, 2.0)
        for node in range(16):
            got = simd(bounds, node, o, inv, t0, t1)
            assert got == _lane_entries(bounds, node, o, inv, t0, t1)
            for k in range(4):
                hit, tn = ray_box_interval(o, inv, tuple(bounds[node, :3, k].astype(float)),
                                           tuple(bounds[node, 3:, k].astype(float)), t0, t1)
                assert (got[k] < INF) == hit, (o, d, node, k)
                if hit:
                    assert got[k] == tn


def test_the_tracer_geometry_carries_the_bvh4_of_its_bvh():
    """pipeline.prepare_geometry's record ends with the BVH4 of the BVH it starts with
    (what hits.nearest_hit and shadows traverse)."""
    from luxel.raytrace import pipeline
    scene = lx.Scene(ambient=1.0)
    scene.add(lx.primitives.torus(), lx.Material(diffuse=0.7))
    draw = scene.flatten()
    geometry, _ = pipeline.prepare_geometry(draw, True)
    bvh = B.BVH(*geometry[:6])
    wide = B.WideBVH(*geometry[-4:])
    check_wide(bvh, wide)
    assert wide.node_count > 0
