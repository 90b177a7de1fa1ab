"""Primitive meshes: sphere, cube, plane, cylinder, cone, torus, infinite_plane.

Every primitive is centred at the origin, has outward unit vertex normals,
UVs in [0, 1]² (SPEC §5: v = 0 at the image's bottom row) and faces
counter-clockwise seen from outside, so (b - a) x (c - a) points outward.
No primitive contains a zero-area face. Each mesh's ``source`` is
``{"primitive": <function name>, <every parameter>: <its validated value>}``
(defaults filled in), so a scene can be written back out.

Round shapes share one longitude convention (y is the axis): u runs around
the y axis, counter-clockwise seen from +y (the right-hand rule about +y,
z turning towards x), and is the direction "to the right" seen from outside
with y up, so textures are not mirrored. u = 0.5 faces +z (towards a default
camera); the seam (u = 0 and u = 1, duplicated vertices) is at -z.

Where a quad grid is used, its vertices are laid out row-major with v along
rows and u along columns; since ∂p/∂u x ∂p/∂v points outward, the quad
(a, b, c, d) = ((i, j), (i, j+1), (i+1, j+1), (i+1, j)) splits into the
counter-clockwise triangles (a, b, c) and (a, c, d).
"""

from __future__ import annotations

import math
import operator

import numpy as np

from luxel import _check
from luxel._check import shown
from luxel.errors import LuxelError
from luxel.geometry.mesh import Mesh
from luxel.scene.fields import Field, table

__all__ = ["sphere", "cube", "plane", "cylinder", "cone", "torus", "infinite_plane"]


# ----------------------------------------------------------------- validation
#: The most segments a primitive has along one direction (slices, stacks, segments,
#: major_segments, minor_segments): checked before anything is allocated. A sphere of
#: 4096 x 4096 has 33.5 million triangles, about 1.6 GB of mesh and frame tables.
MAX_SEGMENTS = 4096


def _arg(fn: str, key: str, value):
    """``value`` checked against its field in ``FIELDS[fn]`` (kind and range), or LuxelError:
    a length a finite number in its range, a segment count an integer in its range, a unit
    vector normalised, a flag a bool."""
    f = FIELDS[fn][key]
    if f.kind == "number":
        try:
            x = float(value)
        except (TypeError, ValueError):
            x = math.nan
        if isinstance(value, bool) or not (math.isfinite(x) and f.admits(x)):
            rng = " " + f.range_text() if f.bounds else ""
            raise LuxelError(f"{fn}: {key} must be a finite number{rng}, got {shown(value)}")
        return x
    if f.kind == "count":
        try:
            n = operator.index(value)
        except TypeError:
            n = None
        if isinstance(value, bool) or n is None or n < f.bounds["ge"]:
            raise LuxelError(f"{fn}: {key} must be an integer >= {f.bounds['ge']}, "
                             f"got {shown(value)}")
        if n > f.bounds["le"]:
            raise LuxelError(f"{fn}: {key} must be at most {MAX_SEGMENTS} (primitives."
                             f"MAX_SEGMENTS), got {shown(value)}")
        return int(n)
    if f.kind == "unit":
        return _check.unit(fn, key, value)
    return bool(value)  # "flag"


# -------------------------------------------------------------------- helpers
def _longitude(n: int):
    """u (n+1,) = j / n and the unit radial direction (sx, sz) at each u.

    (sx, sz) = (-sin 2πu, -cos 2πu): u = 0 at -z, u = 0.5 at +z; the last
    column is an exact copy of the first, so the seam welds exactly.
    """
    u = np.arange(n + 1) / n
    theta = 2.0 * np.pi * u
    sx, sz = -np.sin(theta) + 0.0, -np.cos(theta) + 0.0     # + 0.0: no -0.0
    sx[-1], sz[-1] = sx[0], sz[0]
    return u, sx, sz


def _grid_faces(rows: int, cols: int, offset: int = 0) -> np.ndarray:
    """Triangles (2 (rows-1)(cols-1), 3) of a row-major rows x cols vertex grid."""
    i, j = np.meshgrid(np.arange(rows - 1), np.arange(cols - 1), indexing="ij")
    a = offset + i * cols + j
    b, d = a + 1, a + cols
    c = d + 1
    tris = np.stack([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], axis=-2)
    return tris.reshape(-1, 3)


