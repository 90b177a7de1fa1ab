"""A bounding volume hierarchy over a triangle mesh: binned-SAH build, closest and any hit.

Signatures (every function is ``@njit(cache=True)`` unless marked Python; all run as
plain Python under ``NUMBA_DISABLE_JIT=1``)::

    build_bvh(positions, faces, leaf_size=4, bins=16, c_trav=1.0) -> BVH   # Python
    closest_hit(lo, hi, first, count, order, tri, o, d, tmin, tmax) -> (t, face, b1, b2)
    any_hit(lo, hi, first, count, order, tri, o, d, tmin, tmax) -> bool
    closest_hit_rays(lo, hi, first, count, order, tri, origins, directions, tmin, tmax)
        -> (t (R,), face (R,), b1 (R,), b2 (R,))                            # prange over rays

    closest_hit_stack(lo, hi, first, count, order, tri, o, d, tmin, tmax, stack, stack_t)
        -> (t, face, b1, b2)          # the same, with caller-provided traversal stacks
    any_hit_stack(lo, hi, first, count, order, tri, o, d, tmin, tmax, stack) -> bool
    closest_hit_bvh(bvh, o, d, tmin, tmax) -> (t, face, b1, b2)       # the same, given a BVH
    any_hit_bvh(bvh, o, d, tmin, tmax) -> bool

``BVH`` is a NamedTuple whose fields are exactly those first six arguments, in that
order: from Python ``closest_hit(*bvh, o, d, tmin, tmax)`` works; in jitted code
(where Numba cannot star-unpack before further arguments) pass the fields
(``bvh.lo, bvh.hi, ...``) or the BVH itself to ``closest_hit_bvh`` / ``any_hit_bvh``.

Queries. ``o``, ``d`` are 3-tuples (anything indexable by 0..2 works); ``d`` need not
be unit and ``t`` is in units of ``d``. ``closest_hit`` returns the nearest triangle
with tmin < t < tmax: ``face`` is the ORIGINAL row of ``faces`` it was built from and
(b1, b2) the barycentrics of that face's corners 1 and 2 in their original order
(point = b0 P[f0] + b1 P[f1] + b2 P[f2], b0 = 1 − b1 − b2); a miss is
``(inf, -1, 0.0, 0.0)``. ``any_hit`` is True when some triangle has tmin < t < tmax and
stops at the first one it finds (opaque shadow rays). Triangles are two-sided;
zero-area triangles are never hit (`intersect.ray_triangle`); tmin >= tmax misses.
``closest_hit_rays`` runs ``closest_hit`` for R rays, origins and directions float64
(R, 3), with scalar tmin and tmax, in parallel; face is int32 (R,).

Traversal is iterative: at an interior node both children's boxes are slab-tested
(`intersect.ray_box_interval` over [tmin, best t so far]); the nearer is visited now and
the farther pushed with its entry distance, and a popped node whose entry lies beyond the
best hit is skipped. In ``closest_hit`` / ``any_hit`` the stack (`STACK_SIZE` entries)
lives in the query's own stack frame (`_local_array`), so a query allocates nothing on
the heap; the ``*_stack`` forms take the stacks from the caller instead (stack int32
(STACK_SIZE,), stack_t float64 (STACK_SIZE,); scratch, reusable, one set per thread).

Layout (N nodes, F triangles; node 0 is the root):

- ``lo``, ``hi``  float64 (N, 3): the node's box, the exact bounds of its triangles'
  corners (so it contains its children's boxes and its triangles);
- ``count``  int32 (N,): 0 for an interior node, the number of triangles (>= 1) for a leaf;
- ``first``  int32 (N,): interior: the index of the left child, the right child is
  ``first + 1`` (children are allocated in pairs); leaf: its triangles are BVH slots
  ``first : first + count``;
- ``order``  int32 (F,): BVH slot → original face index (a permutation of 0..F-1);
- ``tri``    float64 (F, 3, 3): ``tri[s, k]`` is corner k (original corner order) of
  face ``order[s]``, copied so a leaf reads its triangles contiguously.

F = 0 gives N = 0 (every array empty) and every query misses. The tree is at most
`MAX_DEPTH` levels below the root, so traversal never needs more than `STACK_SIZE`
stack entries.

Build: binned SAH (`BINS` bins along the longest axis of the node's triangle-box
centroids; cost C_TRAV + (A_L N_L + A_R N_R) / A against N for a leaf, in units of
one triangle test), iterative with an explicit stack, entirely in Numba. A node
becomes a leaf when it has at most ``2`` triangles, or at most ``leaf_size`` and SAH
says a leaf is cheaper. Where every centroid coincides, or the depth budget is
running out, the node is split at its object median instead, which keeps the depth
within MAX_DEPTH for any input.
"""

