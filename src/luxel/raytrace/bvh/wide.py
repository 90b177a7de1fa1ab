"""The 4-wide BVH (BVH4): the binary tree collapsed to nodes of up to four children, whose
boxes are slab-tested together in vector instructions (see the package docstring)."""

import math
from typing import NamedTuple

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic, overload

from ..intersect import _FAR_SCALE, inverse_direction, ray_box_interval, ray_triangle
from .traverse import _corner, _row

WIDTH = 4          # children per wide node
LANE_BITS = 2      # a stack entry is wide node << LANE_BITS | lane (WIDTH = 2**LANE_BITS)
INF = math.inf


class WideBVH(NamedTuple):
    """The arrays of a `build_wide` BVH4 (M wide nodes; see the package docstring)."""
    bounds: np.ndarray  # float32 (M, 6, WIDTH): lo x, y, z then hi x, y, z of each child
    child: np.ndarray   # int32 (M, WIDTH): interior child: its wide node; leaf: first slot
    size: np.ndarray    # int32 (M, WIDTH): 0 interior child, n >= 1 a leaf of n triangles
    split: np.ndarray   # int32 (N,): binary node -> first BVH slot of its right child

    @property
    def node_count(self):
        return self.bounds.shape[0]


# ================================================================ build

@njit(cache=True)
def _collapse(first, count, area):
    """The wide nodes of the binary tree (first, count; area: each node's box's half
    surface area): each opens a binary node's children, the largest first, until it has
    WIDTH or only leaves. Returns (lane_node int32 (M, WIDTH): the binary node in each
    lane, -1 past the node's children; child; size; split)."""
    N = first.shape[0]
    start = np.empty(N, np.int32)   # each binary node's first slot (children after parents)
    for b in range(N - 1, -1, -1):
        start[b] = first[b] if count[b] > 0 else start[first[b]]
    split = np.zeros(N, np.int32)
    for b in range(N):
        if count[b] == 0:
            split[b] = start[first[b] + 1]
    m_max = (N + 1) // 2 + 1   # one wide node per interior binary node, and the root
    lane_node = np.full((m_max, WIDTH), -1, np.int32)
    child = np.zeros((m_max, WIDTH), np.int32)
    size = np.zeros((m_max, WIDTH), np.int32)
    binary = np.empty(m_max, np.int32)     # wide node -> the binary node it opens
    if N == 0:
        return lane_node[:0], child[:0], size[:0], split
    binary[0] = 0
    M = 1
    w = 0
    while w < M:   # wide nodes in breadth-first order: siblings are adjacent
        lanes = lane_node[w]
        lanes[0] = binary[w]
        n = 1
        while n < WIDTH:
            widest = -1
            widest_area = -1.0
            for k in range(n):
                if count[lanes[k]] == 0 and area[lanes[k]] > widest_area:
                    widest, widest_area = k, area[lanes[k]]
            if widest < 0:
                break
            c = lanes[widest]
            lanes[widest] = first[c]
            lanes[n] = first[c] + 1
            n += 1
        for k in range(n):
            c = lanes[k]
            if count[c] > 0:
                child[w, k] = first[c]
                size[w, k] = count[c]
            else:
                binary[M] = c
                child[w, k] = M
                M += 1
        w += 1
    return lane_node[:M], child[:M], size[:M], split


def _float32_outwards(x, down):
    """float32 of x rounded towards -inf (down) or +inf: the nearest float32 that is not
    inside the float64 bound."""
    f = x.astype(np.float32)
    wrong = f > x if down else f < x
    f[wrong] = np.nextafter(f[wrong], np.float32(-np.inf if down else np.inf))
    return f


def build_wide(bvh):
    """The BVH4 of a binary `BVH` (build.build_bvh): the same leaves and triangle slots,
    with every child box rounded outwards to float32 (it still contains its triangles)."""
    ext = bvh.hi - bvh.lo
    area = ext[:, 0] * ext[:, 1] + ext[:, 1] * ext[:, 2] + ext[:, 2] * ext[:, 0]
    lane_node, child, size, split = _collapse(bvh.first, bvh.count, area)
    empty = lane_node < 0
    bounds = np.empty((len(lane_node), 6, WIDTH), np.float32)
    for box, rows, down in ((bvh.lo, slice(0, 3), True), (bvh.hi, slice(3, 6), False)):
        corner = box[np.where(empty, 0, lane_node)]    # (M, WIDTH, 3)
        corner[empty] = np.inf                         # an empty lane: no ray meets it
        bounds[:, rows] = _float32_outwards(corner, down).transpose(0, 2, 1)
    return WideBVH(bounds, child.copy(), size.copy(), split)


# ================================================================ queries

