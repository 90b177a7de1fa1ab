"""Polygons into triangles, as mesh files need: a face of a mesh file may have any number of
corners (OBJ, PLY and OFF n-gons from CAD exports, LightWave, Blender).

- A triangle stays as it is.
- A quad keeps its own diagonal, from its first corner to its third: (0, 1, 2), (0, 2, 3),
  as trimesh and most exporters split it, so a non-planar quad bends where the file's
  author expects.
- A polygon with more corners is ear-clipped (mapbox-earcut) in its own plane: the plane
  through its corners with Newell's normal (the normal of a polygon that is not quite
  planar, as the sum of its edges' cross products), the corners projected onto it. The
  triangles keep the polygon's winding (counter-clockwise about that normal) and lie inside
  it, so a concave polygon is covered exactly, not fanned outside itself. A polygon with no
  area (Newell's normal is zero) or one earcut cannot clip (it crosses itself) is fanned
  from its first corner.
"""

import numpy as np

__all__ = ["ear_clip", "triangulate"]


def _fan(n):
    """(n - 2, 3) local corner indices: a fan from corner 0."""
    k = np.arange(1, n - 1)
    return np.stack([np.zeros_like(k), k, k + 1], axis=1)


def ear_clip(points) -> np.ndarray:
    """Triangles (n - 2, 3) of local corner indices (0 .. n - 1) covering the polygon whose
    corners, in order, are `points` (n, 3); see the module docstring."""
    p = np.asarray(points, dtype=np.float64)
    n = len(p)
    if n < 5:
        return _fan(n)                          # a triangle; a quad keeps diagonal 0-2
    q = np.roll(p, -1, axis=0)
    normal = np.array([((p[:, 1] - q[:, 1]) * (p[:, 2] + q[:, 2])).sum(),    # Newell
                       ((p[:, 2] - q[:, 2]) * (p[:, 0] + q[:, 0])).sum(),
                       ((p[:, 0] - q[:, 0]) * (p[:, 1] + q[:, 1])).sum()])
    length = np.linalg.norm(normal)
    scale = np.abs(p - p.mean(axis=0)).max()
    if not (np.isfinite(length) and length > 1e-12 * max(scale, 1e-300) ** 2):
        return _fan(n)
    normal /= length
    u = np.cross(normal, np.eye(3)[np.argmin(np.abs(normal))])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)                     # (u, v, normal) right-handed
    xy = (p - p.mean(axis=0)) @ np.stack([u, v], axis=1)
    import mapbox_earcut

    tri = mapbox_earcut.triangulate_float64(np.ascontiguousarray(xy),
                                            np.array([n], dtype=np.uint32))
    if len(tri) != 3 * (n - 2):
        return _fan(n)                          # self-crossing: nothing better to do
    tri = tri.reshape(-1, 3).astype(np.int64)
    a, b, c = xy[tri[:, 0]], xy[tri[:, 1]], xy[tri[:, 2]]
    clockwise = ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]) < 0
    tri[clockwise] = tri[clockwise][:, [0, 2, 1]]
    return tri


def triangulate(positions, polygons) -> np.ndarray:
    """Faces (F, 3) int64 for `polygons` (a sequence of vertex-index sequences, any number
    of corners >= 3 each) over `positions` (V, 3), in the polygons' order."""
    positions = np.asarray(positions, dtype=np.float64)
    out = []
    for poly in polygons:
        poly = np.asarray(poly, dtype=np.int64)
        if len(poly) < 3:
            continue                           # a point or a line draws nothing
        inside = len(poly) >= 5 and poly.min() >= 0 and poly.max() < len(positions)
        # (an index out of range is fanned, for Mesh to report it)
        out.append(poly[ear_clip(positions[poly]) if inside else _fan(len(poly))])
    return np.concatenate(out) if out else np.zeros((0, 3), dtype=np.int64)
