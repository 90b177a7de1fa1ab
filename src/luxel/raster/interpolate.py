"""Perspective-correct interpolation (SPEC §4): what a fragment (a pixel and the face it
sees) knows of its face. The rasterizer keeps only the face; its barycentrics are
recovered here from the face's clip coordinates and the pixel centre, and with them every
attribute: positions and normals (``interpolate``), texture coordinates and their
screen-space derivatives for trilinear filtering (``texture_at``).

Why not the screen-space barycentrics: the divide by w bends lines of constant parameter,
so an attribute interpolates correctly as (Σ λi ai / wi) / (Σ λi / wi); solving in clip
space (``perspective_barycentrics``) gives those weights directly.
"""

import numpy as np
from numba import njit

from .._numba.prefetch import AHEAD, prefetch, prefetch_corners
from ..scene.scene import VERTEX_UV
from ..shading.illumination import MAT_FILTER, MAT_TEXTURE, MAT_WRAP_S, MAT_WRAP_T, material_uv
from ..shading.textures import FILTER_TRILINEAR, sample


@njit(cache=True, inline="always")  # per fragment: no call, no reference counts
def interpolate(values, faces, f, b0, b1, b2, first):
    """Σ bk · values[corner k of face f, first:first + 3]."""
    i, j, k = faces[f, 0], faces[f, 1], faces[f, 2]
    return (b0 * values[i, first] + b1 * values[j, first] + b2 * values[k, first],
            b0 * values[i, first + 1] + b1 * values[j, first + 1] + b2 * values[k, first + 1],
            b0 * values[i, first + 2] + b1 * values[j, first + 2] + b2 * values[k, first + 2])


@njit(cache=True, inline="always")  # per fragment: no call, no reference counts
def face_adjugate(clip, faces, f):
    """adj(M), row-major (9 values), of M = face f's clip-space (x, y, w) columns.

    A point of the face with barycentrics b has clip coordinates M b, and it is seen at
    NDC (px, py) exactly when M b ∝ (px, py, 1); so b ∝ M⁻¹ (px, py, 1) ∝ adj(M) (px, py, 1)
    (the determinant cancels when b is normalised). See perspective_barycentrics.
    """
    i, j, k = faces[f, 0], faces[f, 1], faces[f, 2]
    a, b, c = clip[i, 0], clip[j, 0], clip[k, 0]
    d, e, g = clip[i, 1], clip[j, 1], clip[k, 1]
    p, q, r = clip[i, 3], clip[j, 3], clip[k, 3]
    return (e * r - g * q, c * q - b * r, b * g - c * e,
            g * p - d * r, a * r - c * p, c * d - a * g,
            d * q - e * p, b * p - a * q, a * e - b * d)


@njit(cache=True)
def perspective_barycentrics(adj, px, py):
    """The face's own barycentrics (b0, b1, b2) at NDC point (px, py), and s = Σ adj·(px, py, 1).

    Perspective-correct interpolation: screen-space barycentrics (areas in the window)
    are not the surface's, because the divide by w bends lines of constant parameter;
    an attribute interpolates correctly as (Σ λi ai / wi) / (Σ λi / wi). Solving
    M b ∝ (px, py, 1) in clip space (homogeneous rasterization) gives the same b
    directly, and stays valid for faces that cross the camera plane (clipped faces).
    A pixel centre that the snapped edges cover just outside the exact face (an edge
    pixel, a sliver) extrapolates, as OpenGL's plane equations do; a face seen exactly
    edge-on (s = 0) gets its centroid.
    """
    s0 = adj[0] * px + adj[1] * py + adj[2]
    s1 = adj[3] * px + adj[4] * py + adj[5]
    s2 = adj[6] * px + adj[7] * py + adj[8]
    s = s0 + s1 + s2
    if s == 0.0:
        return 1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, s
    return s0 / s, s1 / s, s2 / s, s


