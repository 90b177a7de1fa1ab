"""Mesh files: OBJ, PLY, STL, OFF and glTF/GLB, read through trimesh.

`load_mesh(path)` (also `Mesh.load(path)`) returns one `Mesh`:

- Parsing is trimesh's (``trimesh.load_scene(path, process=False)``), so
  nothing is merged, reordered beyond what the format needs, or removed:
  duplicate and zero-area faces of real scans survive (the rasterizer skips
  zero-area faces). trimesh splits polygons (OBJ, PLY, OFF quads and n-gons)
  into triangles and splits OBJ vertices at UV and normal seams (``v/vt/vn``
  corners become separate vertices where they differ), rewriting the faces to
  match.
- A file holding several geometries (glTF nodes and primitives, OBJ groups
  by material) becomes one Mesh: each geometry instance is moved by its
  scene-graph transform (positions by M, normals by the inverse transpose,
  winding reversed under a mirror, as `Mesh.transformed`) and the results
  are concatenated in the scene graph's order. Instances under a singular
  transform (a node scaled to zero) are left out. Points and lines are
  ignored.
- Normals: the file's per-vertex normals where it stores them (OBJ ``vn``,
  PLY ``nx ny nz``, glTF ``NORMAL``), renormalised; a stored normal that is
  zero or not finite is replaced by the computed one for that vertex.
  Otherwise (and for STL, which stores only face normals) luxel's own
  area-weighted vertex normals (`Mesh` with ``normals=None``), never
  trimesh's.
- UVs: the file's texture coordinates (trimesh's ``TextureVisuals.uv``) with
  v = 0 at the image's bottom row (SPEC §5). OBJ already uses that
  convention; trimesh turns glTF's top-left origin into it (v -> 1 - v).
  Values are kept as stored, even slightly outside [0, 1]. When only some
  geometries of a file have UVs, the others get (0, 0). glTF UVs are only
  read by trimesh for primitives that have a material.
- ``name`` is the file's stem and ``source`` is ``{"file": path}``, the path
  as given (converted to str).

Every problem raises `LuxelError` with one line that starts with the path:
missing file, directory, unknown extension, a file trimesh cannot parse, a
file with no triangles, NaN/inf coordinates, out-of-range face indices.
trimesh is imported on first use, so ``import luxel`` stays fast.
"""

from __future__ import annotations

import json
import os
import re
import warnings
from pathlib import Path

import numpy as np

from luxel.errors import LuxelError
from luxel.geometry.mesh import Mesh

__all__ = ["load_mesh", "SUPPORTED_EXTENSIONS"]

#: File extensions `load_mesh` reads (compared case-insensitively).
SUPPORTED_EXTENSIONS = (".obj", ".ply", ".stl", ".off", ".gltf", ".glb")

_FORMAT_NAMES = {".obj": "OBJ", ".ply": "PLY", ".stl": "STL", ".off": "OFF",
                 ".gltf": "glTF", ".glb": "GLB"}
_MAX_REASON = 160


def load_mesh(path) -> Mesh:
    """Load the mesh file at `path` (str or os.PathLike) as one `Mesh`.

    The format is chosen by the extension: .obj, .ply, .stl, .off, .gltf,
    .glb. See the module docstring for what is read and how. Raises
    LuxelError (one line, starting with the path) on any problem.
    """
    label, file = _check_path(path)
    ext = file.suffix.lower()
    fmt = _FORMAT_NAMES[ext]
    scene = _read_scene(label, file, ext, fmt)
    trimesh = _trimesh()

    parts = []                                       # [(node, transform, geometry)]
    for node in scene.graph.nodes_geometry:
        transform, geometry_name = scene.graph[node]
        geometry = scene.geometry[geometry_name]
        if not isinstance(geometry, trimesh.Trimesh) or len(geometry.faces) == 0:
            continue                                  # points, lines, empty meshes
        transform = np.asarray(transform, dtype=np.float64)
        if transform.shape != (4, 4) or np.linalg.det(transform[:3, :3]) == 0.0:
            continue                                  # scaled to nothing: invisible
        parts.append((str(node), transform, geometry))
    if not parts:
        raise LuxelError(f"{label}: contains no triangles")

    meshes = []
    for node, transform, geometry in parts:
        where = f"{label}: node {node!r}: " if len(parts) > 1 else f"{label}: "
        try:
            mesh = _to_mesh(geometry, trimesh)
            if not np.array_equal(transform, np.eye(4)):
                mesh = mesh.transformed(transform)
        except LuxelError as e:
            raise LuxelError(where + _strip_prefix(str(e))) from None
        meshes.append(mesh)

    mesh = meshes[0] if len(meshes) == 1 else _concatenate(meshes)
    mesh.name = file.stem
    mesh.source = {"file": label}
    return mesh