def _cap(sx, sz, y: float, radius: float, up: bool, offset: int):
    """A flat disc at height y facing +y (up) or -y: a centre vertex then a
    ring of n vertices (the seam column of sx, sz dropped).

    Returns positions (n+1, 3), normals, uvs (n+1, 2), faces (n, 3). UVs are
    the planar projection seen from outside: u along +x, v along -z (top) or
    +z (bottom).
    """
    sx, sz = sx[:-1], sz[:-1]
    n = len(sx)
    cx = np.concatenate([[0.0], sx])
    cz = np.concatenate([[0.0], sz])
    positions = np.stack([radius * cx, np.full(n + 1, y), radius * cz], axis=1)
    normals = np.tile([0.0, 1.0 if up else -1.0, 0.0], (n + 1, 1))
    uvs = np.stack([0.5 + 0.5 * cx, 0.5 - 0.5 * cz if up else 0.5 + 0.5 * cz], axis=1)
    j = np.arange(n)
    ring, ring_next = offset + 1 + j, offset + 1 + (j + 1) % n
    centre = np.full(n, offset)
    # The ring runs counter-clockwise seen from +y.
    faces = np.stack([centre, ring, ring_next] if up else [centre, ring_next, ring], axis=1)
    return positions, normals, uvs, faces


def _assemble(parts, name: str, source: dict) -> Mesh:
    """One Mesh from [(positions, normals, uvs, faces), ...] with faces already
    offset into the concatenated vertex arrays."""
    positions, normals, uvs, faces = (np.concatenate(x) for x in zip(*parts))
    return Mesh(positions, faces, normals, uvs, name=name, source=source)


# ----------------------------------------------------------------- primitives
def sphere(radius=1.0, slices=32, stacks=16) -> Mesh:
    """A UV sphere of `radius` with y as the pole axis.

    `slices` (>= 3) segments around y, `stacks` (>= 2) from pole to pole.
    u is the longitude (seam at -z, duplicated), v = 0 at the south pole
    (y = -radius) to 1 at the north pole. Each pole has one vertex per slice
    with u at the slice's middle, and one triangle per slice, so no triangle is
    degenerate. Normals are exact: position / radius.

    Vertices: 2 slices + (stacks - 1)(slices + 1); triangles: 2 slices (stacks - 1).
    """
    r = _arg("sphere", "radius", radius)
    ns = _arg("sphere", "slices", slices)
    nt = _arg("sphere", "stacks", stacks)

    u, sx, sz = _longitude(ns)
    v = np.arange(1, nt) / nt                                  # interior rings
    phi = np.pi * v - 0.5 * np.pi                              # latitude
    cos_phi, sin_phi = np.cos(phi), np.sin(phi)
    ring_n = np.stack(np.broadcast_arrays(cos_phi[:, None] * sx, sin_phi[:, None],
                                          cos_phi[:, None] * sz), axis=-1).reshape(-1, 3)
    ring_uv = np.stack(np.meshgrid(u, v), axis=-1).reshape(-1, 2)

    pole_u = (np.arange(ns) + 0.5) / ns
    south_n = np.tile([0.0, -1.0, 0.0], (ns, 1))
    north_n = np.tile([0.0, 1.0, 0.0], (ns, 1))
    normals = np.concatenate([south_n, ring_n, north_n])
    uvs = np.concatenate([np.stack([pole_u, np.zeros(ns)], 1), ring_uv,
                          np.stack([pole_u, np.ones(ns)], 1)])

    cols = ns + 1
    first_ring = ns                                            # index of ring 1, column 0
    last_ring = first_ring + (nt - 2) * cols                   # ring nt-1, column 0
    north = first_ring + (nt - 1) * cols
    j = np.arange(ns)
    south_faces = np.stack([j, first_ring + j + 1, first_ring + j], axis=1)
    body_faces = _grid_faces(nt - 1, cols, offset=first_ring)
    north_faces = np.stack([last_ring + j, last_ring + j + 1, north + j], axis=1)
    faces = np.concatenate([south_faces, body_faces, north_faces])
    return Mesh(r * normals, faces, normals, uvs, name="sphere",
                source={"primitive": "sphere", "radius": r, "slices": ns, "stacks": nt})


