"""Ray-primitive intersection on 3-tuples of floats, allocation-free under Numba.

A ray is ``o + t d``: ``o`` its origin and ``d`` its direction, both 3-tuples; ``d``
need not be unit, and every ``t`` here is in units of ``d``. With
``NUMBA_DISABLE_JIT=1`` the same functions run as plain Python.

- ``ray_triangle(o, d, a, b, c) -> (t, b1, b2)``  Möller–Trumbore, two-sided.
- ``ray_sphere(o, d, centre, radius, tmin, tmax) -> t``  nearest root in (tmin, tmax).
- ``ray_box(o, inv_d, lo, hi, tmax) -> (hit, tnear)``  slab test over [0, tmax];
  ``ray_box_interval`` is the same over any [t0, t1].
- ``inverse_direction(d) -> inv_d``  1/d per component, ±inf for a zero component
  (the sign of the zero kept), without a ZeroDivisionError.

No function raises for finite inputs, and none returns NaN: a miss is ``t = inf``.
"""

import math

from numba import njit

from ..shading.vec import cross, dot, sub

INF = math.inf

# Ize, "Robust BVH ray traversal" (JCGT 2013): the slab distances carry at most
# gamma(3) relative error each, so widening the far end by 1 + 2 gamma(3) makes the box
# test conservative — a triangle inside a box is never culled by the box's own rounding.
_EPS = 2.0 ** -53
_GAMMA3 = 3.0 * _EPS / (1.0 - 3.0 * _EPS)
_FAR_SCALE = 1.0 + 2.0 * _GAMMA3


@njit(cache=True)
def ray_triangle(o, d, a, b, c):
    """Möller–Trumbore intersection of the line ``o + t d`` with triangle (a, b, c), two-sided.

    Returns ``(t, b1, b2)``: the hit point is ``o + t d = b0 a + b1 b + b2 c`` with
    b0 = 1 − b1 − b2, so (b1, b2) are the barycentrics of corners ``b`` and ``c``.
    ``t`` is signed (a hit behind the origin has t < 0): the caller keeps the hits
    with tmin < t < tmax. A miss — outside an edge, a ray parallel to the plane, or a
    degenerate (zero-area) triangle, where the determinant is exactly 0 — returns
    ``(inf, 0.0, 0.0)``. Points on an edge (b1 = 0, b2 = 0 or b1 + b2 = 1) hit.
    There is no culling: both sides hit, the same t either way.
    """
    e1 = sub(b, a)
    e2 = sub(c, a)
    p = cross(d, e2)
    det = dot(e1, p)
    if det == 0.0:
        return INF, 0.0, 0.0
    inv = 1.0 / det
    s = sub(o, a)
    b1 = dot(s, p) * inv
    if not (b1 >= 0.0 and b1 <= 1.0):  # written so that NaN misses too
        return INF, 0.0, 0.0
    q = cross(s, e1)
    b2 = dot(d, q) * inv
    if not (b2 >= 0.0 and b1 + b2 <= 1.0):
        return INF, 0.0, 0.0
    t = dot(e2, q) * inv
    return t, b1, b2


@njit(cache=True)
def ray_sphere(o, d, centre, radius, tmin, tmax):
    """The nearest ``t`` in (tmin, tmax) where ``o + t d`` meets the sphere (centre, radius).

    ``inf`` if neither root lies in (tmin, tmax) — a miss, a sphere behind the origin,
    or a zero direction. A ray starting inside the sphere gets the far root (the
    near one is behind it). Numerically robust (Haines et al., "Precision
    improvements for ray/sphere intersection", Ray Tracing Gems ch. 7): the half-b
    form, the discriminant from the perpendicular distance to the centre rather than
    as a difference of squares, and the near root as c / q so neither root is the
    small difference of two large numbers. A tangent ray (discriminant 0) hits once.
    """
    f = sub(o, centre)
    a = dot(d, d)
    if a == 0.0:
        return INF
    hb = dot(f, d)                     # b / 2
    k = hb / a
    l = (f[0] - k * d[0], f[1] - k * d[1], f[2] - k * d[2])  # centre → closest point on line
    disc = a * (radius * radius - dot(l, l))                # (b/2)^2 - a c
    if disc < 0.0:
        return INF
    c = dot(f, f) - radius * radius
    q = -(hb + math.copysign(math.sqrt(disc), hb))
    if q == 0.0:                       # hb = 0 and disc = 0: grazing at the origin
        t0 = 0.0
        t1 = 0.0
    else:
        t0 = c / q
        t1 = q / a
        if t1 < t0:
            t0, t1 = t1, t0
    if t0 > tmin and t0 < tmax:
        return t0
    if t1 > tmin and t1 < tmax:
        return t1
    return INF


@njit(cache=True)
def inverse_direction(d):
    """``(1/d0, 1/d1, 1/d2)`` with ±inf (sign of the zero) for a zero component."""
    x = 1.0 / d[0] if d[0] != 0.0 else math.copysign(INF, d[0])
    y = 1.0 / d[1] if d[1] != 0.0 else math.copysign(INF, d[1])
    z = 1.0 / d[2] if d[2] != 0.0 else math.copysign(INF, d[2])
    return (x, y, z)


@njit(cache=True)
def _slab(o, inv, lo, hi, tnear, tfar):
    """Narrow [tnear, tfar] by one axis's slab. A NaN slab distance (0 * inf: the ray
    is parallel to the axis and lies in one of the slab's boundary planes) counts as
    inside the slab and leaves the interval as it was, whatever the sign of inv."""
    ta = (lo - o) * inv
    tb = (hi - o) * inv
    if ta != ta or tb != tb:
        return tnear, tfar
    if tb < ta:
        ta, tb = tb, ta
    if ta > tnear:
        tnear = ta
    if tb * _FAR_SCALE < tfar:
        tfar = tb * _FAR_SCALE
    return tnear, tfar


@njit(cache=True)
def ray_box_interval(o, inv_d, lo, hi, t0, t1):
    """Slab test of ``o + t d`` against the box [lo, hi] over t in [t0, t1].

    ``inv_d`` is `inverse_direction(d)` (components may be ±inf). Returns
    ``(hit, tnear)``: hit when the ray's span inside the box overlaps [t0, t1], and
    tnear = max(t0, entry distance). Boundaries count as inside (a flat box, lo = hi
    on an axis, is hit), and the far end is widened by 1 + 2γ(3) so rounding never
    culls a box that the ray touches. An axis-parallel ray (inv_d = ±inf) outside the
    slab misses; one inside it is unconstrained by that axis. A zero direction misses.
    """
    tnear, tfar = _slab(o[0], inv_d[0], lo[0], hi[0], t0, t1)
    tnear, tfar = _slab(o[1], inv_d[1], lo[1], hi[1], tnear, tfar)
    tnear, tfar = _slab(o[2], inv_d[2], lo[2], hi[2], tnear, tfar)
    return tnear <= tfar and tnear < INF, tnear


@njit(cache=True)
def ray_box(o, inv_d, lo, hi, tmax):
    """Slab test for BVH nodes: `ray_box_interval` over [0, tmax] → ``(hit, tnear)``.

    An origin inside the box hits with tnear = 0.
    """
    return ray_box_interval(o, inv_d, lo, hi, 0.0, tmax)
