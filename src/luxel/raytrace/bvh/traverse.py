"""The BVH's queries: closest and any hit, iterative, with the stack in the query's own frame
or the caller's (see the package docstring)."""

import numpy as np
from numba import carray, njit, prange, types
from numba.core import cgutils
from numba.extending import intrinsic, overload

from ..intersect import inverse_direction, ray_box_interval, ray_triangle
from .build import MAX_DEPTH

STACK_SIZE = 3 * MAX_DEPTH + 4  # traversal stack entries: a wide node pops one and pushes <= 4


@intrinsic
def _alloca(typingctx, n, dtype):
    """A pointer to ``n`` (a compile-time int) elements of ``dtype`` on the calling
    function's stack frame (LLVM alloca in its entry block): freed when it returns."""
    if not isinstance(n, types.IntegerLiteral):
        return None
    size = n.literal_value
    item = dtype.dtype

    def codegen(context, builder, signature, args):
        return cgutils.alloca_once(builder, context.get_data_type(item), size=size)

    return types.CPointer(item)(n, dtype), codegen


def _local_array(n, dtype):
    """An uninitialised 1-D scratch array of n elements that must not outlive the caller.

    Under Numba, a view of stack memory in the caller's frame (no heap allocation, which
    costs a large share of a primary ray's traversal); as plain Python, np.empty.
    """
    return np.empty(n, dtype)


@overload(_local_array, inline="always")
def _local_array_jit(n, dtype):
    def impl(n, dtype):
        return carray(_alloca(n, dtype), n)
    return impl


@njit(cache=True)
def _row(a, i):
    return (a[i, 0], a[i, 1], a[i, 2])


@njit(cache=True)
def _corner(tri, s, k):
    return (tri[s, k, 0], tri[s, k, 1], tri[s, k, 2])


@njit(cache=True)
def _children(lo, hi, left, o, inv, tmin, tmax):
    """The children (left, left + 1) of an interior node whose boxes the ray meets within
    [tmin, tmax], nearer first: (near, far, far's entry t), -1 for none (so near is -1
    only when both are missed)."""
    right = left + 1
    hl, tl = ray_box_interval(o, inv, _row(lo, left), _row(hi, left), tmin, tmax)
    hr, tr = ray_box_interval(o, inv, _row(lo, right), _row(hi, right), tmin, tmax)
    if hl and hr:
        if tr < tl:
            return right, left, tl
        return left, right, tr
    if hl:
        return left, -1, 0.0
    if hr:
        return right, -1, 0.0
    return -1, -1, 0.0


@njit(cache=True)
def _leaf_nearest(tri, s0, n, o, d, tmin, best_t, best_s, best_b1, best_b2):
    """The nearest of a leaf's triangles (BVH slots s0 .. s0 + n) with tmin < t < best_t,
    as (t, slot, b1, b2); the best so far (best_*) when none is nearer."""
    for s in range(s0, s0 + n):
        t, b1, b2 = ray_triangle(o, d, _corner(tri, s, 0), _corner(tri, s, 1),
                                 _corner(tri, s, 2))
        if t > tmin and t < best_t:
            best_t, best_s, best_b1, best_b2 = t, s, b1, b2
    return best_t, best_s, best_b1, best_b2


@njit(cache=True)
def closest_hit(lo, hi, first, count, order, tri, o, d, tmin, tmax):
    """The nearest triangle hit with tmin < t < tmax → (t, face, b1, b2).

    lo, hi float64 (N, 3); first, count int32 (N,); order int32 (F,); tri float64
    (F, 3, 3) — the `BVH` fields; o, d 3-tuples. face is the original face index,
    (b1, b2) the barycentrics of its corners 1 and 2; a miss is (inf, -1, 0.0, 0.0).
    Near child first; a node whose box entry is beyond the best hit so far is skipped.
    """
    stack = _local_array(STACK_SIZE, np.int32)      # node indices to visit later
    stack_t = _local_array(STACK_SIZE, np.float64)  # and their box entry distances
    return closest_hit_stack(lo, hi, first, count, order, tri, o, d, tmin, tmax,
                             stack, stack_t)


