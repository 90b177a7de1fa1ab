"""Indexed triangle meshes.

A `Mesh` holds V vertices and F triangles:

- ``positions``  float64 (V, 3), object-space points;
- ``faces``      int32 (F, 3), vertex indices, counter-clockwise seen from the
  front (outside), so ``(b - a) x (c - a)`` points outward (SPEC §1);
- ``normals``    float64 (V, 3), unit per-vertex normals;
- ``uvs``        float64 (V, 2) texture coordinates (SPEC §5, v = 0 at the
  image's bottom row), or None.

plus ``name`` (str or None) and ``source`` (a dict saying where the mesh came
from, ``{"file": path}`` or ``{"primitive": ..., parameters}``, or None).
``Mesh.load(path)`` reads a mesh file (see `luxel.geometry.io`).

All arrays are C-contiguous copies of what was passed in. Zero-area
(degenerate) faces are allowed; the renderer skips them.

Fallbacks
---------
``FALLBACK_NORMAL = (0, 0, 1)`` (towards a default camera, which looks down -z)
is used where no direction can be computed:

- a computed vertex normal whose area-weighted sum vanishes (the vertex is
  unreferenced, used only by zero-area faces, or its face normals cancel);
- the face normal of a zero-area face.

"Vanishes" means the length of the sum is at most 1e-12 times the sum of
the lengths of its terms (for a face: 1e-12 times its longest edge squared),
so round-off from collinear points does not produce a random direction.
"""

from __future__ import annotations

import numpy as np

from luxel.errors import LuxelError
from luxel.transforms import transform_points

__all__ = ["Mesh", "FALLBACK_NORMAL", "concatenate"]

FALLBACK_NORMAL = np.array([0.0, 0.0, 1.0])
_REL_EPS = 1e-12


def _float_array(value, what: str, cols: int) -> np.ndarray:
    """`value` as a C-contiguous float64 copy of shape (V, cols), all finite."""
    try:
        arr = np.array(value, dtype=np.float64, order="C", copy=True)
    except (TypeError, ValueError):
        raise LuxelError(
            f"Mesh: {what} must be a numeric array of shape (V, {cols})"
        ) from None
    if what == "positions" and arr.size == 0:
        raise LuxelError("Mesh: positions is empty; a mesh needs at least one vertex")
    if arr.ndim != 2 or arr.shape[1] != cols:
        raise LuxelError(f"Mesh: {what} must have shape (V, {cols}), got {arr.shape}")
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        row = int(np.argmax(bad))
        raise LuxelError(
            f"Mesh: {what}[{row}] is not finite: {arr[row].tolist()}"
        )
    return arr