def cube(size=2.0) -> Mesh:
    """An axis-aligned cube with edge `size` (default 2: corners at ±1).

    24 vertices (4 per face, flat normals), 12 triangles. Each face has UVs
    [0, 1]² upright seen from outside: the side faces with v up +y, the top
    with v towards -z, the bottom with v towards +z.
    """
    edge = _arg("cube", "size", size)
    h = 0.5 * edge
    # (normal, u direction, v direction) per face, with u x v = normal.
    frames = np.array([
        [[1, 0, 0], [0, 0, -1], [0, 1, 0]],
        [[-1, 0, 0], [0, 0, 1], [0, 1, 0]],
        [[0, 1, 0], [1, 0, 0], [0, 0, -1]],
        [[0, -1, 0], [1, 0, 0], [0, 0, 1]],
        [[0, 0, 1], [1, 0, 0], [0, 1, 0]],
        [[0, 0, -1], [-1, 0, 0], [0, 1, 0]],
    ], dtype=np.float64)                                        # (6, 3, 3)
    corner_uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=np.float64)  # (4, 2)
    n, tu, tv = frames[:, None, 0], frames[:, None, 1], frames[:, None, 2]    # (6, 1, 3)
    s = 2.0 * corner_uv[None, :, :, None] - 1.0                 # (1, 4, 2, 1)
    positions = h * (n + s[:, :, 0] * tu + s[:, :, 1] * tv)     # (6, 4, 3)
    normals = np.broadcast_to(n, (6, 4, 3))
    uvs = np.broadcast_to(corner_uv, (6, 4, 2))
    base = 4 * np.arange(6)[:, None, None]
    faces = base + np.array([[[0, 1, 2], [0, 2, 3]]])           # (6, 2, 3)
    return Mesh(positions.reshape(-1, 3), faces.reshape(-1, 3),
                normals.reshape(-1, 3), uvs.reshape(-1, 2), name="cube",
                source={"primitive": "cube", "size": edge})


def plane(width=2.0, depth=2.0, segments=1) -> Mesh:
    """A rectangle in the xz plane (y = 0) facing +y: `width` along x, `depth`
    along z, split into segments x segments quads (2 triangles each).

    u runs along +x and v along -z, so seen from +y with -z up the image it
    is upright. Vertices: (segments + 1)²; triangles: 2 segments².
    """
    w = _arg("plane", "width", width)
    d = _arg("plane", "depth", depth)
    n = _arg("plane", "segments", segments)
    t = np.arange(n + 1) / n
    u, v = np.meshgrid(t, t)                                    # rows: v, columns: u
    u, v = u.ravel(), v.ravel()
    positions = np.stack([(u - 0.5) * w, np.zeros_like(u), (0.5 - v) * d + 0.0], axis=1)
    normals = np.tile([0.0, 1.0, 0.0], (len(u), 1))
    return Mesh(positions, _grid_faces(n + 1, n + 1), normals, np.stack([u, v], 1),
                name="plane",
                source={"primitive": "plane", "width": w, "depth": d, "segments": n})


def cylinder(radius=1.0, height=2.0, slices=32, caps=True) -> Mesh:
    """A cylinder along y from -height/2 to +height/2.

    The side has smooth radial normals, u the longitude (seam duplicated) and
    v = 0 at the bottom to 1 at the top. With `caps`, each end is a flat
    disc with its own vertices (normal ±y, planar UVs; see `_cap`).
    """
    r = _arg("cylinder", "radius", radius)
    h = _arg("cylinder", "height", height)
    ns = _arg("cylinder", "slices", slices)
    caps = _arg("cylinder", "caps", caps)
    u, sx, sz = _longitude(ns)
    y = np.array([-0.5 * h, 0.5 * h])
    cols = ns + 1
    side_n = np.stack([np.tile(sx, 2), np.zeros(2 * cols), np.tile(sz, 2)], axis=1)
    side_p = side_n * r + np.repeat(y, cols)[:, None] * [0.0, 1.0, 0.0]
    side_uv = np.stack([np.tile(u, 2), np.repeat([0.0, 1.0], cols)], axis=1)
    parts = [(side_p, side_n, side_uv, _grid_faces(2, cols))]
    if caps:
        parts.append(_cap(sx, sz, y[1], r, True, offset=2 * cols))
        parts.append(_cap(sx, sz, y[0], r, False, offset=2 * cols + ns + 1))
    return _assemble(parts, "cylinder", {"primitive": "cylinder", "radius": r, "height": h,
                                         "slices": ns, "caps": caps})


