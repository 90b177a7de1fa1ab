"""Analytic shapes other than spheres, traced exactly: infinite planes and boxes.

Each is one float64 row of a (K, SHAPE_SIZE) table (`pack_plane`, `pack_box`), so one
loop over the table finds the nearest one (hits.nearest_hit) whatever the mix:

- an infinite plane n . x = offset (the primitive ``infinite_plane`` under its node's
  transform): normal, offset, the planar (u, v) frame (origin and the dual axes U*, V*:
  u = U* . (P - origin)), and, when its material's texture is a checker, the checker
  itself (squares and both colours) so that it is evaluated as the exact pattern;
- a box (the primitive ``cube`` under any affine transform): the cube [-1, 1]³ in its
  own coordinates, the world → local and local → world affine maps (3 x 4 each). Its
  faces are numbered 2 axis + (0 for +, 1 for -), with the cube primitive's (u, v).

A hit is (t, face); the face says which side of a box was hit (0 for a plane).
"""

import math

import numpy as np
from numba import njit

from ..shading.textures import wrap
from ..shading.vec import normalize

PLANE = 0
BOX = 1

SHAPE_TYPE = 0      # PLANE or BOX
SHAPE_MATERIAL = 1  # index into the materials
SHAPE_ID = 26       # the face id its first triangle reports (Frame.face_id; see shape_face_id)
# plane
PLANE_NORMAL = 2    # unit normal (3)
PLANE_OFFSET = 5    # n . x = offset
PLANE_ORIGIN = 6    # where (u, v) = (0, 0) (3)
PLANE_U = 9         # U*: u = U* . (P - origin) (3)
PLANE_V = 12        # V* (3)
PLANE_SQUARES = 15  # squares of a checker texture (0: sample the texture as any other)
PLANE_COLOURS = 16  # the checker's two RGBA colours (8)
# box
BOX_TO_LOCAL = 2    # world → local, 3 x 4 row-major (12)
BOX_TO_WORLD = 14   # local → world, 3 x 4 row-major (12)
SHAPE_SIZE = 27

# The cube primitive's faces (geometry.primitives.cube): the u and v axes of face
# 2 axis + k (normal +axis for k = 0, -axis for k = 1), as (u axis, u sign, v axis, v sign).
_FACE_UV = np.array([[2, -1, 1, 1], [2, 1, 1, 1],      # +x, -x
                     [0, 1, 2, -1], [0, 1, 2, 1],      # +y, -y
                     [0, 1, 1, 1], [0, -1, 1, 1]],     # +z, -z
                    np.int64)


def pack_plane(material, face_id, normal, offset, origin, u_axis, v_axis, checker=None):
    """The row of a plane: its world normal and offset, and its (u, v) frame (origin and
    the world vectors that u and v run along, which need not be unit or orthogonal).
    checker: None, or (squares, colour0 RGBA, colour1 RGBA)."""
    row = np.zeros(SHAPE_SIZE)
    row[SHAPE_TYPE], row[SHAPE_MATERIAL], row[SHAPE_ID] = PLANE, material, face_id
    row[PLANE_NORMAL:PLANE_NORMAL + 3] = normal
    row[PLANE_OFFSET] = offset
    row[PLANE_ORIGIN:PLANE_ORIGIN + 3] = origin
    # The dual basis of (U, V) in their plane: U* . U = 1, U* . V = 0, and so on.
    U, V = np.asarray(u_axis, float), np.asarray(v_axis, float)
    uu, uv, vv = U @ U, U @ V, V @ V
    det = uu * vv - uv * uv
    row[PLANE_U:PLANE_U + 3] = (vv * U - uv * V) / det
    row[PLANE_V:PLANE_V + 3] = (uu * V - uv * U) / det
    if checker is not None:
        row[PLANE_SQUARES] = checker[0]
        row[PLANE_COLOURS:PLANE_COLOURS + 4] = checker[1]
        row[PLANE_COLOURS + 4:PLANE_COLOURS + 8] = checker[2]
    return row