from typing import NamedTuple

import numpy as np
from numba import carray, njit, prange, types
from numba.core import cgutils
from numba.extending import intrinsic, overload

from ..errors import LuxelError
from .intersect import inverse_direction, ray_box_interval, ray_triangle

__all__ = ["BVH", "build_bvh", "closest_hit", "any_hit", "closest_hit_stack", "any_hit_stack",
           "closest_hit_bvh", "any_hit_bvh", "closest_hit_rays",
           "BINS", "LEAF_SIZE", "C_TRAV", "MAX_DEPTH", "STACK_SIZE"]

BINS = 16          # SAH bins per split (build_bvh's default)
LEAF_SIZE = 4      # the most triangles SAH may leave in a leaf (build_bvh's default)
C_TRAV = 1.0       # cost of visiting an interior node, in triangle tests (default)
MIN_LEAF = 2       # never split a node with this many triangles or fewer
MAX_DEPTH = 60     # a leaf is at most this many levels below the root
STACK_SIZE = 64    # traversal stack entries (> MAX_DEPTH)


class BVH(NamedTuple):
    """The flat arrays of a BVH (see the module docstring for the layout)."""
    lo: np.ndarray      # float64 (N, 3)
    hi: np.ndarray      # float64 (N, 3)
    first: np.ndarray   # int32 (N,)
    count: np.ndarray   # int32 (N,)
    order: np.ndarray   # int32 (F,)
    tri: np.ndarray     # float64 (F, 3, 3)

    @property
    def node_count(self):
        return self.lo.shape[0]


# ================================================================ build

@njit(cache=True)
def _triangle_boxes(positions, faces):
    """Per-face box (lo, hi) and box centre, each float64 (F, 3)."""
    F = faces.shape[0]
    tlo = np.empty((F, 3))
    thi = np.empty((F, 3))
    cen = np.empty((F, 3))
    for f in range(F):
        for k in range(3):
            a = positions[faces[f, 0], k]
            b = positions[faces[f, 1], k]
            c = positions[faces[f, 2], k]
            mn = min(a, min(b, c))
            mx = max(a, max(b, c))
            tlo[f, k] = mn
            thi[f, k] = mx
            cen[f, k] = 0.5 * (mn + mx)
    return tlo, thi, cen


@njit(cache=True)
def _half_area(lx, ly, lz, hx, hy, hz):
    """Half the surface area of the box [l, h] (the SAH only needs ratios)."""
    dx = hx - lx
    dy = hy - ly
    dz = hz - lz
    return dx * dy + dy * dz + dz * dx


@njit(cache=True)
def _ceil_log2(n):
    """Smallest k with 2**k >= n, for n >= 1."""
    k = 0
    m = 1
    while m < n:
        m *= 2
        k += 1
    return k


@njit(cache=True)
def _bin_of(c, cmin, scale, bins):
    """SAH bin of centroid coordinate c: floor((c - cmin) * scale), clamped to bins - 1."""
    b = int((c - cmin) * scale)
    if b > bins - 1:
        b = bins - 1
    return b


@njit(cache=True)
def _median_split(order, cen, start, end, axis):
    """Sort order[start:end] by centroid along axis; return the middle index."""
    seg = order[start:end].copy()
    keys = np.empty(seg.shape[0])
    for i in range(seg.shape[0]):
        keys[i] = cen[seg[i], axis]
    idx = np.argsort(keys, kind="mergesort")
    for i in range(seg.shape[0]):
        order[start + i] = seg[idx[i]]
    return start + (end - start) // 2