def cone(radius=1.0, height=2.0, slices=32, caps=True) -> Mesh:
    """A cone along y: base disc of `radius` at y = -height/2, apex at +height/2.

    Side normals are the true slanted normals (height r̂ + radius ŷ, normalised).
    The apex is duplicated per slice (u at the slice's middle, v = 1, the
    slanted normal at the slice's middle angle); the base ring has v = 0.
    With `caps`, the base is a flat disc facing -y with its own vertices.
    """
    r = _arg("cone", "radius", radius)
    h = _arg("cone", "height", height)
    ns = _arg("cone", "slices", slices)
    caps = _arg("cone", "caps", caps)
    u, sx, sz = _longitude(ns)
    slant = math.hypot(h, r)
    base_p = np.stack([r * sx, np.full(ns + 1, -0.5 * h), r * sz], axis=1)
    base_n = np.stack([h * sx, np.full(ns + 1, r), h * sz], axis=1) / slant
    base_uv = np.stack([u, np.zeros(ns + 1)], axis=1)
    mid = (np.arange(ns) + 0.5) / ns
    mid_theta = 2.0 * np.pi * mid
    apex_p = np.tile([0.0, 0.5 * h, 0.0], (ns, 1))
    apex_n = np.stack([-h * np.sin(mid_theta), np.full(ns, r), -h * np.cos(mid_theta)],
                      axis=1) / slant
    apex_uv = np.stack([mid, np.ones(ns)], axis=1)
    j = np.arange(ns)
    side_faces = np.stack([j, j + 1, ns + 1 + j], axis=1)
    parts = [(np.concatenate([base_p, apex_p]), np.concatenate([base_n, apex_n]),
              np.concatenate([base_uv, apex_uv]), side_faces)]
    if caps:
        parts.append(_cap(sx, sz, -0.5 * h, r, False, offset=2 * ns + 1))
    return _assemble(parts, "cone", {"primitive": "cone", "radius": r, "height": h,
                                     "slices": ns, "caps": caps})


def torus(major_radius=1.0, minor_radius=0.25, major_segments=48, minor_segments=24) -> Mesh:
    """A ring torus around the y axis: tube centre at distance `major_radius`
    from the axis, tube radius `minor_radius` (0 < minor < major).

    u is the longitude around y (seam at -z), v goes around the tube:
    v = 0 (and 1, the duplicated seam) on the inner equator, 0.25 underneath,
    0.5 on the outer equator, 0.75 on top. Normals are exact.
    Vertices: (major_segments + 1)(minor_segments + 1).
    """
    R = _arg("torus", "major_radius", major_radius)
    r = _arg("torus", "minor_radius", minor_radius)
    if r >= R:
        raise LuxelError(
            f"torus: minor_radius must be < major_radius, got {minor_radius!r} >= {major_radius!r}"
        )
    nu = _arg("torus", "major_segments", major_segments)
    nv = _arg("torus", "minor_segments", minor_segments)
    u, sx, sz = _longitude(nu)
    v = np.arange(nv + 1) / nv
    phi = 2.0 * np.pi * v - np.pi
    cos_phi, sin_phi = np.cos(phi), np.sin(phi) + 0.0
    cos_phi[-1], sin_phi[-1] = cos_phi[0], sin_phi[0]
    c, s = cos_phi[:, None], sin_phi[:, None]                    # rows: v
    normals = np.stack(np.broadcast_arrays(c * sx, s, c * sz), axis=-1).reshape(-1, 3)
    ring = (R + r * c)                                          # distance from the y axis
    positions = np.stack(np.broadcast_arrays(ring * sx, r * s, ring * sz),
                         axis=-1).reshape(-1, 3)
    uvs = np.stack(np.meshgrid(u, v), axis=-1).reshape(-1, 2)
    return Mesh(positions, _grid_faces(nv + 1, nu + 1), normals, uvs, name="torus",
                source={"primitive": "torus", "major_radius": R, "minor_radius": r,
                        "major_segments": nu, "minor_segments": nv})


