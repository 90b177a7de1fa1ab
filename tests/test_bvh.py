"""Tests of luxel.raytrace.intersect and luxel.raytrace.bvh.

The primitives are checked against cases worked by hand; the BVH queries against a
brute force over every triangle, a NumPy-vectorised Möller–Trumbore written again
below (nothing here calls luxel's intersection code to produce an expectation). The
brute force does the same floating-point operations in the same order as
``ray_triangle``, so the BVH must find exactly the same nearest face, except where two
faces are hit at the same distance (a ray through a shared edge or vertex), when
either is right.
"""

import json
import math
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import luxel as lx
from helpers.data import DATA
from luxel.raytrace import bvh as B
from luxel.raytrace.intersect import (inverse_direction, ray_box, ray_box_interval,
                                      ray_sphere, ray_triangle)

REPO = Path(__file__).resolve().parents[1]
BUNNY = lx.data.path("bun_zipper_res2.ply")     # ships in luxel.data: never skipped
DRAGON = DATA / "dragon" / "dragon_vrip.ply"
INF = math.inf


# ============================================================== reference brute force

def _cross(a, b):
    """Cross product of 3-tuples of arrays, in the same operation order as
    luxel.shading.vec.cross."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


class Brute:
    """Every ray against every triangle, vectorised over (rays, triangles); vectors are
    3-tuples of arrays (one per coordinate) so each operation is one flat NumPy op."""

    def __init__(self, positions, faces):
        faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
        corner = [positions[faces[:, k]] for k in range(3)]
        self.F = len(faces)
        self.a = tuple(np.ascontiguousarray(corner[0][None, :, j]) for j in range(3))
        self.e1 = tuple(np.ascontiguousarray((corner[1] - corner[0])[None, :, j]) for j in range(3))
        self.e2 = tuple(np.ascontiguousarray((corner[2] - corner[0])[None, :, j]) for j in range(3))

    def all_t(self, o, d):
        """t, b1, b2 of shape (R, F) for rays o, d (R, 3); t = inf on a miss (signed t)."""
        o = tuple(o[:, j, None] for j in range(3))
        d = tuple(d[:, j, None] for j in range(3))
        with np.errstate(divide="ignore", invalid="ignore"):
            p = _cross(d, self.e2)
            det = _dot(self.e1, p)
            inv = 1.0 / det
            s = _sub(o, self.a)
            b1 = _dot(s, p) * inv
            q = _cross(s, self.e1)
            b2 = _dot(d, q) * inv
            t = _dot(self.e2, q) * inv
            hit = (det != 0.0) & (b1 >= 0.0) & (b1 <= 1.0) & (b2 >= 0.0) & (b1 + b2 <= 1.0)
        return np.where(hit, t, INF), b1, b2

    def block(self, f0, f1):
        """The brute force over faces f0:f1 only."""
        sub = Brute.__new__(Brute)
        sub.F = f1 - f0
        sub.a, sub.e1, sub.e2 = ([c[:, f0:f1] for c in v] for v in (self.a, self.e1, self.e2))
        return sub

    def subset(self, f):
        return self.block(f, f + 1)

    def closest(self, o, d, tmin, tmax):
        """(t, face, b1, b2) per ray, each (R,); miss = (inf, -1, 0, 0). The lowest face
        index wins a tie. Works through (rays x faces) blocks of ~32k elements, which
        stay in cache."""
        R, F = len(o), self.F
        out_t = np.full(R, INF)
        out_f = np.full(R, -1)
        out_b1 = np.zeros(R)
        out_b2 = np.zeros(R)
        tmin = np.broadcast_to(tmin, (R,))
        tmax = np.broadcast_to(tmax, (R,))
        fblock = min(F, 1 << 15)
        rblock = max(1, (1 << 15) // max(F, 1))
        for r0 in range(0, R, rblock):
            rs = slice(r0, r0 + rblock)
            for f0 in range(0, F, fblock):
                t, b1, b2 = self.block(f0, min(F, f0 + fblock)).all_t(o[rs], d[rs])
                t = np.where((t > tmin[rs, None]) & (t < tmax[rs, None]), t, INF)
                f = np.argmin(t, axis=1)
                rows = np.arange(len(f))
                tt = t[rows, f]
                better = tt < out_t[rs]          # strictly: an earlier block wins a tie
                out_t[rs] = np.where(better, tt, out_t[rs])
                out_f[rs] = np.where(better, f + f0, out_f[rs])
                out_b1[rs] = np.where(better, b1[rows, f], out_b1[rs])
                out_b2[rs] = np.where(better, b2[rows, f], out_b2[rs])
        return out_t, out_f, out_b1, out_b2

    def t_of(self, o, d, face):
        """The brute-force t of each ray against one given face each (R,)."""
        t = np.full(len(o), INF)
        for i, f in enumerate(face):
            if f >= 0:
                t[i] = self.subset(f).all_t(o[i:i + 1], d[i:i + 1])[0][0, 0]
        return t


# ============================================================== helpers

def bvh_closest(bvh, o, d, tmin, tmax):
    """closest_hit ray by ray (per-ray tmin, tmax allowed)."""
    R = len(o)
    tmin = np.broadcast_to(tmin, (R,))
    tmax = np.broadcast_to(tmax, (R,))
    res = [B.closest_hit(*bvh, tuple(o[i]), tuple(d[i]), float(tmin[i]), float(tmax[i]))
           for i in range(R)]
    t, f, b1, b2 = (np.array(c) for c in zip(*res)) if res else (np.zeros(0),) * 4
    return t, f.astype(int), b1, b2


def bvh_any(bvh, o, d, tmin, tmax):
    R = len(o)
    tmin = np.broadcast_to(tmin, (R,))
    tmax = np.broadcast_to(tmax, (R,))
    return np.array([B.any_hit(*bvh, tuple(o[i]), tuple(d[i]), float(tmin[i]), float(tmax[i]))
                     for i in range(R)], dtype=bool)


def random_rays(positions, n, rng, axis_fraction=0.15):
    """Rays that mostly hit: half from a sphere around the mesh towards points in its box,
    half from inside the box in random directions. Directions have random lengths (t is
    in units of d), and some are snapped to have zero components (inv_d = ±inf)."""
    lo, hi = positions.min(axis=0), positions.max(axis=0)
    centre = (lo + hi) / 2
    size = np.linalg.norm(hi - lo) + 1e-3
    n_out = n // 2
    u = rng.normal(size=(n_out, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    o_out = centre + 1.5 * size * u
    target = lo + rng.random((n_out, 3)) * (hi - lo)
    d_out = target - o_out
    o_in = lo + rng.random((n - n_out, 3)) * (hi - lo)
    d_in = rng.normal(size=(n - n_out, 3))
    o = np.concatenate([o_out, o_in])
    d = np.concatenate([d_out, d_in])
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    # zero one or two components of some directions (axis-parallel rays)
    k = rng.random(n) < axis_fraction
    for i in np.flatnonzero(k):
        keep = rng.integers(3)
        zero = [j for j in range(3) if j != keep][: rng.integers(1, 3)]
        d[i, zero] = 0.0
        if rng.random() < 0.5:
            d[i, zero] = -0.0
        if not np.any(d[i]):
            d[i, keep] = 1.0
    d *= rng.uniform(0.1, 10.0, size=(n, 1))
    return np.ascontiguousarray(o), np.ascontiguousarray(d)


def assert_matches_brute(bvh, brute, o, d, tmin, tmax, tie_fraction=0.01):
    t, f, b1, b2 = bvh_closest(bvh, o, d, tmin, tmax)
    bt, bf, bb1, bb2 = brute.closest(o, d, tmin, tmax)
    np.testing.assert_array_equal(f >= 0, bf >= 0, err_msg="hit / miss differ from brute force")
    assert np.all(t[f < 0] == INF) and np.all(b1[f < 0] == 0) and np.all(b2[f < 0] == 0)
    hit = f >= 0
    np.testing.assert_allclose(t[hit], bt[hit], rtol=1e-9, atol=1e-12)
    same = f == bf
    np.testing.assert_allclose(b1[same & hit], bb1[same & hit], rtol=0, atol=1e-9)
    np.testing.assert_allclose(b2[same & hit], bb2[same & hit], rtol=0, atol=1e-9)
    # a different face is only right as a tie: that face must be hit at the same t
    other = hit & ~same
    assert other.sum() <= max(2, tie_fraction * hit.sum()), f"{other.sum()} ties of {hit.sum()}"
    np.testing.assert_allclose(brute.t_of(o[other], d[other], f[other]), bt[other],
                               rtol=1e-9, atol=1e-12)
    assert np.all((t[hit] > np.broadcast_to(tmin, t.shape)[hit])
                  & (t[hit] < np.broadcast_to(tmax, t.shape)[hit]))
    return t, f


def check_invariants(bvh, positions, faces):
    lo, hi, first, count, order, tri = bvh
    F = len(faces)
    N = len(lo)
    assert lo.dtype == hi.dtype == tri.dtype == np.float64
    assert first.dtype == count.dtype == order.dtype == np.int32
    assert lo.shape == hi.shape == (N, 3) and first.shape == count.shape == (N,)
    assert order.shape == (F,) and tri.shape == (F, 3, 3)
    np.testing.assert_array_equal(np.sort(order), np.arange(F))           # a permutation
    np.testing.assert_array_equal(tri, positions[faces[order]])            # corners, in order
    if F == 0:
        assert N == 0
        return
    assert N <= 2 * F - 1
    covered = np.zeros(F, dtype=int)
    parent_of = np.full(N, -1)
    depth = np.zeros(N, dtype=int)
    for n in range(N):                   # children come after parents: depth in one pass
        assert np.all(lo[n] <= hi[n])
        if count[n] > 0:
            s0, s1 = first[n], first[n] + count[n]
            assert 0 <= s0 < s1 <= F
            covered[s0:s1] += 1
            corners = tri[s0:s1].reshape(-1, 3)
            assert np.all(corners >= lo[n]) and np.all(corners <= hi[n])
            # the box is tight: exactly the bounds of its triangles
            np.testing.assert_array_equal(lo[n], corners.min(axis=0))
            np.testing.assert_array_equal(hi[n], corners.max(axis=0))
        else:
            assert count[n] == 0
            left = first[n]
            assert n < left and left + 1 < N
            for c in (left, left + 1):
                assert parent_of[c] == -1, "a node with two parents"
                parent_of[c] = n
                depth[c] = depth[n] + 1
                assert np.all(lo[c] >= lo[n]) and np.all(hi[c] <= hi[n])
    assert np.all(parent_of[1:] >= 0) and parent_of[0] == -1   # a tree rooted at 0
    np.testing.assert_array_equal(covered, 1)                   # every triangle exactly once
    assert depth.max() <= B.MAX_DEPTH < B.STACK_SIZE
    return depth.max()


# ============================================================== meshes

def soup(rng, n=400):
    """Random triangles of mixed sizes, with zero-area ones (repeated and collinear corners)."""
    centres = rng.random((n, 1, 3)) * 4 - 2
    size = np.exp(rng.uniform(np.log(0.01), np.log(1.0), size=(n, 1, 1)))
    P = centres + size * rng.normal(size=(n, 3, 3))
    P[::37, 2] = P[::37, 0]                              # two equal corners
    P[5::41, 2] = 0.5 * (P[5::41, 0] + P[5::41, 1])      # collinear
    return P.reshape(-1, 3), np.arange(3 * n, dtype=np.int32).reshape(n, 3)


def _mesh_cases():
    rng = np.random.default_rng(1)
    P, Fc = soup(rng)
    cases = {"soup": (P, Fc)}
    for name, m in (("sphere", lx.primitives.sphere()),
                    ("torus", lx.primitives.torus()),
                    ("plane", lx.primitives.plane(segments=6)),
                    ("cube", lx.primitives.cube())):
        cases[name] = (m.positions, m.faces)
    return cases


MESHES = _mesh_cases()


# ============================================================== ray_triangle

A, Bc, C = (0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)


def test_triangle_hit_at_known_t_and_barycentrics():
    t, b1, b2 = ray_triangle((0.25, 0.5, 1.0), (0.0, 0.0, -1.0), A, Bc, C)
    assert (t, b1, b2) == (1.0, 0.25, 0.5)
    # t is in units of d
    t, b1, b2 = ray_triangle((0.25, 0.5, 1.0), (0.0, 0.0, -4.0), A, Bc, C)
    assert t == 0.25 and (b1, b2) == (0.25, 0.5)
    # oblique, from a general corner order: point = b0 a + b1 b + b2 c
    a, b, c = (1.0, 2.0, 3.0), (4.0, 2.0, 1.0), (0.0, 5.0, 2.0)
    P = 0.2 * np.array(a) + 0.3 * np.array(b) + 0.5 * np.array(c)
    o = np.array([3.0, -1.0, 7.0])
    t, b1, b2 = ray_triangle(tuple(o), tuple((P - o) / 2.0), a, b, c)
    assert t == pytest.approx(2.0, abs=1e-12)
    assert (b1, b2) == (pytest.approx(0.3, abs=1e-12), pytest.approx(0.5, abs=1e-12))


def test_triangle_back_side_hits_the_same():
    t, b1, b2 = ray_triangle((0.25, 0.5, -2.0), (0.0, 0.0, 1.0), A, Bc, C)
    assert (t, b1, b2) == (2.0, 0.25, 0.5)


def test_triangle_misses_just_outside_each_edge():
    d = (0.0, 0.0, -1.0)
    for o in ((-1e-9, 0.5, 1.0), (0.5, -1e-9, 1.0), (0.5 + 1e-9, 0.5, 1.0)):
        assert ray_triangle(o, d, A, Bc, C) == (INF, 0.0, 0.0)
    # on the edges and corners, it hits
    for o in ((0.0, 0.5, 1.0), (0.5, 0.0, 1.0), (0.5, 0.5, 1.0), (0.0, 0.0, 1.0), (1.0, 0.0, 1.0)):
        assert ray_triangle(o, d, A, Bc, C)[0] == 1.0


def test_triangle_parallel_and_degenerate_miss():
    # parallel to the plane, above it and within it
    assert ray_triangle((0.2, 0.2, 1.0), (1.0, 0.0, 0.0), A, Bc, C)[0] == INF
    assert ray_triangle((-1.0, 0.2, 0.0), (1.0, 0.0, 0.0), A, Bc, C)[0] == INF
    # zero-area: collinear corners, repeated corners
    assert ray_triangle((1.0, 0.0, 1.0), (0.0, 0.0, -1.0), A, Bc, (2.0, 0.0, 0.0))[0] == INF
    assert ray_triangle((0.0, 0.0, 1.0), (0.0, 0.0, -1.0), A, A, A)[0] == INF
    # a zero direction
    assert ray_triangle((0.2, 0.2, 1.0), (0.0, 0.0, 0.0), A, Bc, C)[0] == INF


def test_triangle_behind_the_origin_has_negative_t():
    t, b1, b2 = ray_triangle((0.25, 0.5, 1.0), (0.0, 0.0, 1.0), A, Bc, C)
    assert t == -1.0 and (b1, b2) == (0.25, 0.5)


# ============================================================== ray_sphere

O = (0.0, 0.0, 0.0)


def test_sphere_from_outside():
    assert ray_sphere((0.0, 0.0, 5.0), (0.0, 0.0, -1.0), O, 1.0, 0.0, INF) == 4.0
    assert ray_sphere((0.0, 0.0, 5.0), (0.0, 0.0, -2.0), O, 1.0, 0.0, INF) == 2.0
    # off-centre: the chord at height 0.6 enters at z = 0.8
    c = (1.0, 2.0, 3.0)
    t = ray_sphere((1.6, 2.0, 8.0), (0.0, 0.0, -1.0), c, 1.0, 0.0, INF)
    assert t == pytest.approx(5.0 - 0.8, abs=1e-14)


def test_sphere_from_inside_takes_the_far_root():
    assert ray_sphere(O, (0.0, 0.0, -1.0), O, 1.0, 0.0, INF) == 1.0
    assert ray_sphere((0.0, 0.0, 0.5), (0.0, 0.0, -1.0), O, 1.0, 0.0, INF) == 1.5
    assert ray_sphere((0.0, 0.0, 0.5), (0.0, 0.0, 1.0), O, 2.0, 0.0, INF) == 1.5


def test_sphere_tangent_and_near_tangent():
    assert ray_sphere((1.0, 0.0, 5.0), (0.0, 0.0, -1.0), O, 1.0, 0.0, INF) == 5.0   # tangent
    h = 1.0 - 1e-7
    expected = 5.0 - math.sqrt((1.0 - h) * (1.0 + h))
    t = ray_sphere((h, 0.0, 5.0), (0.0, 0.0, -1.0), O, 1.0, 0.0, INF)
    assert t == pytest.approx(expected, abs=1e-12)
    assert ray_sphere((1.0 + 1e-7, 0.0, 5.0), (0.0, 0.0, -1.0), O, 1.0, 0.0, INF) == INF


def test_sphere_far_away_is_precise():
    # 1e8 away, the naive b^2 - 4ac loses everything (ulp(1e16) = 2); the robust form does not
    t = ray_sphere((0.6, 0.0, 1e8), (0.0, 0.0, -1.0), O, 1.0, 0.0, INF)
    assert abs(t - (1e8 - 0.8)) < 1e-6
    t = ray_sphere((0.0, 0.0, 0.0), (0.0, 0.6, -0.8), (0.0, 0.6e8, -0.8e8), 3.0, 0.0, INF)
    assert abs(t - (1e8 - 3.0)) < 1e-6


def test_sphere_behind_misses_and_limits():
    o, d = (0.0, 0.0, 5.0), (0.0, 0.0, -1.0)
    assert ray_sphere(o, (0.0, 0.0, 1.0), O, 1.0, 0.0, INF) == INF       # behind the origin
    assert ray_sphere((0.0, 2.0, 5.0), d, O, 1.0, 0.0, INF) == INF       # passes by
    assert ray_sphere(o, d, O, 1.0, 0.0, 3.0) == INF                     # tmax before it
    assert ray_sphere(o, d, O, 1.0, 0.0, 4.0) == INF                     # open interval
    assert ray_sphere(o, d, O, 1.0, 4.5, INF) == 6.0                     # tmin past the near root
    assert ray_sphere(o, d, O, 1.0, 4.0, INF) == 6.0                     # open interval
    assert ray_sphere(o, d, O, 1.0, 4.5, 5.5) == INF                     # between the roots
    assert ray_sphere(o, d, O, 1.0, 6.0, INF) == INF
    assert ray_sphere(o, (0.0, 0.0, 0.0), O, 1.0, 0.0, INF) == INF       # zero direction


def test_sphere_agrees_with_the_quadratic_on_random_rays():
    rng = np.random.default_rng(7)
    for _ in range(300):
        o, d, c = rng.normal(size=3) * 3, rng.normal(size=3), rng.normal(size=3)
        r = rng.uniform(0.2, 2.0)
        tmin = rng.choice([0.0, rng.uniform(0, 3)])
        A2, B2, C2 = d @ d, 2 * d @ (o - c), (o - c) @ (o - c) - r * r
        disc = B2 * B2 - 4 * A2 * C2
        roots = [] if disc < 0 else sorted([(-B2 - math.sqrt(disc)) / (2 * A2),
                                            (-B2 + math.sqrt(disc)) / (2 * A2)])
        inside = [x for x in roots if tmin < x < INF]
        t = ray_sphere(tuple(o), tuple(d), tuple(c), r, tmin, INF)
        if inside and min(abs(x - tmin) for x in roots) > 1e-9:
            assert t == pytest.approx(inside[0], rel=1e-9, abs=1e-12)
        elif not roots:
            assert t == INF


# ============================================================== ray_box

LO, HI = (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)


def test_inverse_direction_keeps_the_sign_of_zero():
    assert inverse_direction((0.0, -0.0, 2.0)) == (INF, -INF, 0.5)


def test_box_hits_misses_and_origin_inside():
    inv = inverse_direction((0.0, 0.0, 1.0))
    assert ray_box((0.5, 0.5, -1.0), inv, LO, HI, INF) == (True, 1.0)
    assert not ray_box((0.5, 0.5, -1.0), inv, LO, HI, 0.5)[0]             # tmax before the box
    assert ray_box((0.5, 0.5, -1.0), inv, LO, HI, 1.0) == (True, 1.0)      # touching counts
    assert not ray_box((0.5, 0.5, 2.0), inv, LO, HI, INF)[0]              # box behind
    assert ray_box((0.5, 0.5, 0.5), inv, LO, HI, INF) == (True, 0.0)      # origin inside
    assert ray_box((0.5, 0.5, 0.5), inverse_direction((0.3, -0.2, 0.1)), LO, HI, INF) == (True, 0.0)
    # oblique entry through the x = 0 face at t = 1
    hit, tn = ray_box((-1.0, 0.25, 0.25), inverse_direction((1.0, 0.25, 0.25)), LO, HI, INF)
    assert hit and tn == 1.0
    assert not ray_box((-1.0, 0.25, 0.25), inverse_direction((1.0, 2.0, 0.0)), LO, HI, INF)[0]


def test_box_axis_parallel_rays_inf_inverse():
    for sign in (1.0, -1.0):
        inv = inverse_direction((0.0 * sign, 0.0 * sign, -1.0))   # ±inf in x and y
        assert ray_box((0.5, 0.5, 3.0), inv, LO, HI, INF) == (True, 2.0)
        assert not ray_box((1.5, 0.5, 3.0), inv, LO, HI, INF)[0]     # outside the x slab
        assert not ray_box((0.5, -0.5, 3.0), inv, LO, HI, INF)[0]
        # exactly on a boundary plane (0 * inf = NaN): inside, whatever the sign of zero
        for o in ((0.0, 0.5, 3.0), (1.0, 0.5, 3.0), (0.0, 0.0, 3.0), (1.0, 1.0, 3.0)):
            hit, tn = ray_box(o, inv, LO, HI, INF)
            assert hit and tn == 2.0, (o, sign)


def test_box_flat_and_point_boxes():
    flat_lo, flat_hi = (0.0, 0.0, 0.0), (1.0, 0.0, 1.0)   # lo.y == hi.y (a plane's box)
    assert ray_box((0.5, 1.0, 0.5), inverse_direction((0.0, -1.0, 0.0)), flat_lo, flat_hi, INF) == \
        (True, 1.0)
    assert ray_box((0.5, 1.0, 0.5), inverse_direction((0.3, -1.0, 0.1)), flat_lo, flat_hi, INF) == \
        (True, 1.0)
    # a ray in the plane, parallel to it
    assert ray_box((-1.0, 0.0, 0.5), inverse_direction((1.0, 0.0, 0.0)), flat_lo, flat_hi, INF) == \
        (True, 1.0)
    p = (0.5, 0.5, 0.5)
    assert ray_box((0.5, 0.5, 2.0), inverse_direction((0.0, 0.0, -1.0)), p, p, INF) == (True, 1.5)


def test_box_interval_and_no_nan():
    rng = np.random.default_rng(3)
    inv = inverse_direction((0.0, 0.0, 1.0))
    assert ray_box_interval((0.5, 0.5, -1.0), inv, LO, HI, 1.5, 5.0) == (True, 1.5)
    assert not ray_box_interval((0.5, 0.5, -1.0), inv, LO, HI, 2.5, 5.0)[0]   # after the exit
    for _ in range(500):
        d = rng.normal(size=3)
        d[rng.random(3) < 0.3] = 0.0
        o = rng.choice([0.0, 1.0, 0.5, -1.0, 2.0], size=3)
        hit, tn = ray_box(tuple(o), inverse_direction(tuple(d)), LO, HI, INF)
        assert not math.isnan(tn)
        # reference: the slabs solved per axis, a zero component handled apart
        ok, t0, t1 = True, 0.0, INF
        for k in range(3):
            if d[k] == 0.0:
                ok &= LO[k] <= o[k] <= HI[k]
            else:
                a, b = sorted(((LO[k] - o[k]) / d[k], (HI[k] - o[k]) / d[k]))
                t0, t1 = max(t0, a), min(t1, b)
        assert hit == (ok and t0 <= t1), (o, d)
        if hit:
            assert tn == pytest.approx(t0, abs=1e-12)


# ============================================================== BVH: build

@pytest.mark.parametrize("name", list(MESHES))
def test_invariants(name):
    P, Fc = MESHES[name]
    check_invariants(B.build_bvh(P, Fc), P, Fc)


@pytest.mark.parametrize("leaf_size,bins,c_trav", [(2, 2, 1.0), (8, 32, 0.3), (4, 12, 4.0)])
def test_invariants_other_parameters(leaf_size, bins, c_trav):
    P, Fc = MESHES["soup"]
    bvh = B.build_bvh(P, Fc, leaf_size=leaf_size, bins=bins, c_trav=c_trav)
    check_invariants(bvh, P, Fc)
    assert bvh.count.max() <= max(leaf_size, 2)
    o, d = random_rays(P, 300, np.random.default_rng(0))
    assert_matches_brute(bvh, Brute(P, Fc), o, d, 0.0, INF)


def test_sah_beats_a_trivial_tree():
    """SAH leaves are small and the tree is not degenerate on a well-behaved mesh."""
    m = lx.primitives.sphere(slices=64, stacks=32)
    bvh = B.build_bvh(m.positions, m.faces)
    depth = check_invariants(bvh, m.positions, m.faces)
    F = len(m.faces)
    assert bvh.count[bvh.count > 0].max() <= B.LEAF_SIZE
    assert depth <= 3 * math.log2(F)


def test_empty_and_single_triangle():
    P = np.zeros((3, 3))
    empty = B.build_bvh(P, np.zeros((0, 3), np.int32))
    assert empty.node_count == 0 and len(empty.order) == 0 and empty.tri.shape == (0, 3, 3)
    check_invariants(empty, P, np.zeros((0, 3), np.int32))
    assert B.closest_hit(*empty, (0.0, 0.0, 1.0), (0.0, 0.0, -1.0), 0.0, INF) == (INF, -1, 0.0, 0.0)
    assert B.any_hit(*empty, (0.0, 0.0, 1.0), (0.0, 0.0, -1.0), 0.0, INF) is False
    t, f, b1, b2 = B.closest_hit_rays(*empty, np.zeros((2, 3)), np.ones((2, 3)), 0.0, INF)
    assert list(f) == [-1, -1] and np.all(t == INF)

    P = np.array([A, Bc, C])
    one = B.build_bvh(P, [[0, 1, 2]])
    check_invariants(one, P, np.array([[0, 1, 2]]))
    assert B.closest_hit(*one, (0.25, 0.5, 1.0), (0.0, 0.0, -1.0), 0.0, INF) == (1.0, 0, 0.25, 0.5)
    assert B.closest_hit(*one, (0.25, 0.5, 1.0), (0.0, 0.0, -1.0), 0.0, 1.0)[1] == -1
    assert B.closest_hit(*one, (0.25, 0.5, 1.0), (0.0, 0.0, -1.0), 1.0, INF)[1] == -1
    assert B.closest_hit(*one, (0.25, 0.5, 1.0), (0.0, 0.0, 1.0), 0.0, INF)[1] == -1   # behind
    assert B.any_hit(*one, (0.25, 0.5, 1.0), (0.0, 0.0, -1.0), 0.0, 1.0 + 1e-12) is True


def test_deep_chain_stays_within_the_depth_budget():
    """Planes at x = 2^-i: every SAH split peels a few off, which unchecked would give a
    tree ~F/5 deep; the median fallback keeps it within MAX_DEPTH (and the stack)."""
    F = 1000
    x = 2.0 ** -np.arange(F)
    P = np.zeros((F, 3, 3))
    P[:, :, 0] = x[:, None]
    P[:, 1, 1] = 1.0
    P[:, 2, 2] = 1.0
    P = P.reshape(-1, 3)
    Fc = np.arange(3 * F, dtype=np.int32).reshape(F, 3)
    bvh = B.build_bvh(P, Fc)
    depth = check_invariants(bvh, P, Fc)
    assert depth <= B.MAX_DEPTH
    assert B.closest_hit(*bvh, (2.0, 0.25, 0.25), (-1.0, 0.0, 0.0), 0.0, INF)[:2] == (1.0, 0)
    t, f, _, _ = B.closest_hit(*bvh, (-1.0, 0.25, 0.25), (1.0, 0.0, 0.0), 0.0, INF)
    assert f == F - 1 and t == pytest.approx(1.0)
    rng = np.random.default_rng(5)
    o = np.column_stack([rng.uniform(-0.1, 1.1, 400), rng.uniform(-0.2, 0.8, 400),
                         rng.uniform(-0.2, 0.8, 400)])
    d = rng.normal(size=(400, 3))
    # planes 2^-40 apart are hit at the same t to 1e-12: many genuine ties, each checked
    assert_matches_brute(bvh, Brute(P, Fc), o, d, 0.0, INF, tie_fraction=1.0)


def test_coincident_triangles():
    """500 copies of one triangle: all centroids equal, so SAH cannot split; any copy is right."""
    P = np.array([A, Bc, C])
    Fc = np.tile(np.array([[0, 1, 2]], np.int32), (500, 1))
    bvh = B.build_bvh(P, Fc)
    check_invariants(bvh, P, Fc)
    assert bvh.count.max() <= B.LEAF_SIZE
    t, f, b1, b2 = B.closest_hit(*bvh, (0.25, 0.5, 1.0), (0.0, 0.0, -1.0), 0.0, INF)
    assert (t, b1, b2) == (1.0, 0.25, 0.5) and 0 <= f < 500


def test_build_accepts_any_integer_and_float_types():
    m = lx.primitives.torus()
    ref = B.build_bvh(m.positions, m.faces)
    other = B.build_bvh(m.positions.astype(np.float32).astype(np.float64).tolist(),
                        m.faces.astype(np.int64))
    assert other.node_count > 0 and len(other.order) == len(m.faces)
    again = B.build_bvh(m.positions, m.faces.astype(np.uint32))
    for a, b in zip(ref, again):
        np.testing.assert_array_equal(a, b)


def test_bad_parameters_are_refused():
    P, Fc = MESHES["sphere"]
    with pytest.raises(ValueError):
        B.build_bvh(P, Fc, bins=1)
    with pytest.raises(ValueError):
        B.build_bvh(P, Fc[:, :2])
    with pytest.raises(ValueError):
        B.build_bvh(P, Fc + len(P))
    with pytest.raises(ValueError):
        B.build_bvh(np.where(np.arange(len(P))[:, None] == 3, np.nan, P), Fc)


# ============================================================== BVH: queries against brute force

@pytest.mark.parametrize("name", list(MESHES))
def test_closest_hit_equals_brute_force(name):
    P, Fc = MESHES[name]
    bvh = B.build_bvh(P, Fc)
    brute = Brute(P, Fc)
    rng = np.random.default_rng(abs(hash(name)) % 2**32)
    o, d = random_rays(P, 3000, rng)
    t, f = assert_matches_brute(bvh, brute, o, d, 0.0, INF)
    assert (f >= 0).mean() > 0.3, "the rays should mostly hit"
    # limited intervals: per-ray tmin/tmax that cut some hits off
    tmin = np.where(rng.random(len(o)) < 0.5, 0.0, rng.uniform(0, 2, len(o)))
    tmax = tmin + rng.uniform(0.01, 3.0, len(o))
    assert_matches_brute(bvh, brute, o, d, tmin, tmax)


def test_closest_hit_equals_brute_force_bunny():
    m = lx.Mesh.load(BUNNY)
    bvh = B.build_bvh(m.positions, m.faces)
    check_invariants(bvh, m.positions, m.faces)
    brute = Brute(m.positions, m.faces)
    o, d = random_rays(m.positions, 3000, np.random.default_rng(11))
    t, f = assert_matches_brute(bvh, brute, o, d, 0.0, INF)
    assert (f >= 0).mean() > 0.3
    hit = f >= 0
    any_ = bvh_any(bvh, o, d, 0.0, INF)
    np.testing.assert_array_equal(any_, hit)


@pytest.mark.parametrize("name", list(MESHES))
def test_any_hit_agrees_with_closest_hit(name):
    P, Fc = MESHES[name]
    bvh = B.build_bvh(P, Fc)
    rng = np.random.default_rng(21)
    o, d = random_rays(P, 2000, rng)
    tmax = np.where(rng.random(len(o)) < 0.5, INF, rng.uniform(0.01, 2.0, len(o)))
    t, f, _, _ = bvh_closest(bvh, o, d, 0.0, tmax)
    np.testing.assert_array_equal(bvh_any(bvh, o, d, 0.0, tmax), f >= 0)
    # just short of the nearest hit there is nothing; just past it there is
    hit = f >= 0
    np.testing.assert_array_equal(bvh_any(bvh, o[hit], d[hit], 0.0, t[hit] * (1 - 1e-9)), False)
    np.testing.assert_array_equal(bvh_any(bvh, o[hit], d[hit], 0.0, t[hit] * (1 + 1e-9)), True)


def test_closest_hit_rays_equals_closest_hit():
    P, Fc = MESHES["torus"]
    bvh = B.build_bvh(P, Fc)
    o, d = random_rays(P, 1000, np.random.default_rng(2))
    t, f, b1, b2 = B.closest_hit_rays(*bvh, o, d, 0.0, INF)
    rt, rf, rb1, rb2 = bvh_closest(bvh, o, d, 0.0, INF)
    assert f.dtype == np.int32
    np.testing.assert_array_equal(f, rf)
    np.testing.assert_array_equal(t, rt)
    np.testing.assert_array_equal(b1, rb1)
    np.testing.assert_array_equal(b2, rb2)


def test_stack_forms_equal_the_plain_queries_with_reused_dirty_stacks():
    P, Fc = MESHES["torus"]
    bvh = B.build_bvh(P, Fc)
    o, d = random_rays(P, 500, np.random.default_rng(12))
    stack = np.full(B.STACK_SIZE, 12345, np.int32)         # garbage on entry, reused
    stack_t = np.full(B.STACK_SIZE, -1.0)
    for i in range(len(o)):
        oi, di = tuple(o[i]), tuple(d[i])
        assert B.closest_hit_stack(*bvh, oi, di, 0.0, INF, stack, stack_t) == \
            B.closest_hit(*bvh, oi, di, 0.0, INF)
        assert B.any_hit_stack(*bvh, oi, di, 0.0, 1.0, stack) == B.any_hit(*bvh, oi, di, 0.0, 1.0)


def test_queries_from_jitted_code_with_a_bvh_argument():
    """The contract for callers in jitted code: the fields, or the BVH to the *_bvh forms."""
    from numba import njit

    closest_hit, any_hit = B.closest_hit, B.any_hit
    closest_hit_bvh, any_hit_bvh = B.closest_hit_bvh, B.any_hit_bvh

    @njit
    def queries(bvh, o, d):
        return (closest_hit(bvh.lo, bvh.hi, bvh.first, bvh.count, bvh.order, bvh.tri,
                            o, d, 0.0, INF),
                closest_hit_bvh(bvh, o, d, 0.0, INF),
                any_hit(bvh.lo, bvh.hi, bvh.first, bvh.count, bvh.order, bvh.tri, o, d, 0.0, INF),
                any_hit_bvh(bvh, o, d, 0.0, 3.0))

    m = lx.primitives.sphere()
    bvh = B.build_bvh(m.positions, m.faces)
    o, d = (0.0, 0.0, 5.0), (0.0, 0.0, -1.0)
    one, two, hit, short = queries(bvh, o, d)
    assert one == two == B.closest_hit(*bvh, o, d, 0.0, INF)
    assert one == B.closest_hit_bvh(bvh, o, d, 0.0, INF)
    assert one[0] == pytest.approx(4.0) and one[1] >= 0
    assert hit and not short and B.any_hit_bvh(bvh, o, d, 0.0, INF)


def test_barycentrics_reconstruct_the_hit_point():
    P, Fc = MESHES["sphere"]
    bvh = B.build_bvh(P, Fc)
    o, d = random_rays(P, 500, np.random.default_rng(4))
    t, f, b1, b2 = bvh_closest(bvh, o, d, 0.0, INF)
    h = f >= 0
    corners = P[Fc[f[h]]]
    point = ((1 - b1[h] - b2[h])[:, None] * corners[:, 0] + b1[h, None] * corners[:, 1]
             + b2[h, None] * corners[:, 2])
    np.testing.assert_allclose(point, o[h] + t[h, None] * d[h], atol=1e-9)


def test_rays_through_shared_vertices_and_edges_hit():
    """Axis-aligned rays straight through the vertices and edge midpoints of a grid hit one
    of the faces that share them (no crack opens between neighbouring boxes)."""
    m = lx.primitives.plane(width=2, depth=2, segments=4)     # y = 0, vertices on a 0.5 grid
    bvh = B.build_bvh(m.positions, m.faces)
    for x in np.linspace(-1, 1, 9):
        for z in np.linspace(-1, 1, 9):
            for sgn in (1.0, -1.0):
                t, f, _, _ = B.closest_hit(*bvh, (x, sgn, z), (0.0, -sgn, 0.0), 0.0, INF)
                assert f >= 0 and t == 1.0, (x, z, sgn)
    # in the plane's own plane, parallel to it: nothing is hit (and nothing breaks)
    assert B.closest_hit(*bvh, (-3.0, 0.0, 0.1), (1.0, 0.0, 0.0), 0.0, INF)[1] == -1


# ============================================================== the dragon

@pytest.mark.skipif(not DRAGON.is_file(), reason=f"the Stanford dragon is not at {DRAGON}")
def test_dragon_builds_fast_and_agrees_with_brute_force(record_property):
    m = lx.Mesh.load(DRAGON)
    B.build_bvh(np.eye(3), [[0, 1, 2]])   # the JIT / cache load is not the build
    t0 = time.perf_counter()
    bvh = B.build_bvh(m.positions, m.faces)
    seconds = time.perf_counter() - t0
    record_property("dragon_build_seconds", seconds)
    print(f"\ndragon: {len(m.faces)} triangles, BVH build {seconds:.2f} s, {bvh.node_count} nodes")
    assert seconds < 30.0
    F = len(m.faces)
    np.testing.assert_array_equal(np.sort(bvh.order), np.arange(F))
    leaves = bvh.count > 0
    assert bvh.count[leaves].sum() == F
    # primary-style rays from a camera in front, towards random points on the dragon
    rng = np.random.default_rng(8)
    lo, hi = m.bounds
    centre, radius = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
    n = 200
    target = m.positions[m.faces[rng.integers(F, size=n)]].mean(axis=1)
    target[n // 2:] = lo + rng.random((n - n // 2, 3)) * (hi - lo)   # and into the box
    o = np.broadcast_to(centre + (0.3 * radius, 0.2 * radius, 2.4 * radius), (n, 3)).copy()
    d = target - o
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    t, f = assert_matches_brute(bvh, Brute(m.positions, m.faces), o, d, 0.1 * radius,
                                10 * radius, tie_fraction=0.05)
    assert (f >= 0).mean() > 0.5


# ============================================================== NUMBA_DISABLE_JIT

def test_plain_python_agrees_with_jit(tmp_path):
    script = textwrap.dedent("""
        import json, sys
        import numpy as np
        import numba
        assert numba.config.DISABLE_JIT
        from luxel.raytrace import bvh as B
        rng = np.random.default_rng(9)
        P = (rng.random((60, 1, 3)) * 2 + 0.2 * rng.normal(size=(60, 3, 3))).reshape(-1, 3)
        F = np.arange(180, dtype=np.int32).reshape(60, 3)
        bvh = B.build_bvh(P, F)
        o = rng.random((50, 3)) * 4 - 1
        d = P[rng.integers(len(P), size=50)] + 0.1 * rng.normal(size=(50, 3)) - o
        d[::7, 1] = 0.0
        hits = [B.closest_hit(*bvh, tuple(o[i]), tuple(d[i]), 0.0, 1e30) for i in range(50)]
        anys = [B.any_hit(*bvh, tuple(o[i]), tuple(d[i]), 0.0, 2.0) for i in range(50)]
        batch = B.closest_hit_rays(*bvh, o, d, 0.0, 1e30)
        assert all(B.closest_hit_bvh(bvh, tuple(o[i]), tuple(d[i]), 0.0, 1e30) == hits[i]
                   for i in range(50))
        json.dump({"nodes": [a.tolist() for a in bvh],
                   "hits": [[float(h[0]), int(h[1]), float(h[2]), float(h[3])] for h in hits],
                   "anys": [bool(a) for a in anys],
                   "batch_face": batch[1].tolist()}, open(sys.argv[1], "w"))
    """)
    out = tmp_path / "plain.json"
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    proc = subprocess.run([sys.executable, "-c", script, str(out)], env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    plain = json.loads(out.read_text())

    rng = np.random.default_rng(9)
    P = (rng.random((60, 1, 3)) * 2 + 0.2 * rng.normal(size=(60, 3, 3))).reshape(-1, 3)
    F = np.arange(180, dtype=np.int32).reshape(60, 3)
    bvh = B.build_bvh(P, F)
    o = rng.random((50, 3)) * 4 - 1
    d = P[rng.integers(len(P), size=50)] + 0.1 * rng.normal(size=(50, 3)) - o
    d[::7, 1] = 0.0
    for mine, theirs in zip(bvh, plain["nodes"]):
        np.testing.assert_array_equal(mine, np.array(theirs, dtype=mine.dtype).reshape(mine.shape))
    hits = [B.closest_hit(*bvh, tuple(o[i]), tuple(d[i]), 0.0, 1e30) for i in range(50)]
    assert sum(h[1] >= 0 for h in hits) >= 10
    for mine, theirs in zip(hits, plain["hits"]):
        assert mine[1] == theirs[1]
        np.testing.assert_allclose([mine[0], mine[2], mine[3]],
                                   [theirs[0], theirs[2], theirs[3]], rtol=1e-12, atol=1e-15)
    assert [B.any_hit(*bvh, tuple(o[i]), tuple(d[i]), 0.0, 2.0) for i in range(50)] == plain["anys"]
    assert plain["batch_face"] == [h[1] for h in hits]