@njit(cache=True)
def _sah_split(order, tlo, thi, cen, start, end, axis, cmin, scale, parent_area, c_trav,
               bin_count, bin_lo, bin_hi, right_area, right_count):
    """Bin order[start:end] along axis and find the cheapest split between bins.

    Returns (split_bin, cost): triangles with bin < split_bin go left. The cost is
    c_trav + (A_L N_L + A_R N_R) / A_parent; both sides are non-empty.
    """
    bins = bin_count.shape[0]
    for b in range(bins):
        bin_count[b] = 0
        for k in range(3):
            bin_lo[b, k] = np.inf
            bin_hi[b, k] = -np.inf
    for i in range(start, end):
        f = order[i]
        b = _bin_of(cen[f, axis], cmin, scale, bins)
        bin_count[b] += 1
        for k in range(3):
            if tlo[f, k] < bin_lo[b, k]:
                bin_lo[b, k] = tlo[f, k]
            if thi[f, k] > bin_hi[b, k]:
                bin_hi[b, k] = thi[f, k]
    # sweep from the right: right_area[b], right_count[b] describe bins b..bins-1
    lx = ly = lz = np.inf
    hx = hy = hz = -np.inf
    n = 0
    for b in range(bins - 1, 0, -1):
        n += bin_count[b]
        lx = min(lx, bin_lo[b, 0]); ly = min(ly, bin_lo[b, 1]); lz = min(lz, bin_lo[b, 2])
        hx = max(hx, bin_hi[b, 0]); hy = max(hy, bin_hi[b, 1]); hz = max(hz, bin_hi[b, 2])
        right_count[b] = n
        right_area[b] = _half_area(lx, ly, lz, hx, hy, hz) if n > 0 else 0.0
    # sweep from the left, evaluating the split before bin s
    lx = ly = lz = np.inf
    hx = hy = hz = -np.inf
    n = 0
    best_s = -1
    best = np.inf
    for s in range(1, bins):
        b = s - 1
        n += bin_count[b]
        lx = min(lx, bin_lo[b, 0]); ly = min(ly, bin_lo[b, 1]); lz = min(lz, bin_lo[b, 2])
        hx = max(hx, bin_hi[b, 0]); hy = max(hy, bin_hi[b, 1]); hz = max(hz, bin_hi[b, 2])
        if n == 0 or right_count[s] == 0:
            continue
        cost = _half_area(lx, ly, lz, hx, hy, hz) * n + right_area[s] * right_count[s]
        if cost < best:
            best = cost
            best_s = s
    if parent_area > 0.0:
        return best_s, c_trav + best / parent_area
    return best_s, c_trav + (end - start)  # a point-sized node: SAH has no opinion


@njit(cache=True)
def _partition(order, cen, start, end, axis, cmin, scale, bins, split_bin):
    """Reorder order[start:end] so bins < split_bin come first; return the boundary."""
    i = start
    j = end - 1
    while i <= j:
        if _bin_of(cen[order[i], axis], cmin, scale, bins) < split_bin:
            i += 1
        else:
            tmp = order[i]
            order[i] = order[j]
            order[j] = tmp
            j -= 1
    return i


