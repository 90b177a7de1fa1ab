"""Mesh files: OBJ, PLY, STL, OFF and glTF/GLB, read through trimesh.

`load_mesh(path)` (also `Mesh.load(path)`) returns one `Mesh`:

- Parsing is trimesh's (``trimesh.load_scene(path, process=False)``), so
  nothing is merged, reordered beyond what the format needs, or removed:
  duplicate and zero-area faces of real scans survive (the rasterizer skips
  zero-area faces). trimesh splits OBJ vertices at UV and normal seams
  (``v/vt/vn`` corners become separate vertices where they differ), rewriting
  the faces to match.
- Polygons: a quad is split along its own diagonal (corners 0-2), a face with
  more corners is ear-clipped in its own plane (`luxel.geometry.polygons`),
  never fanned: trimesh fans them, so luxel takes the polygons before it does
  (OBJ and OFF text, whose n-gon lines become triangle lines; PLY's raw face
  lists, which trimesh keeps in ``metadata["_ply_raw"]``). A binary PLY whose
  faces differ in corner count, which trimesh cannot read, is read by luxel.
- Text (OBJ, MTL, OFF, ASCII STL and PLY headers) is UTF-8, or Latin-1 when it
  is not valid UTF-8 (older exporters' comments and material names): an
  encoding never refuses a file.
- Checked before trimesh sees them: an OBJ face index 0 (OBJ counts from 1),
  reported with its line; an ASCII PLY face whose corner count disagrees with
  the indices on its line.
- ``weld=True``: normals computed from positions welded where they are equal,
  so faces that meet at a seam of split vertices (the Utah teapot's patch
  borders, UV seams) share one smooth normal there. The vertices themselves
  stay as they are (their UVs differ); stored normals are kept.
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
  as given (converted to str), with ``"weld": True`` when welded.

Every problem raises `LuxelError` with one line that starts with the path:
missing file, directory, unknown extension, a file trimesh cannot parse, a
file with no triangles, NaN/inf coordinates, out-of-range face indices; a
FIFO, device or other non-regular file is refused before it is opened.
trimesh is imported on first use, so ``import luxel`` stays fast. (trimesh's
own log records, tracebacks included, are kept off the terminal while it
parses: the LuxelError says what went wrong.)
"""

from __future__ import annotations

import io
import json
import logging
import os
import re
import warnings
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from luxel.errors import LuxelError
from luxel.geometry.formats import (_binary_ply_scene, _check_ply_lists, _obj_text, _off_text,
                                    _ply_polygon_faces, _read_bytes, decode_text)
from luxel.geometry.mesh import Mesh, concatenate

__all__ = ["load_mesh", "SUPPORTED_EXTENSIONS"]

#: File extensions `load_mesh` reads (compared case-insensitively).
SUPPORTED_EXTENSIONS = (".obj", ".ply", ".stl", ".off", ".gltf", ".glb")

_FORMAT_NAMES = {".obj": "OBJ", ".ply": "PLY", ".stl": "STL", ".off": "OFF",
                 ".gltf": "glTF", ".glb": "GLB"}
_MAX_REASON = 160


def load_mesh(path, weld=False) -> Mesh:
    """Load the mesh file at `path` (str or os.PathLike) as one `Mesh`.

    The format is chosen by the extension: .obj, .ply, .stl, .off, .gltf,
    .glb. ``weld=True`` computes normals over positions welded where equal (see
    the module docstring). Raises LuxelError (one line, starting with the path)
    on any problem.
    """
    label, file, parts = load_parts(path, weld=weld)
    meshes = [mesh for _, mesh, _ in parts]
    mesh = meshes[0] if len(meshes) == 1 else _concatenate(meshes)
    mesh.name = file.stem
    mesh.source = {"file": label, "weld": True} if weld else {"file": label}
    return mesh


