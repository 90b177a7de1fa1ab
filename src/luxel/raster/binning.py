"""Triangle setup and binning, the rasterizer's first two steps (rasterize.py has the
third and the grid they share): which triangles draw, their pixel boxes, and each screen
tile's list of them in submission order.

The triangles are cut into RANGES consecutive ranges, set up and listed in parallel
(schedule.run_parts); a tile lists range 0's triangles first, then range 1's, so the
order is kept without a sort.
"""

import numpy as np
from numba import njit

from .._numba.prefetch import AHEAD, prefetch_corners
from .._numba.schedule import run_parts
from .rasterize import AS_IS, SKIP, SUBPIXEL, SWAPPED, TILE_HEIGHT, TILE_SHIFT

RANGES = 16  # consecutive ranges of triangles, set up and binned in parallel


@njit(cache=True, inline="always")
def range_size(n):
    """How many of n triangles each of the RANGES ranges holds (the last ones fewer)."""
    return max(1, (n + RANGES - 1) // RANGES)


def setup_triangles(fixed, tris, skip, width, height, cull, order, box, drawn, n_drawn,
                    tiles_x, tile_count, reach=0, bottom=0, top=-1, shift=TILE_SHIFT):
    """Orientation and scissored pixel box of every triangle, the list of those drawn, and
    how many of them each screen tile gets (binning's first half, while the box is at hand).

    fixed: int32 (N, 2) snapped window x, y in 1/SUBPIXEL pixels (edge products are
    formed in int64); tris: int32 (T, 3);
    skip: bool (T,) triangles handled elsewhere (clipped) or not at all.
    Writes order int8 (T,) SKIP | AS_IS | SWAPPED and, where it is not SKIP, box int32
    (T, 4) x0, y0, x1, y1 inclusive, in pixels with y up; and, range by range (range r
    is triangles r·size ... (r + 1)·size − 1, size = range_size(T)), the triangles that
    draw, in order: drawn[r·size : r·size + n_drawn[r]] (drawn int32 (T,), n_drawn (RANGES,));
    and tile_count int64 (RANGES, tiles), zero on entry: range r's drawn triangles whose box
    touches tile k = ty * tiles_x + tx. reach: how far (1/SUBPIXEL pixel) the pixel's
    samples lie from its centre at most along x or y (0 for one sample, at the centre);
    shift: log2 of the tile width in pixels (tile_shift).

    bottom, top: the band of pixel rows [bottom, top) (y up; top −1: the height) being
    drawn. order and box are the whole frame's (so they do not depend on the band); only
    triangles whose box reaches the band are listed, in tiles counted from its bottom row.
    The ranges are set up in parallel (run_parts).
    """
    run_parts(_setup_ranges, RANGES, fixed, tris, skip, width, height, cull, order, box, drawn,
              n_drawn, tiles_x, tile_count, reach, bottom, height if top < 0 else top, shift)


@njit(cache=True, nogil=True)
def _setup_ranges(first, end_range, fixed, tris, skip, width, height, cull, order, box, drawn,
                  n_drawn, tiles_x, tile_count, reach, bottom, top, shift):
    """setup_triangles for the ranges first ... end_range − 1."""
    lo, hi = SUBPIXEL // 2 - reach, SUBPIXEL // 2 + reach  # the samples' extent in a pixel
    n = tris.shape[0]
    size = range_size(n)
    for r in range(first, end_range):
        k = r * size
        end = min(n, (r + 1) * size)
        for t in range(r * size, end):
            if t + AHEAD < end:
                prefetch_corners(fixed, tris, t + AHEAD)
            order[t] = SKIP
            if skip[t]:
                continue
            a, b, c = tris[t, 0], tris[t, 1], tris[t, 2]
            ax, ay = np.int64(fixed[a, 0]), np.int64(fixed[a, 1])
            bx, by = np.int64(fixed[b, 0]), np.int64(fixed[b, 1])
            cx, cy = np.int64(fixed[c, 0]), np.int64(fixed[c, 1])
            area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
            if area == 0:
                continue  # zero-area triangles draw nothing
            if area < 0 and cull:
                continue
            # Pixel x is covered only if a sample x*S + [lo, hi] lies in [min, max] (one
            # sample: its centre x*S + S/2).
            x0 = max(0, -((hi - min(ax, bx, cx)) // SUBPIXEL))  # ceil((min - hi) / S)
            x1 = min(width - 1, (max(ax, bx, cx) - lo) // SUBPIXEL)
            y0 = max(0, -((hi - min(ay, by, cy)) // SUBPIXEL))
            y1 = min(height - 1, (max(ay, by, cy) - lo) // SUBPIXEL)
            if x0 > x1 or y0 > y1:
                continue
            order[t] = AS_IS if area > 0 else SWAPPED
            box[t, 0], box[t, 1], box[t, 2], box[t, 3] = x0, y0, x1, y1
            if y0 >= top or y1 < bottom:
                continue  # drawn, but in another band
            drawn[k] = t
            k += 1
            for ty in range((max(y0, bottom) - bottom) // TILE_HEIGHT,
                            (min(y1, top - 1) - bottom) // TILE_HEIGHT + 1):
                for tx in range(x0 >> shift, (x1 >> shift) + 1):
                    tile_count[r, ty * tiles_x + tx] += 1
        n_drawn[r] = k - r * size


def bin_triangles(drawn, n_drawn, tile_count, box, tiles_x, bottom=0, top=1 << 30,
                  shift=TILE_SHIFT):
    """List each drawn triangle in every tile its box overlaps, keeping submission order.

    drawn, n_drawn, tile_count: setup_triangles' lists of drawn triangles and their count
    per tile, range by range. Returns (start int64 (tiles + 1,), items int32): tile k's
    triangles are items[start[k]:start[k + 1]]; tile k = ty * tiles_x + tx. Each tile
    holds range 0's triangles, then range 1's, ..., so the order is still submission
    order, and the ranges are listed in parallel. bottom, top: the band of rows [bottom,
    top) (y up) the tiles cover (setup_triangles); shift: log2 of the tile width in pixels.
    """
    start, fill, items = _bin_starts(tile_count)
    run_parts(_bin_ranges, RANGES, drawn, n_drawn, box, tiles_x, bottom, top, shift, fill, items)
    return start, items


@njit(cache=True)
def _bin_starts(tile_count):
    """Where each tile's list starts in items, and where in it each range writes first."""
    n_tiles = tile_count.shape[1]
    start = np.empty(n_tiles + 1, np.int64)
    fill = np.empty((RANGES, n_tiles), np.int64)  # where range r writes next in tile k
    total = 0
    for k in range(n_tiles):
        start[k] = total
        for r in range(RANGES):
            fill[r, k] = total
            total += tile_count[r, k]
    start[n_tiles] = total
    return start, fill, np.empty(total, np.int32)


@njit(cache=True, nogil=True)
def _bin_ranges(first, end_range, drawn, n_drawn, box, tiles_x, bottom, top, shift, fill, items):
    """bin_triangles' lists for the ranges first ... end_range − 1."""
    size = range_size(drawn.shape[0])
    for r in range(first, end_range):
        for m in range(r * size, r * size + n_drawn[r]):
            t = drawn[m]
            for ty in range((max(box[t, 1], bottom) - bottom) // TILE_HEIGHT,
                            (min(box[t, 3], top - 1) - bottom) // TILE_HEIGHT + 1):
                for tx in range(box[t, 0] >> shift, (box[t, 2] >> shift) + 1):
                    items[fill[r, ty * tiles_x + tx]] = t
                    fill[r, ty * tiles_x + tx] += 1