@njit(cache=True)
def _build(positions, faces, leaf_size, bins, c_trav):
    """The binned-SAH build. Returns (lo, hi, first, count, order, n_nodes), the node
    arrays sized for the worst case 2F - 1 (only the first n_nodes are used)."""
    F = faces.shape[0]
    order = np.arange(F).astype(np.int32)
    n_max = max(2 * F - 1, 0)
    lo = np.empty((n_max, 3))
    hi = np.empty((n_max, 3))
    first = np.zeros(n_max, np.int32)
    count = np.zeros(n_max, np.int32)
    if F == 0:
        return lo, hi, first, count, order, 0
    tlo, thi, cen = _triangle_boxes(positions, faces)

    bin_count = np.zeros(bins, np.int64)
    bin_lo = np.empty((bins, 3))
    bin_hi = np.empty((bins, 3))
    right_area = np.zeros(bins)
    right_count = np.zeros(bins, np.int64)

    # explicit DFS stack of (node, start, end, depth); it never holds more than depth + 1
    st_node = np.empty(MAX_DEPTH + 2, np.int64)
    st_start = np.empty(MAX_DEPTH + 2, np.int64)
    st_end = np.empty(MAX_DEPTH + 2, np.int64)
    st_depth = np.empty(MAX_DEPTH + 2, np.int64)
    st_node[0] = 0
    st_start[0] = 0
    st_end[0] = F
    st_depth[0] = 0
    sp = 1
    n_nodes = 1
    while sp > 0:
        sp -= 1
        node = st_node[sp]
        start = st_start[sp]
        end = st_end[sp]
        depth = st_depth[sp]
        n = end - start

        # the node's box and its centroids' box
        blx = bly = blz = np.inf
        bhx = bhy = bhz = -np.inf
        clx = cly = clz = np.inf
        chx = chy = chz = -np.inf
        for i in range(start, end):
            f = order[i]
            blx = min(blx, tlo[f, 0]); bly = min(bly, tlo[f, 1]); blz = min(blz, tlo[f, 2])
            bhx = max(bhx, thi[f, 0]); bhy = max(bhy, thi[f, 1]); bhz = max(bhz, thi[f, 2])
            clx = min(clx, cen[f, 0]); cly = min(cly, cen[f, 1]); clz = min(clz, cen[f, 2])
            chx = max(chx, cen[f, 0]); chy = max(chy, cen[f, 1]); chz = max(chz, cen[f, 2])
        lo[node, 0] = blx; lo[node, 1] = bly; lo[node, 2] = blz
        hi[node, 0] = bhx; hi[node, 1] = bhy; hi[node, 2] = bhz

        if n <= MIN_LEAF:
            first[node] = start
            count[node] = n
            continue

        # longest centroid axis
        ex = chx - clx
        ey = chy - cly
        ez = chz - clz
        axis = 0
        extent = ex
        cmin = clx
        if ey > extent:
            axis = 1
            extent = ey
            cmin = cly
        if ez > extent:
            axis = 2
            extent = ez
            cmin = clz
        scale = bins / extent if extent > 0.0 else np.inf

        if scale < np.inf and depth + _ceil_log2(n) < MAX_DEPTH:  # room for SAH
            split_bin, cost = _sah_split(order, tlo, thi, cen, start, end, axis, cmin, scale,
                                         _half_area(blx, bly, blz, bhx, bhy, bhz), c_trav,
                                         bin_count, bin_lo, bin_hi, right_area, right_count)
            if n <= leaf_size and n <= cost:
                first[node] = start
                count[node] = n
                continue
            mid = _partition(order, cen, start, end, axis, cmin, scale, bins, split_bin)
            if mid <= start or mid >= end:   # cannot happen (both sides are non-empty)
                mid = _median_split(order, cen, start, end, axis)
        elif n <= leaf_size:   # coincident centroids or depth budget spent, small: a leaf
            first[node] = start
            count[node] = n
            continue
        else:
            mid = _median_split(order, cen, start, end, axis)

        left = n_nodes
        n_nodes += 2
        first[node] = left
        count[node] = 0
        # push right then left, so the left subtree is built (and laid out) first
        st_node[sp] = left + 1
        st_start[sp] = mid
        st_end[sp] = end
        st_depth[sp] = depth + 1
        sp += 1
        st_node[sp] = left
        st_start[sp] = start
        st_end[sp] = mid
        st_depth[sp] = depth + 1
        sp += 1
    return lo, hi, first, count, order, n_nodes


@njit(cache=True)
def _gather_triangles(positions, faces, order):
    """tri[s, k] = positions[faces[order[s], k]], float64 (F, 3, 3)."""
    F = order.shape[0]
    tri = np.empty((F, 3, 3))
    for s in range(F):
        f = order[s]
        for k in range(3):
            v = faces[f, k]
            tri[s, k, 0] = positions[v, 0]
            tri[s, k, 1] = positions[v, 1]
            tri[s, k, 2] = positions[v, 2]
    return tri