def load_parts(path, weld=False, materials=False):
    """(label, Path, [(node name, Mesh, trimesh geometry)]): every triangle geometry of
    the file as a Mesh in the file's world space (moved by its scene-graph transform), in
    the scene graph's order. ``materials=True`` also reads the file's materials (OBJ's
    MTL and its images, glTF's), which trimesh keeps in ``geometry.visual.material``."""
    label, file = _check_path(path)
    ext = file.suffix.lower()
    fmt = _FORMAT_NAMES[ext]
    scene = _read_scene(label, file, ext, fmt, materials)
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
            faces = _ply_polygon_faces(geometry) if ext == ".ply" else None
            mesh = _to_mesh(geometry, trimesh, faces, weld)
            if not np.array_equal(transform, np.eye(4)):
                mesh = mesh.transformed(transform)
        except LuxelError as e:
            raise LuxelError(where + _strip_prefix(str(e))) from None
        meshes.append((node, mesh, geometry))
    return label, file, meshes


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


class _Resolver:
    """trimesh's FilePathResolver, with the text files it hands trimesh (an OBJ's MTL)
    decoded as `decode_text` does; made on first use (trimesh is imported lazily)."""

    _cls = None

    @classmethod
    def make(cls, file):
        if cls._cls is None:
            base = _trimesh().resolvers.FilePathResolver

            class Resolver(base):
                def get(self, name):
                    data = super().get(name)
                    if str(name).lower().endswith(".mtl") and isinstance(data, bytes):
                        data = decode_text(data).encode("utf-8")
                    return data

            cls._cls = Resolver
        return cls._cls(str(file))


@contextmanager
def _quiet_trimesh():
    """trimesh logs parse failures with their traceback (``log.warning(...,
    exc_info=True)``); with no handler configured Python prints those on stderr. A
    NullHandler on its logger while it parses keeps them off the terminal."""
    logger = logging.getLogger("trimesh")
    handler = logging.NullHandler()
    logger.addHandler(handler)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield
    finally:
        logger.removeHandler(handler)


def _read_scene(label: str, file: Path, ext: str, fmt: str, materials: bool = False):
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
    source = str(file)
    if ext in (".obj", ".off"):
        # luxel reads the text itself first (encoding, checks, n-gons) and hands
        # trimesh the result; the resolver finds what an OBJ refers to (its MTL).
        text = decode_text(_read_bytes(label, file))
        text = _obj_text(label, text) if ext == ".obj" else _off_text(text)
        source = io.BytesIO(text.encode("utf-8"))
        kwargs["resolver"] = _Resolver.make(file)
    if ext == ".obj" and not materials:
        # Mesh.load takes its materials from the scene, not from .mtl files;
        # OBJ UVs are kept without them.
        kwargs["skip_materials"] = True
    if ext == ".ply":
        _check_ply_lists(label, file)
    try:
        with _quiet_trimesh():
            return trimesh.load_scene(source, file_type=ext[1:], **kwargs)
    except Exception as e:       # trimesh raises anything from KeyError to IndexError
        error = e
    if ext == ".ply" and "unexpected length" in str(error):
        try:                     # lists of differing lengths: trimesh cannot, luxel can
            scene = _binary_ply_scene(file, trimesh)
        except (ValueError, KeyError, IndexError, TypeError) as e:
            error = e
        else:
            if scene is not None:
                return scene
    raise LuxelError(f"{label}: not a valid {fmt} file ({_reason(error, ext)})") from None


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


def _to_mesh(geometry, trimesh, faces=None, weld=False) -> Mesh:
    """A luxel Mesh (object space) from one trimesh.Trimesh (with `faces` instead of
    its own when given)."""
    positions = np.asarray(geometry.vertices)
    faces = np.asarray(geometry.faces) if faces is None else faces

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
            normals[bad] = _computed_normals(positions, faces, weld)[bad]
    elif weld:
        normals = _computed_normals(positions, faces, weld)
    return Mesh(positions, faces, normals, uvs)


def _computed_normals(positions, faces, weld):
    """luxel's area-weighted vertex normals; with `weld`, over the positions merged where
    they are equal, each vertex getting its merged position's normal."""
    if not weld:
        return Mesh(positions, faces).normals
    unique, inverse = np.unique(np.asarray(positions, dtype=np.float64), axis=0,
                                return_inverse=True)
    inverse = inverse.reshape(-1)
    return Mesh(unique, inverse[np.asarray(faces, dtype=np.int64)]).normals[inverse]


def _concatenate(meshes) -> Mesh:
    """One Mesh holding all of `meshes` (their normals already unit)."""
    positions, normals, uvs, faces = concatenate(
        [(m.positions, m.normals, m.uvs, m.faces) for m in meshes])
    return Mesh(positions, faces, normals, uvs)
