"""Shading modes over the fragment buffer (SPEC §4), all calling shading.illumination.

A fragment is (face, barycentrics b0, b1, b2 in that face). Each mode is a small
function of one fragment:

- flat:    the model once per face, at its centroid with its face normal;
- gouraud: the model at each vertex with the vertex normal, clamped to [0, 1],
           interpolated with the (perspective-correct) barycentrics;
- phong:   position and normal interpolated, the normal renormalised, the model at
           every pixel.

Per-face and per-vertex colours are computed only for faces that won a pixel, so
every mode shades at most what is visible.
"""

import numpy as np
from numba import njit, prange

from ..shading.illumination import illuminate
from ..shading.vec import cross, normalize, sub

FLAT = 0
GOURAUD = 1
PHONG = 2
SHADING_MODES = {"flat": FLAT, "gouraud": GOURAUD, "phong": PHONG}


@njit(cache=True, inline="always")
def _row3(a, i):
    return (a[i, 0], a[i, 1], a[i, 2])


@njit(cache=True)
def view_vector(camera, P):
    """V, unit, from P towards the viewer; camera = (eye (3), forward (3), orthographic)."""
    if camera[6] != 0.0:
        return (-camera[3], -camera[4], -camera[5])
    return normalize((camera[0] - P[0], camera[1] - P[1], camera[2] - P[2]))


@njit(cache=True)
def _clamp01(c):
    return (min(max(c[0], 0.0), 1.0), min(max(c[1], 0.0), 1.0), min(max(c[2], 0.0), 1.0))


@njit(cache=True, parallel=True)
def mark_visible(face, n_faces):
    """bool (F,): the faces that own at least one pixel of face (H, W)."""
    seen = np.zeros(n_faces, np.bool_)
    for r in prange(face.shape[0]):
        for c in range(face.shape[1]):
            f = face[r, c]
            if f >= 0:
                seen[f] = True
    return seen


@njit(cache=True, parallel=True)
def flat_colours(visible, faces, positions, face_material, materials, lights, ambient, camera,
                 specular_model):
    """float64 (F, 3): eq. (26) at each visible face's centroid with its face normal, clamped."""
    out = np.zeros((faces.shape[0], 3))
    for f in prange(faces.shape[0]):
        if not visible[f]:
            continue
        a = _row3(positions, faces[f, 0])
        b = _row3(positions, faces[f, 1])
        c = _row3(positions, faces[f, 2])
        P = ((a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0, (a[2] + b[2] + c[2]) / 3.0)
        N = normalize(cross(sub(b, a), sub(c, a)))
        col = _clamp01(illuminate(P, N, view_vector(camera, P), materials[face_material[f]],
                                  lights, ambient, specular_model))
        out[f, 0], out[f, 1], out[f, 2] = col
    return out


@njit(cache=True)
def _vertex_materials(visible, faces, face_material, n_vertices):
    """int32 (V,): the material of each vertex of a visible face, −1 elsewhere."""
    vm = np.full(n_vertices, -1, np.int32)
    for f in range(faces.shape[0]):
        if visible[f]:
            for k in range(3):
                vm[faces[f, k]] = face_material[f]
    return vm


@njit(cache=True, parallel=True)
def gouraud_colours(visible, faces, positions, normals, face_material, materials, lights, ambient,
                    camera, specular_model):
    """float64 (V, 3): eq. (26) at each vertex of a visible face with its vertex normal, clamped."""
    vm = _vertex_materials(visible, faces, face_material, positions.shape[0])
    out = np.zeros((positions.shape[0], 3))
    for v in prange(positions.shape[0]):
        if vm[v] < 0:
            continue
        P = _row3(positions, v)
        col = _clamp01(illuminate(P, _row3(normals, v), view_vector(camera, P), materials[vm[v]],
                                  lights, ambient, specular_model))
        out[v, 0], out[v, 1], out[v, 2] = col
    return out


@njit(cache=True)
def _interpolate(values, faces, f, b0, b1, b2):
    """Σ bk · values[corner k of face f] for a (V, 3) array."""
    i, j, k = faces[f, 0], faces[f, 1], faces[f, 2]
    return (b0 * values[i, 0] + b1 * values[j, 0] + b2 * values[k, 0],
            b0 * values[i, 1] + b1 * values[j, 1] + b2 * values[k, 1],
            b0 * values[i, 2] + b1 * values[j, 2] + b2 * values[k, 2])


@njit(cache=True)
def shade_phong(f, b0, b1, b2, faces, positions, normals, face_material, materials, lights, ambient,
                camera, specular_model):
    """eq. (26) at one pixel, with the interpolated, renormalised normal."""
    P = _interpolate(positions, faces, f, b0, b1, b2)
    N = normalize(_interpolate(normals, faces, f, b0, b1, b2))
    return illuminate(P, N, view_vector(camera, P), materials[face_material[f]], lights, ambient,
                      specular_model)


@njit(cache=True, parallel=True)
def shade_fragments(mode, face, bary, faces, positions, normals, face_material, materials, lights,
                    ambient, camera, specular_model, face_colour, vertex_colour, background):
    """float32 (H, W, 3) colours in [0, 1] of the fragment buffer, in shading ``mode``."""
    H, W = face.shape
    color = np.empty((H, W, 3), np.float32)
    for r in prange(H):
        for c in range(W):
            f = face[r, c]
            if f < 0:
                col = (background[0], background[1], background[2])
            elif mode == FLAT:
                col = (face_colour[f, 0], face_colour[f, 1], face_colour[f, 2])
            elif mode == GOURAUD:
                col = _interpolate(vertex_colour, faces, f, bary[r, c, 0], bary[r, c, 1], bary[r, c, 2])
            else:
                col = shade_phong(f, bary[r, c, 0], bary[r, c, 1], bary[r, c, 2], faces, positions,
                                  normals, face_material, materials, lights, ambient, camera,
                                  specular_model)
            col = _clamp01(col)
            color[r, c, 0], color[r, c, 1], color[r, c, 2] = col
    return color