# ------------------------------------------------------------------ helpers
def _check_path(path):
    """(label, Path): the path as given, as a str, and as a Path, after the
    checks that need no parsing."""
    try:
        label = os.fspath(path)
    except TypeError:
        raise LuxelError(
            f"Mesh.load: path must be a str or os.PathLike, got {type(path).__name__}"
        ) from None
    if isinstance(label, bytes):
        label = os.fsdecode(label)
    file = Path(label)
    if not file.exists():
        raise LuxelError(f"{label}: no such file")
    if file.is_dir():
        raise LuxelError(f"{label}: is a directory, not a mesh file")
    ext = file.suffix.lower()
    if ext not in SUPPORTED_EXTENSIONS:
        what = f"'{file.suffix}'" if file.suffix else "(no file extension)"
        raise LuxelError(
            f"{label}: unsupported mesh format {what} "
            f"(supported: {', '.join(SUPPORTED_EXTENSIONS)})"
        )
    if not file.is_file():
        raise LuxelError(f"{label}: not a regular file")
    try:
        with open(file, "rb") as f:
            empty = not f.read(1)
    except OSError as e:
        raise LuxelError(f"{label}: cannot read ({e.strerror or type(e).__name__})") from None
    if empty:
        raise LuxelError(f"{label}: contains no triangles (the file is empty)")
    return label, file


def _trimesh():
    try:
        import trimesh
    except ImportError:
        raise LuxelError("reading mesh files needs trimesh: pip install trimesh") from None
    return trimesh


def _read_scene(label: str, file: Path, ext: str, fmt: str):
    """trimesh's Scene for the file, or LuxelError naming what went wrong."""
    trimesh = _trimesh()
    if ext == ".gltf":
        # trimesh falls back to looking for 'model.gltf' when the header is
        # not JSON, which would give a misleading reason.
        try:
            json.loads(file.read_bytes().decode("utf-8-sig"))
        except UnicodeDecodeError:
            raise LuxelError(f"{label}: not a valid glTF file (not UTF-8 JSON text)") from None
        except json.JSONDecodeError as e:
            raise LuxelError(
                f"{label}: not a valid glTF file (not JSON: {e.msg} at line {e.lineno})"
            ) from None
    kwargs = {"process": False}
    if ext == ".obj":
        # luxel's materials come from the scene, not from .mtl files; OBJ UVs
        # are kept without them.
        kwargs["skip_materials"] = True
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return trimesh.load_scene(str(file), file_type=ext[1:], **kwargs)
    except Exception as e:       # trimesh raises anything from KeyError to IndexError
        raise LuxelError(f"{label}: not a valid {fmt} file ({_reason(e, ext)})") from None


def _reason(exc: Exception, ext: str) -> str:
    """A short one-line reason for a trimesh exception."""
    text = " ".join(str(exc).split())
    if ext == ".obj" and isinstance(exc, IndexError):
        # numpy's message for a face index past the vertex array, 0-based
        m = re.search(r"index (-?\d+) is out of bounds for axis \d+ with size (\d+)", text)
        if m:
            index, size = int(m.group(1)), int(m.group(2))
            index = index + 1 if index >= 0 else index        # OBJ counts from 1
            return f"a face refers to vertex {index}, but there are only {size} vertices"
    if isinstance(exc, FileNotFoundError) and ext == ".gltf":
        return f"a file it refers to is missing: {exc.filename or text}"
    if not text:
        text = type(exc).__name__
    elif isinstance(exc, (KeyError, IndexError, AttributeError, TypeError)):
        text = f"{type(exc).__name__}: {text}"
    if len(text) > _MAX_REASON:
        text = text[: _MAX_REASON - 3] + "..."
    return text


def _strip_prefix(message: str) -> str:
    """A Mesh validation message without its 'Mesh: ' prefix."""
    return message[len("Mesh: "):] if message.startswith("Mesh: ") else message


def _to_mesh(geometry, trimesh) -> Mesh:
    """A luxel Mesh (object space) from one trimesh.Trimesh."""
    positions = np.asarray(geometry.vertices)
    faces = np.asarray(geometry.faces)

    normals = None
    # trimesh keeps normals read from the file in its cache; vertex_normals
    # itself would compute them when absent. trimesh's own OBJ and PLY
    # exporters test the same key to tell stored normals from computed ones.
    if "vertex_normals" in geometry._cache:
        normals = np.array(geometry._cache["vertex_normals"], dtype=np.float64)
        if normals.shape != positions.shape:
            normals = None

    uvs = None
    visual = getattr(geometry, "visual", None)
    if isinstance(visual, trimesh.visual.TextureVisuals) and visual.uv is not None:
        uv = np.asarray(visual.uv, dtype=np.float64)
        if uv.shape == (len(positions), 2):
            uvs = uv

    if normals is not None:
        with np.errstate(invalid="ignore", over="ignore"):
            length = np.linalg.norm(normals, axis=1)
        bad = ~(np.isfinite(length) & (length > 0.0))
        if bad.any():                       # e.g. 'vn 0 0 0': use the computed ones there
            normals[bad] = Mesh(positions, faces).normals[bad]
    return Mesh(positions, faces, normals, uvs)


def _concatenate(meshes) -> Mesh:
    """One Mesh holding all of `meshes` (their normals already unit)."""
    offsets = np.cumsum([0] + [m.vertex_count for m in meshes[:-1]])
    positions = np.concatenate([m.positions for m in meshes])
    faces = np.concatenate([m.faces.astype(np.int64) + o for m, o in zip(meshes, offsets)])
    normals = np.concatenate([m.normals for m in meshes])
    uvs = None
    if any(m.uvs is not None for m in meshes):
        uvs = np.concatenate([m.uvs if m.uvs is not None else np.zeros((m.vertex_count, 2))
                              for m in meshes])
    return Mesh(positions, faces, normals, uvs)
