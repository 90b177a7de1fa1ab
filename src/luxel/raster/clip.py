"""Homogeneous clipping (SPEC §1): triangles are cut in clip space, before the divide by w.

Against the near and far planes (−w ≤ z ≤ w), as OpenGL does, so a triangle that
crosses the camera plane is cut where it crosses instead of wrapping through
infinity; and against a guard band (|x|, |y| ≤ g·w, g ≥ 1) so window coordinates stay
small enough for exact integer edge tests. Triangles inside the guard band but partly
off-screen are not cut: the rasterizer's scissor to the viewport drops their outside
pixels, which keeps coverage identical to an unclipped draw.

A new vertex's clip coordinates are interpolated linearly along the cut edge, and so
are its barycentric coordinates with respect to the original triangle; shading reads
the original triangle's attributes through those, so clipping needs no attributes.
"""

import numpy as np
from numba import njit

INSIDE = 0
CLIPPED = 1   # crosses a plane: cut by clip_triangles
OUTSIDE = 2   # wholly outside one plane: drawn by nobody

_N_PLANES = 6
_MAX_POLY = 3 + _N_PLANES  # each plane can add at most one vertex to a convex polygon


@njit(cache=True, inline="always")
def _plane_distance(x, y, z, w, plane, guard):
    """Signed distance-like value, >= 0 inside: near, far, then the four guard-band planes."""
    if plane == 0:
        return z + w
    if plane == 1:
        return w - z
    if plane == 2:
        return guard * w + x
    if plane == 3:
        return guard * w - x
    if plane == 4:
        return guard * w + y
    return guard * w - y


@njit(cache=True, inline="always")
def outcode(x, y, z, w, guard):
    """Bit p set when clip point (x, y, z, w) is outside plane p (near, far, then the guard
    band). Computed once per vertex (raster.pipeline's vertex stage), shared by its faces."""
    code = 0
    for p in range(_N_PLANES):
        if _plane_distance(x, y, z, w, p, guard) < 0.0:
            code |= 1 << p
    return code


@njit(cache=True)  # serial: a few ns per face, where a parallel kernel costs its compile
def classify_triangles(codes, faces):
    """INSIDE / CLIPPED / OUTSIDE per face from its corners' outcodes (V,) → int8 (F,):
    outside when all three corners are outside one same plane, clipped when any corner is
    outside some plane."""
    n = faces.shape[0]
    status = np.empty(n, np.int8)
    for f in range(n):
        a, b, c = codes[faces[f, 0]], codes[faces[f, 1]], codes[faces[f, 2]]
        if a & b & c:
            status[f] = OUTSIDE
        elif a | b | c:
            status[f] = CLIPPED
        else:
            status[f] = INSIDE
    return status


@njit(cache=True)
def _clip_polygon(poly, count, scratch, plane, guard):
    """Sutherland–Hodgman: cut the convex polygon poly[:count] (rows: x, y, z, w, b0, b1, b2)
    by one plane into scratch; returns the new count."""
    out = 0
    for i in range(count):
        a = poly[i]
        b = poly[(i + 1) % count]
        da = _plane_distance(a[0], a[1], a[2], a[3], plane, guard)
        db = _plane_distance(b[0], b[1], b[2], b[3], plane, guard)
        if da >= 0.0:
            for c in range(7):   # (element loops: an array slice assignment costs Numba
                scratch[out, c] = a[c]   # seconds of compiling its shape-error message)
            out += 1
        if (da >= 0.0) != (db >= 0.0):
            t = da / (da - db)
            for c in range(7):
                scratch[out, c] = a[c] + t * (b[c] - a[c])
            out += 1
    return out


@njit(cache=True)
def clip_triangles(clip, faces, status, guard):
    """Cut every CLIPPED face into a fan of triangles inside all planes.

    Returns (vertices float64 (K, 4) clip coordinates, corner_bary float64 (K, 3)
    barycentrics of each new vertex in its source face, triangles int32 (C, 3) into
    vertices, source int32 (C,) the face each came from).
    """
    todo = np.nonzero(status == CLIPPED)[0]
    max_out = todo.shape[0] * _MAX_POLY
    vertices = np.empty((max_out, 4))
    corner_bary = np.empty((max_out, 3))
    triangles = np.empty((todo.shape[0] * (_MAX_POLY - 2), 3), np.int32)
    source = np.empty(todo.shape[0] * (_MAX_POLY - 2), np.int32)
    poly = np.zeros((_MAX_POLY, 7))
    scratch = np.zeros((_MAX_POLY, 7))
    nv = 0
    nt = 0
    for f in todo:
        for k in range(3):
            for c in range(4):
                poly[k, c] = clip[faces[f, k], c]
            poly[k, 4:] = 0.0
            poly[k, 4 + k] = 1.0
        count = np.int64(3)  # (a plain 3 would compile _clip_polygon once more, for Literal[int](3))
        for plane in range(_N_PLANES):
            count = _clip_polygon(poly, count, scratch, plane, guard)
            poly, scratch = scratch, poly
            if count == 0:
                break
        if count < 3:
            continue
        for k in range(count):
            for c in range(4):
                vertices[nv + k, c] = poly[k, c]
            for c in range(3):
                corner_bary[nv + k, c] = poly[k, 4 + c]
        for k in range(1, count - 1):
            triangles[nt, 0] = nv
            triangles[nt, 1] = nv + k
            triangles[nt, 2] = nv + k + 1
            source[nt] = f
            nt += 1
        nv += count
    return vertices[:nv], corner_bary[:nv], triangles[:nt], source[:nt]
