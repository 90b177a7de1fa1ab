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
from luxel.geometry.mesh import Mesh, concatenate
from luxel.geometry.polygons import ear_clip, triangulate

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


def decode_text(data: bytes) -> str:
    """A text file's bytes as str: UTF-8 (a byte-order mark dropped), else Latin-1, which
    decodes any bytes (the usual encoding of older exporters' comments and names)."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        return data.decode("latin-1")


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


def _read_bytes(label, file):
    try:
        return file.read_bytes()
    except OSError as e:
        raise LuxelError(f"{label}: cannot read ({e.strerror or type(e).__name__})") from None


# OBJ: a face line with an index 0 (of v, vt or vn); a face line with five or more
# corners; a vertex line's three coordinates.
_OBJ_ZERO = re.compile(r"^f[ \t](?:[^\n]*?[ \t/])?0(?=[ \t/]|$)", re.M)
_OBJ_NGON = re.compile(r"^f((?:[ \t]+[^ \t\n]+){5,})[ \t]*$", re.M)
_OBJ_VERTEX = re.compile(r"^v[ \t]+([^ \t\n]+)[ \t]+([^ \t\n]+)[ \t]+([^ \t\n]+)", re.M)


def _obj_text(label: str, text: str) -> str:
    """The OBJ text as trimesh should read it: an index 0 refused with its line, and
    every face with five or more corners ear-clipped into triangle lines (trimesh
    would fan it). Each corner keeps its own ``v/vt/vn`` token, so UVs and normals
    follow."""
    text = text.replace("\r\n", "\n").replace("\r", "\n")
    zero = _OBJ_ZERO.search(text)
    if zero:
        line = text.count("\n", 0, zero.start()) + 1
        face = text[zero.start():].split("\n", 1)[0].strip()
        face = face if len(face) <= 60 else face[:57] + "..."
        raise LuxelError(f"{label}:{line}: face {face!r} has index 0 (OBJ indices start at 1)")
    text = text.replace("\\\n", "")             # line continuations, as trimesh joins them
    ngons = list(_OBJ_NGON.finditer(text))
    if not ngons:
        return text
    rows = _OBJ_VERTEX.findall(text)
    try:
        positions = np.array(rows, dtype=np.float64).reshape(-1, 3)
    except ValueError:
        return text                             # trimesh will say what is wrong
    starts = np.array([m.start() for m in _OBJ_VERTEX.finditer(text)], dtype=np.int64)
    pieces, end = [], 0
    for m in ngons:
        tokens = m.group(1).split()
        try:
            index = np.array([int(t.split("/")[0]) for t in tokens], dtype=np.int64)
        except ValueError:
            continue
        # OBJ counts from 1; a negative index counts back from the vertices read so far
        index = np.where(index > 0, index - 1, np.searchsorted(starts, m.start()) + index)
        if index.min() < 0 or index.max() >= len(positions):
            continue                            # trimesh reports the bad index
        triangles = ear_clip(positions[index])
        pieces += [text[end:m.start()],
                   "\n".join("f " + " ".join(tokens[k] for k in t) for t in triangles)]
        end = m.end()
    return "".join(pieces) + text[end:]


def _off_text(text: str) -> str:
    """The OFF text with every face of five or more corners ear-clipped into triangles
    (trimesh would fan it), read the way trimesh reads it (comments stripped, the counts
    after the OFF keyword); unchanged when there are none or it is not well-formed."""
    lines = [line.split("#", 1)[0].strip() for line in text.splitlines()]
    lines = [line for line in lines if line]
    if not lines or lines[0].split()[0] not in ("OFF", "COFF"):
        return text
    rest = lines[0].split()[1:]
    body = ([" ".join(rest)] if rest else []) + lines[1:]
    try:
        vertex_count, face_count = (int(x) for x in body[0].split()[:2])
        vertices = np.array([line.split()[:3] for line in body[1:vertex_count + 1]],
                            dtype=np.float64).reshape(vertex_count, 3)
        faces = [line.split() for line in body[vertex_count + 1:vertex_count + 1 + face_count]]
        polygons = [[int(x) for x in f[1:int(f[0]) + 1]] for f in faces]
    except (ValueError, IndexError):
        return text
    if all(len(p) <= 4 for p in polygons):
        return text
    out = [lines[0].split()[0], ""]
    kept = []
    for f, poly in zip(faces, polygons):
        if len(poly) <= 4 or min(poly) < 0 or max(poly) >= vertex_count:
            kept.append(" ".join(f))
        else:
            kept += [f"3 {a} {b} {c}" for a, b, c in triangulate(vertices, [poly])]
    out[1] = f"{vertex_count} {len(kept)} 0"
    return "\n".join(out + body[1:vertex_count + 1] + kept + body[vertex_count + 1 + face_count:]) + "\n"


#: PLY property types as numpy codes.
_PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2",
              "int16": "i2", "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4",
              "uint": "u4", "uint32": "u4", "float": "f4", "float32": "f4",
              "double": "f8", "float64": "f8"}


def _ply_header(data: bytes):
    """(format, [(element, count, [(property, type, list item type or None)])], header
    line count, offset of the data) of a PLY file's bytes, types as numpy codes (a name
    numpy has no code for is kept as it is); None when there is no header."""
    end = data.find(b"end_header")
    if end < 0:
        return None
    lines = decode_text(data[:end]).splitlines()
    fmt, elements = None, []
    for line in lines:
        w = line.split()
        if w[:1] == ["format"] and len(w) > 1:
            fmt = w[1]
        elif w[:1] == ["element"] and len(w) > 2:
            try:
                elements.append((w[1], int(w[2]), []))
            except ValueError:
                return None
        elif w[:1] == ["property"] and elements and len(w) > 2:
            if w[1] == "list" and len(w) > 4:
                elements[-1][2].append((w[4], _PLY_TYPES.get(w[2], w[2]),
                                        _PLY_TYPES.get(w[3], w[3])))
            else:
                elements[-1][2].append((w[2], _PLY_TYPES.get(w[1], w[1]), None))
    newline = data.find(b"\n", end)
    return fmt, elements, len(lines) + 1, (newline + 1 if newline >= 0 else len(data))


def _check_ply_lists(label: str, file: Path):
    """An ASCII PLY face whose list count disagrees with the values on its line is
    refused (trimesh reads what is there and ignores the count). Binary PLY needs no
    check: a wrong count there misreads the rest, which trimesh reports."""
    data = _read_bytes(label, file)
    header = _ply_header(data)
    if header is None or header[0] != "ascii":
        return
    _, elements, header_lines, _ = header
    before = 0                                  # element lines before the faces
    for name, count, props in elements:
        lists = [p for p in props if p[2] is not None]
        if name == "face" and len(lists) == 1 and props[-1][2] is not None:
            break                               # one list, the last property: checkable
        before += count
    else:
        return
    scalars = len(props) - 1                    # values before the list's count
    lines = decode_text(data).splitlines()
    number = header_lines
    seen = 0
    for line in lines[header_lines:]:
        number += 1
        values = line.split()
        if not values:
            continue
        seen += 1
        if seen <= before:
            continue
        if seen > before + count:
            return
        try:
            corners = int(values[scalars])
        except (IndexError, ValueError):
            return                              # trimesh will say what is wrong
        if corners != len(values) - scalars - 1:
            raise LuxelError(f"{label}:{number}: face {seen - before - 1} says it has "
                             f"{corners} corners but lists {len(values) - scalars - 1}")


def _read_binary_ply(data: bytes):
    """{element: {property: array, or list of arrays for a list}} of a binary PLY, for
    one whose lists differ in length (mixed triangles, quads and n-gons, as Blender
    writes them), which trimesh 5.2 does not read. None when it is not binary; ValueError
    or KeyError when the file does not match its header."""
    header = _ply_header(data)
    if header is None:
        return None
    fmt, elements, _, body = header
    order = {"binary_little_endian": "<", "binary_big_endian": ">"}.get(fmt)
    if order is None:
        return None
    try:
        out, at = _read_elements(data, body, elements, order)
    except ValueError:           # np.frombuffer past the end
        at = len(data) + 1
    if at != len(data):
        raise ValueError("the file is shorter than its header says" if at > len(data) else
                         f"{len(data) - at} bytes after the data its header describes")
    return out


def _read_elements(data, body, elements, order):
    """({element: {property: values}}, the offset after them), reading from `body`."""
    out, at = {}, body
    for name, count, props in elements:
        if all(p[2] is None for p in props):
            dtype = np.dtype([(p[0], order + p[1]) for p in props])
            rows = np.frombuffer(data, dtype=dtype, count=count, offset=at)
            at += count * dtype.itemsize
            out[name] = {p[0]: rows[p[0]] for p in props}
            continue
        values = {p[0]: [] for p in props}
        for _ in range(count):
            for prop, kind, item in props:
                if item is None:
                    size = np.dtype(kind).itemsize
                    values[prop].append(np.frombuffer(data, order + kind, 1, at)[0])
                    at += size
                else:
                    n = int(np.frombuffer(data, order + kind, 1, at)[0])
                    at += np.dtype(kind).itemsize
                    values[prop].append(np.frombuffer(data, order + item, n, at))
                    at += n * np.dtype(item).itemsize
        out[name] = values
    return out, at


def _binary_ply_scene(file: Path, trimesh):
    """A trimesh Scene of one binary PLY with lists of differing lengths, read by
    `_read_binary_ply`: positions, the file's normals and UVs if it stores them, and the
    faces ear-clipped (see `luxel.geometry.polygons`). None when it is not such a file."""
    elements = _read_binary_ply(file.read_bytes())
    if not elements or "vertex" not in elements:
        return None
    vertex, face = elements["vertex"], elements.get("face") or {}
    positions = np.column_stack([vertex[k] for k in "xyz"]).astype(np.float64)
    polygons = next((face[k] for k in ("vertex_indices", "vertex_index") if k in face), [])
    kwargs = {}
    if all(k in vertex for k in ("nx", "ny", "nz")):
        kwargs["vertex_normals"] = np.column_stack([vertex[k] for k in ("nx", "ny", "nz")])
    for u, v in (("s", "t"), ("u", "v"), ("texture_u", "texture_v")):
        if u in vertex and v in vertex:
            kwargs["visual"] = trimesh.visual.TextureVisuals(uv=np.column_stack([vertex[u], vertex[v]]))
            break
    mesh = trimesh.Trimesh(positions, triangulate(positions, polygons), process=False, **kwargs)
    return trimesh.Scene(mesh)


def _ply_polygon_faces(geometry):
    """A PLY geometry's faces re-triangulated from the file's own polygons when it has
    faces of five or more corners (trimesh fans those), else None."""
    raw = (getattr(geometry, "metadata", None) or {}).get("_ply_raw") or {}
    data = (raw.get("face") or {}).get("data")
    polygons = None
    if isinstance(data, dict):
        polygons = next((data[k] for k in ("vertex_indices", "vertex_index") if k in data), None)
    elif isinstance(data, np.ndarray) and data.dtype.names:
        name = next((k for k in data.dtype.names if k in ("vertex_indices", "vertex_index")),
                    data.dtype.names[0])
        try:
            polygons = data[name]["f1"]
        except (ValueError, KeyError, IndexError):
            polygons = None
    if polygons is None:
        return None
    if isinstance(polygons, np.ndarray) and polygons.dtype != object:
        if polygons.ndim != 2 or polygons.shape[1] <= 4:
            return None
    elif all(len(p) <= 4 for p in polygons):
        return None
    vertices = raw.get("vertex", {}).get("length")
    if vertices != len(geometry.vertices):
        return None                             # trimesh re-indexed the vertices (UVs)
    return triangulate(geometry.vertices, polygons)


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
