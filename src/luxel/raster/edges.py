"""Wireframe: each drawn triangle's edges as 1-pixel lines over the image (``edges=True``,
``shading="wireframe"``), depth-tested against the surface with a small offset.

A line is stepped one pixel at a time along its longer axis (a DDA) from the edge's
unsnapped window corners, z interpolated linearly in window space (z_w is affine along a
line on the screen); a pixel takes the edge colour when the line's z is at most the
depth buffer's plus the triangle's depth change over 1.5 pixels (as glPolygonOffset
with factor 1.5), so a visible triangle's own edges pass and edges behind other surfaces
do not. An edge shared by two triangles is stepped from the same end by both, so it
lights the same pixels once over.
"""

import numpy as np
from numba import njit

from .rasterize import SKIP, SWAPPED

OFFSET_PIXELS = 1.5  # the depth offset: the triangle's depth slope over this many pixels


@njit(cache=True, inline="always")
def _line(color, depth, xa, ya, za, xb, yb, zb, offset, rgb, top):
    """Step from (xa, ya) to (xb, yb) (window, y up) and colour the pixels it passes whose
    depth (H, W) is at least the line's z − offset; the buffers hold pixel rows
    [top − H, top) (y up) of the frame."""
    H, W = depth.shape
    bottom = top - H
    if xb < xa or (xb == xa and yb < ya):  # one direction for both triangles of a shared edge
        xa, ya, za, xb, yb, zb = xb, yb, zb, xa, ya, za
    # The guard band keeps corners within ±2^15 pixels, so the loop is bounded.
    steps = int(np.ceil(max(abs(xb - xa), abs(yb - ya))))
    if steps == 0:
        steps = 1
    dx, dy, dz = (xb - xa) / steps, (yb - ya) / steps, (zb - za) / steps
    for s in range(steps + 1):
        x, y = xa + dx * s, ya + dy * s
        if x < 0.0 or y < bottom or x >= W or y >= top:
            continue
        i, row = int(x), top - 1 - int(y)
        if za + dz * s <= depth[row, i] + offset:
            color[row, i, 0], color[row, i, 1], color[row, i, 2] = rgb


@njit(cache=True, nogil=True)
def draw_edges(first, end, color, depth, window, triangles, order, rgb, top):
    """Colour the edges of every triangle that was drawn (order != SKIP) into color, float32
    (H, W, 3), depth-tested against depth float32 (H, W); window (N, 4) the corners'
    window coordinates, triangles int32 (T, 3). Threads may write one pixel at once, always
    with the same colour. top: the buffers hold the band of pixel rows [top − H, top)
    (y up) of a taller frame (−1: the frame itself). A call draws triangles first ...
    end − 1 (schedule.run_parts runs the parts at once)."""
    top = depth.shape[0] if top < 0 else top
    for t in range(first, end):
        if order[t] == SKIP:
            continue
        a, b, c = triangles[t, 0], triangles[t, 1], triangles[t, 2]
        if order[t] == SWAPPED:
            b, c = c, b
        x0, y0, z0 = window[a, 0], window[a, 1], window[a, 2]
        x1, y1, z1 = window[b, 0], window[b, 1], window[b, 2]
        x2, y2, z2 = window[c, 0], window[c, 1], window[c, 2]
        # The plane z = z0 + gx (x − x0) + gy (y − y0): its steepest change per pixel.
        area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0)
        offset = 1e-6
        if area != 0.0:
            gx = ((z1 - z0) * (y2 - y0) - (z2 - z0) * (y1 - y0)) / area
            gy = ((z2 - z0) * (x1 - x0) - (z1 - z0) * (x2 - x0)) / area
            offset += OFFSET_PIXELS * max(abs(gx), abs(gy))
        _line(color, depth, x0, y0, z0, x1, y1, z1, offset, rgb, top)
        _line(color, depth, x1, y1, z1, x2, y2, z2, offset, rgb, top)
        _line(color, depth, x2, y2, z2, x0, y0, z0, offset, rgb, top)