def _lane_entries(bounds, node, o, inv, t0, t1):
    """Where the ray enters each child box of wide node ``node`` within [t0, t1], inf
    where it misses (a WIDTH-tuple): intersect.ray_box_interval for the WIDTH boxes at
    once. Under Numba, one vector instruction per step for all WIDTH lanes
    (`_lane_entries_simd`); this plain-Python form says what it computes.

    Each axis's entry is the distance to the box's near plane (lo where the direction is
    positive, hi where it is negative), its exit the distance to the far one widened by
    1 + 2γ(3) (intersect._slab). A NaN distance (0 * inf: a ray parallel to the axis in
    a boundary plane) fails the comparisons and leaves the interval open, as in _slab."""
    out = []
    for k in range(WIDTH):
        tn, tf = t0, t1
        for a in range(3):
            near, far = (a, 3 + a) if inv[a] >= 0.0 else (3 + a, a)
            t = (float(bounds[node, near, k]) - o[a]) * inv[a]
            tn = t if t > tn else tn
            t = (float(bounds[node, far, k]) - o[a]) * inv[a] * _FAR_SCALE
            tf = t if t < tf else tf
        out.append(tn if tn <= tf else INF)
    return tuple(out)


@intrinsic
def _lane_entries_simd(typingctx, bounds, node, o, inv, t0, t1):
    """`_lane_entries` as LLVM vector code: each bounds row (WIDTH float32) is loaded as one
    vector, widened to float64 and slab-tested against all WIDTH boxes at once (the same
    IEEE operations in the same order, so the same numbers as the plain form)."""
    if not (isinstance(bounds, types.Array) and bounds.ndim == 3 and bounds.layout == "C"
            and bounds.dtype == types.float32):
        return None
    result = types.UniTuple(types.float64, WIDTH)

    def codegen(context, builder, signature, args):
        bounds_v, node_v, o_v, inv_v, t0_v, t1_v = args
        f64 = ir.DoubleType()
        f32x = ir.VectorType(ir.FloatType(), WIDTH)
        f64x = ir.VectorType(f64, WIDTH)
        i64 = ir.IntType(64)
        ary = context.make_array(signature.args[0])(context, builder, bounds_v)
        node64 = context.cast(builder, node_v, signature.args[1], types.int64)
        base = builder.gep(ary.data, [builder.mul(node64, ir.Constant(i64, 6 * WIDTH))])

        def splat(x):
            v = builder.insert_element(ir.Constant(f64x, ir.Undefined), x, ir.Constant(i64, 0))
            return builder.shuffle_vector(v, ir.Constant(f64x, ir.Undefined),
                                          ir.Constant(ir.VectorType(ir.IntType(32), WIDTH),
                                                      [0] * WIDTH))

        def row(r):  # bounds[node, r, :] as float64 (WIDTH,)
            ptr = builder.gep(base, [builder.mul(r, ir.Constant(i64, WIDTH))])
            v = builder.load(builder.bitcast(ptr, f32x.as_pointer()), align=4)
            return builder.fpext(v, f64x)

        def convert(x, ty):
            return context.cast(builder, x, ty, types.float64)

        tn = splat(convert(t0_v, signature.args[4]))
        tf = splat(convert(t1_v, signature.args[5]))
        scale = splat(ir.Constant(f64, _FAR_SCALE))
        for a in range(3):
            oa = splat(convert(builder.extract_value(o_v, a), signature.args[2][a]))
            inv_a = convert(builder.extract_value(inv_v, a), signature.args[3][a])
            positive = builder.fcmp_ordered(">=", inv_a, ir.Constant(f64, 0.0))
            near = builder.select(positive, ir.Constant(i64, a), ir.Constant(i64, 3 + a))
            far = builder.select(positive, ir.Constant(i64, 3 + a), ir.Constant(i64, a))
            ia = splat(inv_a)
            t = builder.fmul(builder.fsub(row(near), oa), ia)
            tn = builder.select(builder.fcmp_ordered(">", t, tn), t, tn)
            t = builder.fmul(builder.fmul(builder.fsub(row(far), oa), ia), scale)
            tf = builder.select(builder.fcmp_ordered("<", t, tf), t, tf)
        entry = builder.select(builder.fcmp_ordered("<=", tn, tf), tn,
                               splat(ir.Constant(f64, INF)))
        out = context.make_tuple(builder, result, [
            builder.extract_element(entry, ir.Constant(i64, k)) for k in range(WIDTH)])
        return out

    return result(bounds, node, o, inv, t0, t1), codegen


@overload(_lane_entries, inline="always")
def _lane_entries_jit(bounds, node, o, inv, t0, t1):
    def impl(bounds, node, o, inv, t0, t1):
        return _lane_entries_simd(bounds, node, o, inv, t0, t1)
    return impl