def pack_box(material, face_id, to_world):
    """The row of a box: to_world (4, 4) the affine map from the cube [-1, 1]³ to the world."""
    row = np.zeros(SHAPE_SIZE)
    row[SHAPE_TYPE], row[SHAPE_MATERIAL], row[SHAPE_ID] = BOX, material, face_id
    row[BOX_TO_WORLD:BOX_TO_WORLD + 12] = to_world[:3].ravel()
    row[BOX_TO_LOCAL:BOX_TO_LOCAL + 12] = np.linalg.inv(to_world)[:3].ravel()
    return row


@njit(cache=True, inline="always")
def _affine(row, at, p, w):
    """The 3 x 4 map stored at row[at:at + 12] applied to (p, w): w = 1 a point, 0 a vector."""
    return (row[at] * p[0] + row[at + 1] * p[1] + row[at + 2] * p[2] + w * row[at + 3],
            row[at + 4] * p[0] + row[at + 5] * p[1] + row[at + 6] * p[2] + w * row[at + 7],
            row[at + 8] * p[0] + row[at + 9] * p[1] + row[at + 10] * p[2] + w * row[at + 11])


@njit(cache=True, inline="always")
def intersect_shape(row, o, d, tmin, tmax):
    """The nearest t in (tmin, tmax) where o + t d meets the shape, and the face hit:
    (t, face), t = inf on a miss. A ray inside a box meets its far side."""
    if row[SHAPE_TYPE] == PLANE:
        n = (row[PLANE_NORMAL], row[PLANE_NORMAL + 1], row[PLANE_NORMAL + 2])
        along = n[0] * d[0] + n[1] * d[1] + n[2] * d[2]
        if along == 0.0:
            return math.inf, 0
        t = (row[PLANE_OFFSET] - (n[0] * o[0] + n[1] * o[1] + n[2] * o[2])) / along
        if t > tmin and t < tmax:
            return t, 0
        return math.inf, 0
    p = _affine(row, BOX_TO_LOCAL, o, 1.0)
    v = _affine(row, BOX_TO_LOCAL, d, 0.0)
    near, far = -math.inf, math.inf
    near_face, far_face = 0, 0
    for axis in range(3):
        if v[axis] == 0.0:
            if abs(p[axis]) > 1.0:
                return math.inf, 0
            continue
        inv = 1.0 / v[axis]
        t0 = (-1.0 - p[axis]) * inv
        t1 = (1.0 - p[axis]) * inv
        # entering through the face that looks against v, leaving through the other
        enter, leave = (2 * axis + 1, 2 * axis) if inv > 0.0 else (2 * axis, 2 * axis + 1)
        if inv < 0.0:
            t0, t1 = t1, t0
        if t0 > near:
            near, near_face = t0, enter
        if t1 < far:
            far, far_face = t1, leave
    if near > far:
        return math.inf, 0
    if near > tmin and near < tmax:
        return near, near_face
    if far > tmin and far < tmax:
        return far, far_face
    return math.inf, 0


@njit(cache=True, inline="always")
def shape_point(row, face, o, d, t):
    """The hit point o + t d put back on the surface (its error then a few ulps of the
    shape's own numbers, whatever the ray's origin), and M, their magnitude (shadows.OFFSET)."""
    P = (o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2])
    if row[SHAPE_TYPE] == PLANE:
        n = (row[PLANE_NORMAL], row[PLANE_NORMAL + 1], row[PLANE_NORMAL + 2])
        off = row[PLANE_OFFSET]
        e = n[0] * P[0] + n[1] * P[1] + n[2] * P[2] - off
        P = (P[0] - e * n[0], P[1] - e * n[1], P[2] - e * n[2])
        return P, max(abs(P[0]), abs(P[1]), abs(P[2])) + abs(off)
    p = _affine(row, BOX_TO_LOCAL, P, 1.0)
    axis = face // 2
    side = 1.0 if face % 2 == 0 else -1.0
    p = (side if axis == 0 else min(max(p[0], -1.0), 1.0),
         side if axis == 1 else min(max(p[1], -1.0), 1.0),
         side if axis == 2 else min(max(p[2], -1.0), 1.0))
    M = 0.0
    for i in range(3):
        a = BOX_TO_WORLD + 4 * i
        M = max(M, abs(row[a]) + abs(row[a + 1]) + abs(row[a + 2]) + abs(row[a + 3]))
    return _affine(row, BOX_TO_WORLD, p, 1.0), M


