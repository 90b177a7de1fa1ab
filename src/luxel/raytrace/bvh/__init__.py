"""A bounding volume hierarchy over a triangle mesh: binned-SAH build, closest and any hit,
and the 4-wide BVH the ray tracer traverses.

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

    build_wide(bvh) -> WideBVH                                              # Python
    closest_hit_wide(bounds, child, size, split, lo, hi, first, count, order, tri,
                     o, d, tmin, tmax, stack, stack_t) -> (t, face, b1, b2)
    any_hit_wide(bounds, child, size, split, lo, hi, first, count, tri,
                 o, d, tmin, tmax, stack, stack_t) -> bool

``BVH`` is a NamedTuple whose fields are exactly those first six arguments, in that
order (``WideBVH``'s are bounds, child, size, split): from Python ``closest_hit(*bvh, o, d, tmin, tmax)`` works; in jitted code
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
stack entries (3 MAX_DEPTH + 4: the BVH4's traversal pops one entry per node and pushes
at most four).

The BVH4 (wide.py). ``build_wide`` collapses the binary tree: wide node 0 opens the root,
and each wide node opens its binary node's children, the one with the largest box
surface first, until it has ``WIDTH`` (4) children or only leaves; every interior child
becomes a wide node in turn (breadth first, so siblings are adjacent). M wide nodes:

- ``bounds`` float32 (M, 6, 4): ``bounds[m, :, k]`` is child k's box, lo x, y, z then
  hi x, y, z, each float32 rounded outwards from the binary node's float64 box (so it
  contains its triangles); a lane past the node's children is +inf everywhere (no ray
  meets it);
- ``child`` int32 (M, 4): an interior child's wide node, or a leaf's first BVH slot;
- ``size``  int32 (M, 4): 0 for an interior child (or an empty lane), a leaf's triangle
  count;
- ``split`` int32 (N,): for each binary interior node, the first BVH slot of its right
  child (ties, below).

Leaves and slots are the binary tree's, and the triangles are read from ``BVH.tri``, so
the BVH4 queries take the binary arrays too. ``closest_hit_wide`` and ``any_hit_wide``
answer exactly what ``closest_hit_stack`` and ``any_hit_stack`` answer, ties included:
the four child boxes of a node are slab-tested at once (vector code, `wide._lane_entries`),
the children met are pushed farthest first, and when two triangles are hit at the same
t the one the binary traversal reaches first is kept (`wide._precedes`). Both test the
root's box (``lo[0], hi[0]``) first; stack and stack_t are scratch (STACK_SIZE,).

Build: binned SAH (`BINS` bins along the longest axis of the node's triangle-box
centroids; cost C_TRAV + (A_L N_L + A_R N_R) / A against N for a leaf, in units of
one triangle test), iterative with an explicit stack, entirely in Numba. A node
becomes a leaf when it has at most ``2`` triangles, or at most ``leaf_size`` and SAH
says a leaf is cheaper. Where every centroid coincides, or the depth budget is
running out, the node is split at its object median instead, which keeps the depth
within MAX_DEPTH for any input.
"""

from .build import BINS, BVH, C_TRAV, LEAF_SIZE, MAX_DEPTH, build_bvh
from .traverse import (STACK_SIZE, any_hit, any_hit_bvh, any_hit_stack, closest_hit,
                       closest_hit_bvh, closest_hit_rays, closest_hit_stack)
from .wide import WIDTH, WideBVH, any_hit_wide, build_wide, closest_hit_wide

__all__ = ["BVH", "build_bvh", "closest_hit", "any_hit", "closest_hit_stack", "any_hit_stack",
           "closest_hit_bvh", "any_hit_bvh", "closest_hit_rays",
           "WideBVH", "build_wide", "closest_hit_wide", "any_hit_wide",
           "BINS", "LEAF_SIZE", "C_TRAV", "MAX_DEPTH", "STACK_SIZE", "WIDTH"]