@njit(cache=True, inline="always")  # per fragment: its 13 arguments cost more than a call
def texture_at(f, b0, b1, b2, adj, s, faces, vertices, material, texels, table, n_levels, screen):
    """The texel colour (r, g, b, a) seen in face f at the pixel whose perspective
    barycentrics are b (and s, adj from perspective_barycentrics).

    For trilinear filtering, the screen-space derivatives of (u, v) are analytic: with
    b = c / Σc and c = adj(M) (px, py, 1), ∂b/∂px = (adj[:, 0] − b Σ adj[:, 0]) / Σc, and
    likewise for py; d(px)/dx = 2 / W.
    """
    i, j, k = faces[f, 0], faces[f, 1], faces[f, 2]
    u0, v0 = material_uv(material, vertices[i, VERTEX_UV], vertices[i, VERTEX_UV + 1])
    u1, v1 = material_uv(material, vertices[j, VERTEX_UV], vertices[j, VERTEX_UV + 1])
    u2, v2 = material_uv(material, vertices[k, VERTEX_UV], vertices[k, VERTEX_UV + 1])
    u = b0 * u0 + b1 * u1 + b2 * u2
    v = b0 * v0 + b1 * v1 + b2 * v2
    filt = int(material[MAT_FILTER])
    dudx = dvdx = dudy = dvdy = 0.0
    if filt == FILTER_TRILINEAR and s != 0.0:
        sx = adj[0] + adj[3] + adj[6]
        sy = adj[1] + adj[4] + adj[7]
        kx = 2.0 / (screen[0] * s)
        ky = 2.0 / (screen[1] * s)
        d0x, d1x, d2x = (adj[0] - b0 * sx) * kx, (adj[3] - b1 * sx) * kx, (adj[6] - b2 * sx) * kx
        d0y, d1y, d2y = (adj[1] - b0 * sy) * ky, (adj[4] - b1 * sy) * ky, (adj[7] - b2 * sy) * ky
        dudx, dvdx = d0x * u0 + d1x * u1 + d2x * u2, d0x * v0 + d1x * v1 + d2x * v2
        dudy, dvdy = d0y * u0 + d1y * u1 + d2y * u2, d0y * v0 + d1y * v1 + d2y * v2
    return sample(texels, table, n_levels, int(material[MAT_TEXTURE]), filt,
                  int(material[MAT_WRAP_S]), int(material[MAT_WRAP_T]), u, v,
                  dudx, dvdx, dudy, dvdy)


@njit(cache=True)
def pixel_ndc(width, height):
    """NDC x of each pixel column's centre and y of each row's (row 0 at the top): float64
    (width,), (height,) — looked up per fragment rather than divided out again."""
    ndc_x, ndc_y = np.empty(width), np.empty(height)
    for c in range(width):
        ndc_x[c] = 2.0 * (c + 0.5) / width - 1.0
    for r in range(height):
        ndc_y[r] = 2.0 * (height - r - 0.5) / height - 1.0
    return ndc_x, ndc_y


@njit(cache=True)
def barycentrics(frag_face, row, column, ndc_x, ndc_y, faces, clip, bary):
    """bary float64 (3, n): the perspective barycentrics (perspective_barycentrics) of each
    fragment, face frag_face int32 (n,) at pixel row, column int32 (n,), whose centre is
    at NDC (ndc_x[column], ndc_y[row]) (pixel_ndc); clip (V, 4) the clip coordinates."""
    n = frag_face.shape[0]
    face = -1
    adj = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for k in range(n):
        if k + 2 * AHEAD < n:  # the face's row, which the corner prefetch below reads
            prefetch(faces, frag_face[k + 2 * AHEAD])
        if k + AHEAD < n:
            prefetch_corners(clip, faces, frag_face[k + AHEAD])
        if frag_face[k] != face:  # a run of a row's fragments on one face shares it
            face = frag_face[k]
            adj = face_adjugate(clip, faces, face)
        bary[0, k], bary[1, k], bary[2, k], _ = perspective_barycentrics(
            adj, ndc_x[column[k]], ndc_y[row[k]])