def build_bvh(positions, faces, leaf_size=LEAF_SIZE, bins=BINS, c_trav=C_TRAV):
    """Build the BVH of triangles ``faces`` (int (F, 3)) over ``positions`` (float (V, 3)).

    ``leaf_size``: the most triangles SAH may leave in a leaf (nodes of up to 2 are
    always leaves); ``bins``: SAH bins per split (>= 2); ``c_trav``: the cost of an
    interior node relative to one triangle test. Returns a `BVH`; F = 0 gives the
    empty BVH (N = 0). Raises LuxelError for bad shapes, indices or parameters.
    """
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    if positions.size == 0:
        positions = positions.reshape(0, 3)
    if positions.ndim != 2 or positions.shape[1] != 3:
        raise LuxelError(f"build_bvh: positions must have shape (V, 3), got {positions.shape}")
    if not np.isfinite(positions).all():
        raise LuxelError("build_bvh: positions must all be finite")
    faces = np.asarray(faces)
    if faces.size == 0:
        faces = faces.reshape(0, 3)
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise LuxelError(f"build_bvh: faces must have shape (F, 3), got {faces.shape}")
    if len(faces) and (faces.min() < 0 or faces.max() >= len(positions)):
        raise LuxelError(f"build_bvh: faces index vertices outside 0..{len(positions) - 1}")
    faces = np.ascontiguousarray(faces, dtype=np.int32)
    if int(bins) < 2 or int(leaf_size) < 1 or not float(c_trav) >= 0.0:
        raise LuxelError(f"build_bvh: need bins >= 2, leaf_size >= 1, c_trav >= 0 "
                         f"(got {bins}, {leaf_size}, {c_trav})")
    lo, hi, first, count, order, n = _build(positions, faces, int(leaf_size), int(bins),
                                            float(c_trav))
    tri = _gather_triangles(positions, faces, order)
    return BVH(lo[:n].copy(), hi[:n].copy(), first[:n].copy(), count[:n].copy(), order, tri)


# ================================================================ queries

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
    costs ~40% of a primary ray's traversal); as plain Python, np.empty.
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
        n = count[node]
        if n > 0:
            s0 = first[node]
            for s in range(s0, s0 + n):
                t, b1, b2 = ray_triangle(o, d, _corner(tri, s, 0), _corner(tri, s, 1),
                                         _corner(tri, s, 2))
                if t > tmin and t < best_t:
                    best_t = t
                    best_s = s
                    best_b1 = b1
                    best_b2 = b2
        else:
            left = first[node]
            right = left + 1
            hl, tl = ray_box_interval(o, inv, _row(lo, left), _row(hi, left), tmin, best_t)
            hr, tr = ray_box_interval(o, inv, _row(lo, right), _row(hi, right), tmin, best_t)
            if hl and hr:   # near child now, far child later
                if tr < tl:
                    node = right
                    stack[sp] = left
                    stack_t[sp] = tl
                else:
                    node = left
                    stack[sp] = right
                    stack_t[sp] = tr
                sp += 1
                continue
            if hl:
                node = left
                continue
            if hr:
                node = right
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
        n = count[node]
        if n > 0:
            s0 = first[node]
            for s in range(s0, s0 + n):
                t, b1, b2 = ray_triangle(o, d, _corner(tri, s, 0), _corner(tri, s, 1),
                                         _corner(tri, s, 2))
                if t > tmin and t < tmax:
                    return True
        else:
            left = first[node]
            right = left + 1
            hl, tl = ray_box_interval(o, inv, _row(lo, left), _row(hi, left), tmin, tmax)
            hr, tr = ray_box_interval(o, inv, _row(lo, right), _row(hi, right), tmin, tmax)
            if hl and hr:
                if tr < tl:
                    node = right
                    stack[sp] = left
                else:
                    node = left
                    stack[sp] = right
                sp += 1
                continue
            if hl:
                node = left
                continue
            if hr:
                node = right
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