@njit(cache=True, inline="always")
def shape_normal(row, face):
    """The unit geometric normal of the face (outward for a box, n for a plane)."""
    if row[SHAPE_TYPE] == PLANE:
        return (row[PLANE_NORMAL], row[PLANE_NORMAL + 1], row[PLANE_NORMAL + 2])
    # A normal maps with the inverse transpose: row `axis` of the world → local map.
    a = BOX_TO_LOCAL + 4 * (face // 2)
    side = 1.0 if face % 2 == 0 else -1.0
    return normalize((side * row[a], side * row[a + 1], side * row[a + 2]))


@njit(cache=True)
def shape_uv(row, face, P):
    """The (u, v) of the surface at P: the plane's planar map, a box face's cube UVs."""
    if row[SHAPE_TYPE] == PLANE:
        q = (P[0] - row[PLANE_ORIGIN], P[1] - row[PLANE_ORIGIN + 1], P[2] - row[PLANE_ORIGIN + 2])
        return (row[PLANE_U] * q[0] + row[PLANE_U + 1] * q[1] + row[PLANE_U + 2] * q[2],
                row[PLANE_V] * q[0] + row[PLANE_V + 1] * q[1] + row[PLANE_V + 2] * q[2])
    p = _affine(row, BOX_TO_LOCAL, P, 1.0)
    f = _FACE_UV[face]
    return 0.5 + 0.5 * f[1] * p[f[0]], 0.5 + 0.5 * f[3] * p[f[2]]


@njit(cache=True)
def shape_face_id(row, face, P):
    """The face id a hit at P reports: the triangle of the shape's mesh that P lies on —
    a box face f's triangles are 2 f (v <= u) and 2 f + 1 (the cube's corner order); a
    plane reports its stand-in quad's first triangle."""
    if row[SHAPE_TYPE] == PLANE:
        return int(row[SHAPE_ID])
    u, v = shape_uv(row, face, P)
    return int(row[SHAPE_ID]) + 2 * face + (0 if v <= u else 1)


@njit(cache=True)
def shape_uv_density(row, face):
    """(u, v) area per unit of world area on the surface (for the texture's footprint)."""
    if row[SHAPE_TYPE] == PLANE:
        a, b = PLANE_U, PLANE_V
        cx = row[a + 1] * row[b + 2] - row[a + 2] * row[b + 1]
        cy = row[a + 2] * row[b] - row[a] * row[b + 2]
        cz = row[a] * row[b + 1] - row[a + 1] * row[b]
        return math.sqrt(cx * cx + cy * cy + cz * cz)
    f = _FACE_UV[face]
    w = BOX_TO_WORLD
    U = (row[w + f[0]], row[w + 4 + f[0]], row[w + 8 + f[0]])  # world vector of local axis
    V = (row[w + f[2]], row[w + 4 + f[2]], row[w + 8 + f[2]])
    cx, cy, cz = U[1] * V[2] - U[2] * V[1], U[2] * V[0] - U[0] * V[2], U[0] * V[1] - U[1] * V[0]
    area = 4.0 * math.sqrt(cx * cx + cy * cy + cz * cz)  # the face spans 2 x 2 local units
    return 1.0 / area if area > 0.0 else 0.0


@njit(cache=True, inline="always")
def has_checker(row):
    """Whether the shape is a plane whose texture is a checker (then `checker_colour`)."""
    return row[SHAPE_TYPE] == PLANE and row[PLANE_SQUARES] > 0.0


@njit(cache=True)
def checker_colour(row, u, v, wrap_s, wrap_t):
    """The exact checker pattern of a plane's row at texture coordinates (u, v): the
    square floor(u s), floor(v s) (s squares, wrapped as texel indices are), colour 0
    where their sum is even — nearest sampling of the checker's texture at one texel
    per square, which is the same image at any texels_per_square, and never blurred."""
    s = int(row[PLANE_SQUARES])
    i = wrap(int(math.floor(u * s)), s, wrap_s)
    j = wrap(int(math.floor(v * s)), s, wrap_t)
    c = PLANE_COLOURS + 4 * ((i + j) % 2)
    return (row[c], row[c + 1], row[c + 2], row[c + 3])