def plane_frame(normal, offset):
    """(origin, u axis, v axis) of infinite_plane(normal, offset): origin = offset n, and
    the unit axes that the shortest rotation taking +y to n makes of +x and -z (so the
    plane with n = +y has the UVs of `plane`: u along +x, v along -z; u x v = n)."""
    n = np.asarray(normal, np.float64)
    x, y, back = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, -1.0])
    if n @ y < -0.5:  # near -y: half a turn about x first (Rodrigues' form divides by 1 + c)
        x, y, back = x, -y, -back
    k = np.cross(y, n)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    R = np.eye(3) + K + K @ K / (1.0 + float(n @ y))  # the shortest rotation taking y to n
    u, v = R @ x, R @ back
    return offset * np.asarray(normal, np.float64), u / np.linalg.norm(u), v / np.linalg.norm(v)


def infinite_plane(normal=(0, 1, 0), offset=0.0) -> Mesh:
    """The plane n . x = offset (n normalised), without edges, facing n.

    Planar UVs in world units: (u, v) = ((x - o) . U, (x - o) . V) with o = offset n and
    U, V the axes of `plane_frame` (for n = +y: u = x, v = -z, as `plane`), so a texture
    repeats once per unit (scale it with the material's uv_scale).

    The ray tracer traces it exactly (and a checker texture on it as the exact pattern);
    the rasterizer draws it as a quad it builds per camera over what the camera sees
    (`scene.DrawList.for_camera`). The Mesh itself is that quad's stand-in: a unit
    square about o.
    """
    n = _arg("infinite_plane", "normal", normal)
    d = _arg("infinite_plane", "offset", offset)
    o, u, v = plane_frame(n, d)
    corner = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
    positions = o + corner[:, :1] * u + corner[:, 1:] * v
    return Mesh(positions, [[0, 1, 2], [0, 2, 3]], np.tile(n, (4, 1)), corner,
                name="infinite_plane",
                source={"primitive": "infinite_plane", "normal": [float(c) for c in n],
                        "offset": d})


# ------------------------------------------------------------- field tables
def _length(key, doc):
    return Field(key, "number", doc, bounds={"gt": 0})


def _segments(key, minimum, doc):
    return Field(key, "count", doc, bounds={"ge": minimum, "le": MAX_SEGMENTS})


_SLICES = _segments("slices", 3, "segments around the y axis")

#: Each primitive's parameters (`luxel.scene.fields`): the scene file's keys under
#: ``primitive: NAME``, their kinds, ranges and defaults (the function's own), which the
#: functions check their arguments against and the schema and docs/scene-format.md use.
FIELDS = {
    "sphere": table(sphere, _length("radius", "the radius"), _SLICES,
                    _segments("stacks", 2, "segments from pole to pole")),
    "cube": table(cube, _length("size", "the edge's length (corners at ±size/2)")),
    "plane": table(plane, _length("width", "the size along x"),
                   _length("depth", "the size along z"),
                   _segments("segments", 1, "quads along each side (segments² in all)")),
    "cylinder": table(cylinder, _length("radius", "the radius"),
                      _length("height", "the length along y, centred on the origin"), _SLICES,
                      Field("caps", "flag", "whether both ends are closed by discs")),
    "cone": table(cone, _length("radius", "the base disc's radius"),
                  _length("height", "from the base (y = -height/2) to the apex"), _SLICES,
                  Field("caps", "flag", "whether the base is closed by a disc")),
    "torus": table(torus, _length("major_radius", "the tube's centre's distance from the y axis"),
                   _length("minor_radius", "the tube's radius (< major_radius)"),
                   _segments("major_segments", 3, "segments around the y axis"),
                   _segments("minor_segments", 3, "segments around the tube")),
    "infinite_plane": table(infinite_plane, Field("normal", "unit", "the side it faces"),
                            Field("offset", "number", "its distance from the origin along "
                                                      "normal: the plane normal · x = offset")),
}
