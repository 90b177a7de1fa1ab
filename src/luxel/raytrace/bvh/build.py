"""The BVH's build: binned SAH, iterative, in Numba (see the package docstring)."""

from typing import NamedTuple

import numpy as np
from numba import njit

from ..._numba.signatures import read_only
from ...errors import LuxelError


BINS = 16          # SAH bins per split (build_bvh's default)
LEAF_SIZE = 4      # the most triangles SAH may leave in a leaf (build_bvh's default)
C_TRAV = 1.0       # cost of visiting an interior node, in triangle tests (default)
MIN_LEAF = 2       # never split a node with this many triangles or fewer
MAX_DEPTH = 60     # a leaf is at most this many levels below the root (< traverse.STACK_SIZE)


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
    # Read-only either way (_numba/signatures.py): a scene with analytic spheres passes a
    # writable copy of the remaining faces, one without the DrawList's read-only faces.
    positions, faces = read_only(positions, faces)
    lo, hi, first, count, order, n = _build(positions, faces, int(leaf_size), int(bins),
                                            float(c_trav))
    tri = _gather_triangles(positions, faces, order)
    return BVH(lo[:n].copy(), hi[:n].copy(), first[:n].copy(), count[:n].copy(), order, tri)