def _normalize_rows(v: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Rows of v (N, 3) scaled to unit length; rows with |v| <= 1e-12 * scale
    (N,) become FALLBACK_NORMAL."""
    length = np.linalg.norm(v, axis=1)
    ok = (length > _REL_EPS * scale) & (length > 0.0)
    out = np.empty_like(v)
    out[ok] = v[ok] / length[ok, None]
    out[~ok] = FALLBACK_NORMAL
    return out


def _face_cross(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Un-normalised face normals (b - a) x (c - a), shape (F, 3); |.| = 2 * area."""
    a, b, c = (positions[faces[:, k]] for k in range(3))
    return np.cross(b - a, c - a)


class Mesh:
    """An indexed triangle mesh (see the module docstring for the arrays).

    Parameters
    ----------
    positions : array_like (V, 3)
    faces : array_like of integers (F, 3), 0 <= index < V
    normals : array_like (V, 3), optional
        Renormalised to unit length. When None, area-weighted vertex normals
        are computed: the sum of (b - a) x (c - a) over the incident faces,
        normalised (FALLBACK_NORMAL where the sum vanishes).
    uvs : array_like (V, 2), optional
    name : str, optional
    source : dict, optional
        Where the mesh came from, for writing a scene back out: ``{"file":
        path}`` for a loaded mesh (`Mesh.load`), ``{"primitive": "sphere",
        "radius": 1.0, ...}`` (every parameter) for a primitive, None (the
        default) for a mesh built from arrays. Stored as a shallow copy.
    flat : bool, optional
        Marks a faceted mesh: the ray tracer shades it with each face's own
        normal instead of the interpolated vertex normals (SPEC §6). Default False.

    Raises LuxelError (one line naming the argument and the problem) for bad
    shapes, non-integer or out-of-range faces, NaN/inf values, wrong row
    counts, empty positions, and zero-length supplied normals.
    """

    def __init__(self, positions, faces, normals=None, uvs=None, name=None, source=None,
                 flat=False):
        if source is not None and not isinstance(source, dict):
            raise LuxelError(
                f"Mesh: source must be a dict or None, got {type(source).__name__}"
            )
        if positions is None:
            raise LuxelError("Mesh: positions is empty; a mesh needs at least one vertex")
        self.positions = _float_array(positions, "positions", 3)
        self.faces = self._check_faces(faces, len(self.positions))
        self.name = None if name is None else str(name)
        self.source = None if source is None else dict(source)
        self.flat = bool(flat)
        V = self.vertex_count

        if normals is None:
            self.normals = self._area_weighted_normals()
        else:
            n = _float_array(normals, "normals", 3)
            if len(n) != V:
                raise LuxelError(
                    f"Mesh: normals has {len(n)} rows, but there are {V} vertices"
                )
            length = np.linalg.norm(n, axis=1)
            if (length == 0.0).any():
                row = int(np.argmax(length == 0.0))
                raise LuxelError(f"Mesh: normals[{row}] has zero length")
            self.normals = np.ascontiguousarray(n / length[:, None])

        if uvs is None:
            self.uvs = None
        else:
            uv = _float_array(uvs, "uvs", 2)
            if len(uv) != V:
                raise LuxelError(
                    f"Mesh: uvs has {len(uv)} rows, but there are {V} vertices"
                )
            self.uvs = uv
        # A mesh is a value: its arrays are read-only, so renderers may cache what they
        # derive from it (Scene.flatten does) and sharing one mesh between nodes is safe.
        for a in (self.positions, self.faces, self.normals, self.uvs):
            if a is not None:
                a.flags.writeable = False

    @staticmethod
    def _check_faces(faces, vertex_count: int) -> np.ndarray:
        try:
            arr = np.asarray(faces)
        except (TypeError, ValueError):
            raise LuxelError("Mesh: faces must be an integer array of shape (F, 3)") from None
        if arr.size == 0:  # no triangles: allowed (a point cloud draws nothing)
            return np.zeros((0, 3), dtype=np.int32)
        if arr.ndim != 2 or arr.shape[1] != 3:
            raise LuxelError(f"Mesh: faces must have shape (F, 3), got {arr.shape}")
        if not np.issubdtype(arr.dtype, np.integer):
            raise LuxelError(f"Mesh: faces must be integers, got dtype {arr.dtype}")
        flat = arr.ravel()
        negative = flat < 0
        if negative.any():
            k = int(np.argmax(negative))
            raise LuxelError(
                f"Mesh: faces[{k // 3}] has negative vertex index {int(flat[k])}"
            )
        too_big = flat >= vertex_count
        if too_big.any():
            k = int(np.argmax(too_big))
            raise LuxelError(
                f"Mesh: faces[{k // 3}] refers to vertex {int(flat[k])}, "
                f"but there are only {vertex_count} vertices"
            )
        return np.ascontiguousarray(arr, dtype=np.int32)

    def _area_weighted_normals(self) -> np.ndarray:
        """Sum of face cross products over incident faces, normalised. (V, 3)."""
        V = self.vertex_count
        # np.bincount with weights, once per component: no Python loop per
        # face, and several times faster than np.add.at (docs/performance.md).
        cross = _face_cross(self.positions, self.faces)          # (F, 3)
        idx = self.faces.ravel()                                  # (3F,), corner order
        total = np.stack(
            [np.bincount(idx, weights=np.repeat(cross[:, k], 3), minlength=V)
             for k in range(3)], axis=1
        )
        length = np.sqrt(np.einsum("ij,ij->i", cross, cross))   # (F,)
        scale = np.bincount(idx, weights=np.repeat(length, 3), minlength=V)
        return _normalize_rows(total, scale)

    # ----------------------------------------------------------------- queries
    @property
    def vertex_count(self) -> int:
        return int(self.positions.shape[0])

    @property
    def triangle_count(self) -> int:
        return int(self.faces.shape[0])

    @property
    def face_normals(self) -> np.ndarray:
        """Unit face normals (F, 3), from (b - a) x (c - a); FALLBACK_NORMAL for
        zero-area faces. Computed on each access."""
        cross = _face_cross(self.positions, self.faces)
        p = self.positions[self.faces]                            # (F, 3, 3)
        edges = p - np.roll(p, 1, axis=1)
        longest_sq = (edges ** 2).sum(axis=2).max(axis=1) if len(p) else np.zeros(0)
        return _normalize_rows(cross, longest_sq)

    @property
    def bounds(self) -> np.ndarray:
        """Axis-aligned bounding box, (2, 3): row 0 the minimum, row 1 the maximum."""
        return np.stack([self.positions.min(axis=0), self.positions.max(axis=0)])

    def transformed(self, M) -> "Mesh":
        """A new Mesh with positions mapped by the affine 4x4 M (``M @ p``) and
        normals by the inverse transpose of its upper 3x3, renormalised.

        If M mirrors (det < 0) the winding of every face is reversed, so faces
        stay counter-clockwise seen from outside. UVs and name are kept;
        `source` is None (the result is no longer what the file or primitive
        describes).
        """
        try:
            M = np.array(M, dtype=np.float64)
        except (TypeError, ValueError):
            raise LuxelError("Mesh.transformed: M must be a numeric 4x4 matrix") from None
        if M.shape != (4, 4):
            raise LuxelError(f"Mesh.transformed: M must have shape (4, 4), got {M.shape}")
        if not np.isfinite(M).all():
            raise LuxelError("Mesh.transformed: M contains NaN or inf")
        if not np.allclose(M[3], [0.0, 0.0, 0.0, 1.0], rtol=0.0, atol=1e-12):
            raise LuxelError(
                f"Mesh.transformed: M must be affine (last row 0, 0, 0, 1), got {M[3].tolist()}"
            )
        A = M[:3, :3]
        det = np.linalg.det(A)
        if det == 0.0 or not np.isfinite(det) or abs(det) < 1e-300:
            raise LuxelError("Mesh.transformed: M's upper 3x3 is singular")
        affine = np.vstack([M[:3], (0.0, 0.0, 0.0, 1.0)])    # its last row, as checked above
        positions = transform_points(affine, self.positions)
        normals = self.normals @ np.linalg.inv(A)     # rows: (A^-T n)^T = n^T A^-1
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        faces = self.faces[:, [0, 2, 1]] if det < 0 else self.faces
        return Mesh(positions, faces, normals, self.uvs, self.name, flat=self.flat)

    @classmethod
    def load(cls, path, weld=False) -> "Mesh":
        """Load a mesh file (.obj, .ply, .stl, .off, .gltf, .glb) as one Mesh.

        ``weld=True`` computes the normals over positions welded where they are
        equal, so a seam of split vertices (the Utah teapot's patch borders) is
        shaded smooth; the vertices stay as they are. See
        `luxel.geometry.io.load_mesh`, which this calls. Raises LuxelError with a
        one-line message naming the path on any problem.
        """
        from luxel.geometry.io import load_mesh     # imports trimesh lazily

        return load_mesh(path, weld=weld)

    def __repr__(self) -> str:
        label = f" {self.name!r}" if self.name else ""
        return (f"<Mesh{label}: {self.vertex_count} vertices, "
                f"{self.triangle_count} triangles, uvs={'yes' if self.uvs is not None else 'no'}>")


def concatenate(parts, uvs_always=False):
    """(positions (V, 3), normals (V, 3), uvs (V, 2) or None, faces (F, 3)) of ``parts``,
    each a tuple of those four arrays, as one set of arrays: each part's faces offset by
    the vertices of the parts before it. ``uvs`` holds zeros for a part without any; it is
    None when no part has uvs, unless ``uvs_always``."""
    if not parts:
        return (np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 2)) if uvs_always else None,
                np.zeros((0, 3), np.int64))
    offsets = np.cumsum([0] + [len(p[0]) for p in parts[:-1]])
    positions = np.concatenate([p[0] for p in parts])
    normals = np.concatenate([p[1] for p in parts])
    faces = np.concatenate([p[3].astype(np.int64) + o for p, o in zip(parts, offsets)])
    uvs = None
    if uvs_always or any(p[2] is not None for p in parts):
        uvs = np.concatenate([p[2] if p[2] is not None else np.zeros((len(p[0]), 2))
                              for p in parts])
    return positions, normals, uvs, faces