@njit(cache=True)
def _precedes(a, b, lo, hi, first, count, split, o, inv, tmin):
    """Whether the binary traversal (traverse.closest_hit) reaches BVH slot a before slot
    b on this ray: at the node where their paths part, the child the ray enters first
    (the left on equal entries) goes first; in one leaf, the lower slot. Ties between
    triangles at the same t are resolved by it, so the wide traversal picks the same one."""
    node = 0
    while count[node] == 0:
        left = first[node]
        a_right = a >= split[node]
        if a_right == (b >= split[node]):
            node = left + 1 if a_right else left
            continue
        tl = ray_box_interval(o, inv, _row(lo, left), _row(hi, left), tmin, INF)[1]
        tr = ray_box_interval(o, inv, _row(lo, left + 1), _row(hi, left + 1), tmin, INF)[1]
        return a_right == (tr < tl)
    return a < b


@njit(cache=True, inline="always")  # per ray: no call, no argument copy
def _walk(bounds, child, size, split, lo, hi, first, count, tri, o, d, tmin, tmax, stack,
          stack_t, first_found):
    """The BVH4 traversal of both queries → (t, slot, b1, b2), slot -1 for no hit: the
    nearest hit with tmin < t < tmax, or (first_found) the first one met. Children met are
    pushed farthest first, so the nearest is visited next; an entry beyond the best hit
    so far is skipped when popped."""
    if bounds.shape[0] == 0:
        return INF, -1, 0.0, 0.0
    inv = inverse_direction(d)
    if not ray_box_interval(o, inv, _row(lo, 0), _row(hi, 0), tmin, tmax)[0]:
        return INF, -1, 0.0, 0.0   # the root's box alone first: most primary rays miss it
    best_t = tmax
    best_s = np.int64(-1)  # (not a literal -1: _precedes would compile twice)
    best_b1 = 0.0
    best_b2 = 0.0
    node = 0
    sp = 0
    while True:
        entry = _lane_entries(bounds, node, o, inv, tmin, best_t)
        base = sp
        for k in range(WIDTH):   # push the children met, keeping the pushed ones farthest first
            t = entry[k]
            if t < INF:
                j = sp
                while j > base and stack_t[j - 1] < t:
                    stack[j] = stack[j - 1]
                    stack_t[j] = stack_t[j - 1]
                    j -= 1
                stack[j] = node * WIDTH + k
                stack_t[j] = t
                sp += 1
        node = -1
        while sp > 0:   # the nearest pending child not beyond the best hit: leaves now
            sp -= 1
            if stack_t[sp] > best_t:
                continue
            w, k = stack[sp] >> LANE_BITS, stack[sp] & (WIDTH - 1)
            n = size[w, k]
            if n == 0:
                node = child[w, k]
                break
            for s in range(child[w, k], child[w, k] + n):
                t, b1, b2 = ray_triangle(o, d, _corner(tri, s, 0), _corner(tri, s, 1),
                                         _corner(tri, s, 2))
                if t > tmin and (t < best_t or (t == best_t and best_s >= 0 and _precedes(
                        s, best_s, lo, hi, first, count, split, o, inv, tmin))):
                    best_t, best_s, best_b1, best_b2 = t, s, b1, b2
                    if first_found:
                        return best_t, best_s, best_b1, best_b2
        if node < 0:
            break
    if best_s < 0:
        return INF, -1, 0.0, 0.0
    return best_t, best_s, best_b1, best_b2


@njit(cache=True, inline="always")
def closest_hit_wide(bounds, child, size, split, lo, hi, first, count, order, tri, o, d,
                     tmin, tmax, stack, stack_t):
    """The nearest triangle hit with tmin < t < tmax through the BVH4 → (t, face, b1, b2),
    exactly `closest_hit`'s answer (ties too). bounds, child, size, split: the `WideBVH`;
    lo .. tri: the binary `BVH` it was built from; stack int32, stack_t float64
    (STACK_SIZE,): scratch."""
    t, s, b1, b2 = _walk(bounds, child, size, split, lo, hi, first, count, tri, o, d, tmin,
                         tmax, stack, stack_t, False)
    return (t, int(order[s]), b1, b2) if s >= 0 else (INF, -1, 0.0, 0.0)


@njit(cache=True, inline="always")
def any_hit_wide(bounds, child, size, split, lo, hi, first, count, tri, o, d, tmin, tmax,
                 stack, stack_t):
    """True when some triangle is hit with tmin < t < tmax, through the BVH4; stops at the
    first found (`any_hit`'s answer). Arguments as `closest_hit_wide` (no order)."""
    return _walk(bounds, child, size, split, lo, hi, first, count, tri, o, d, tmin, tmax,
                 stack, stack_t, True)[1] >= 0
