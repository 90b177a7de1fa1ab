"""The parts of mesh files that luxel reads itself, before trimesh parses them or where
trimesh cannot (luxel.geometry.io): text decoding (UTF-8, else Latin-1); OBJ's index 0
and n-gons, OFF's n-gons, rewritten as triangle lines; PLY's header, an ASCII face whose
list count disagrees with its line, a binary PLY whose faces differ in corner count, and
PLY n-gons from trimesh's raw face lists. Polygons are ear-clipped
(luxel.geometry.polygons), never fanned."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from luxel.errors import LuxelError
from luxel.geometry.polygons import ear_clip, triangulate


def decode_text(data: bytes) -> str:
    """A text file's bytes as str: UTF-8 (a byte-order mark dropped), else Latin-1, which
    decodes any bytes (the usual encoding of older exporters' comments and names)."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        return data.decode("latin-1")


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