@njit(cache=True, inline="always")  # per ray: no call, no argument copy
def closest_hit_stack(lo, hi, first, count, order, tri, o, d, tmin, tmax, stack, stack_t):
    """`closest_hit` with caller-provided traversal stacks, int32 (STACK_SIZE,) for node
    indices and float64 (STACK_SIZE,) for their entry distances (scratch: their contents
    on entry do not matter; they may be reused across calls, one pair per thread)."""
    if lo.shape[0] == 0:
        return np.inf, -1, 0.0, 0.0
    inv = inverse_direction(d)
    best_t = tmax
    best_s = -1
    best_b1 = 0.0
    best_b2 = 0.0
    hit, tn = ray_box_interval(o, inv, _row(lo, 0), _row(hi, 0), tmin, best_t)
    if not hit:
        return np.inf, -1, 0.0, 0.0
    node = 0
    sp = 0
    while True:
        if count[node] > 0:
            best_t, best_s, best_b1, best_b2 = _leaf_nearest(
                tri, first[node], count[node], o, d, tmin, best_t, best_s, best_b1, best_b2)
        else:
            near, far, t_far = _children(lo, hi, first[node], o, inv, tmin, best_t)
            if far >= 0:  # near child now, far child later
                stack[sp] = far
                stack_t[sp] = t_far
                sp += 1
            if near >= 0:
                node = near
                continue
        # pop the next node whose entry is not beyond the best hit so far
        found = False
        while sp > 0:
            sp -= 1
            if stack_t[sp] <= best_t:
                node = stack[sp]
                found = True
                break
        if not found:
            break
    if best_s < 0:
        return np.inf, -1, 0.0, 0.0
    return best_t, int(order[best_s]), best_b1, best_b2


@njit(cache=True)
def any_hit(lo, hi, first, count, order, tri, o, d, tmin, tmax):
    """True when some triangle is hit with tmin < t < tmax; stops at the first found.

    Arguments as `closest_hit`.
    """
    stack = _local_array(STACK_SIZE, np.int32)
    return any_hit_stack(lo, hi, first, count, order, tri, o, d, tmin, tmax, stack)


@njit(cache=True, inline="always")  # per ray: no call, no argument copy
def any_hit_stack(lo, hi, first, count, order, tri, o, d, tmin, tmax, stack):
    """`any_hit` with a caller-provided int32 (STACK_SIZE,) traversal stack (scratch)."""
    if lo.shape[0] == 0:
        return False
    inv = inverse_direction(d)
    hit, tn = ray_box_interval(o, inv, _row(lo, 0), _row(hi, 0), tmin, tmax)
    if not hit:
        return False
    node = 0
    sp = 0
    while True:
        if count[node] > 0:  # (a leaf holds a few triangles: testing them all costs ~nothing)
            if _leaf_nearest(tri, first[node], count[node], o, d, tmin, tmax, -1, 0.0, 0.0)[1] >= 0:
                return True
        else:
            near, far, _ = _children(lo, hi, first[node], o, inv, tmin, tmax)
            if far >= 0:
                stack[sp] = far
                sp += 1
            if near >= 0:
                node = near
                continue
        if sp == 0:
            return False
        sp -= 1
        node = stack[sp]


@njit(cache=True)
def closest_hit_bvh(bvh, o, d, tmin, tmax):
    """`closest_hit` taking the `BVH` NamedTuple itself (from Python or jitted code)."""
    return closest_hit(bvh.lo, bvh.hi, bvh.first, bvh.count, bvh.order, bvh.tri,
                       o, d, tmin, tmax)


@njit(cache=True)
def any_hit_bvh(bvh, o, d, tmin, tmax):
    """`any_hit` taking the `BVH` NamedTuple itself (from Python or jitted code)."""
    return any_hit(bvh.lo, bvh.hi, bvh.first, bvh.count, bvh.order, bvh.tri,
                   o, d, tmin, tmax)


@njit(cache=True, parallel=True)
def closest_hit_rays(lo, hi, first, count, order, tri, origins, directions, tmin, tmax):
    """`closest_hit` for each of R rays (origins, directions float64 (R, 3); scalar
    tmin, tmax), in parallel over rays. Returns t float64 (R,), face int32
    (R,), b1, b2 float64 (R,)."""
    R = origins.shape[0]
    t_out = np.empty(R)
    f_out = np.empty(R, np.int32)
    b1_out = np.empty(R)
    b2_out = np.empty(R)
    for r in prange(R):
        t, f, b1, b2 = closest_hit(lo, hi, first, count, order, tri,
                                   _row(origins, r), _row(directions, r), tmin, tmax)
        t_out[r] = t
        f_out[r] = f
        b1_out[r] = b1
        b2_out[r] = b2
    return t_out, f_out, b1_out, b2_out
