"""Scene files: a whole `Scene` (cameras, lights, textures, materials, meshes, graph) in YAML.

JSON is valid YAML, so a ``.json`` file in the same structure is read as well, and
`save_scene` writes JSON when the file name ends in ``.json``. Reading uses only
PyYAML's safe machinery (no tag ever builds a Python object), and the whole document
is validated (pydantic models, unknown keys refused) before anything is built.

The format
----------
::

    camera:                      # one camera, or `cameras:` a mapping name -> camera
      type: perspective          # (default) or orthographic (with `height:` instead of fovy)
      eye: [0, 2, 8]
      target: [0, 0, 0]
      up: [0, 1, 0]              # default
      fovy_degrees: 45           # angles in scene files are always degrees (SPEC §1)
      near: 0.1
      far: 100
    ambient: [0.2, 0.2, 0.2]     # Ia, eq. (20): three numbers or one grey level
    background: [0, 0, 0]
    lights:
      - {type: point, position: [4, 5, 6], intensity: [1, 1, 1], d0: 1}
      - {type: point, position: [0, 3, 0], attenuation: [1, 0.1, 0.01]}   # instead of d0
      - {type: directional, direction: [0, -1, -1], intensity: 0.5}
      - {type: spot, position: [0, 4, 0], direction: [0, -1, 0], cutoff_degrees: 25, exponent: 8}
    textures:                    # images for materials (SPEC §5), shared by name
      wood: {file: img/wood.png}                         # relative to this file's folder
      board: {checker: {squares: 8, colors: [[1, 1, 1], [0, 0, 0]], texels_per_square: 8}}
      dots: {pixels: [[[1, 0, 0], [0, 1, 0]], [0.5, [0, 0, 1]]]}   # rows, top row first
    materials:
      red: {diffuse: [0.8, 0.1, 0.1], specular: 1, shininess: 64}      # ambient defaults to diffuse
      white: {ambient: 0.1, diffuse: 0.9, emission: [0, 0, 0]}
      floor:
        diffuse: 1                   # the texel colour multiplies ka and kd (modulate)
        texture: board               # a name from `textures:`
        texture_wrap: repeat         # repeat | clamp | mirror, or [s, t]: [repeat, clamp]
        texture_filter: trilinear    # nearest | bilinear | trilinear
        uv_scale: [4, 4]             # or one number; uv' = offset + R(rotation) S(scale) uv
        uv_offset: [0, 0]
        uv_rotation_degrees: 0
      glass: {diffuse: 0, specular: 0.5, shininess: 120, transparency: 0.9, ior: 1.5}
      mirror: {diffuse: 0.05, reflectivity: [0.9, 0.9, 0.9]}    # the ray tracer's keys
    meshes:
      ball: {primitive: sphere, radius: 1, slices: 48}   # the primitive's keyword arguments
      floor: {primitive: plane, width: 20, depth: 20}
      ground: {primitive: infinite_plane, normal: [0, 1, 0], offset: 0}   # no edges; planar uv
      bunny: {file: models/bunny.ply}                    # relative to this file's folder
      teapot: {file: luxel:teapot.obj, weld: true}       # shipped with luxel; normals welded
      tri: {positions: [[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces: [[0, 1, 2]]}  # + normals, uvs
    nodes:
      - {name: floor, mesh: floor, material: floor, transforms: [translate: [0, -1, 0]]}
      - name: pair
        material: red                # inherited by the children that name no material
        transforms:
          - rotate: {axis: y, degrees: 30}           # axis: x | y | z | [x, y, z]; about: optional
        children:
          - {mesh: ball, transforms: [translate: [-2, 0, 0]]}
          - name: big
            mesh: ball
            transforms:
              - scale: 2                             # or [sx, sy, sz]
              - scale: {factors: [1, 2, 1], about: [0, 1, 0]}   # with a fixed point
              - translate: [2, 0, 0]
              - matrix: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]  # rows
      - instance: big                # node `big` itself again (shared, not copied)
      - {name: big2, instance: big, transforms: [translate: [0, 3, 0]]}  # a new node over `big`

Transform order: a node's ``transforms`` list is the order in which the transforms are
applied to the object: the first entry acts first. So

    transforms: [scale: 2, translate: [1, 0, 0]]

is ``M = translate(1, 0, 0) @ scale(2)``: the origin goes to (1, 0, 0) and (1, 0, 0) to
(3, 0, 0), while ``[translate: [1, 0, 0], scale: 2]`` (``M = S @ T``) sends (1, 0, 0) to
(4, 0, 0). A child's world matrix is its parent's world matrix times its own:
``world(child) = world(parent) @ M(child)`` (SPEC §1).

Other rules:

- ``material:`` on a node is inherited by its descendants that give none; a top-level
  node without one gets ``Material()``. Meshes and materials are named once and may be
  used by any number of nodes (the same object is shared); so are textures, by any
  number of materials.
- ``file: luxel:NAME`` (a mesh or a texture) names a file that ships with luxel, in
  `luxel.data` (``lx.data.names()`` lists them: ``teapot.obj``, ``spot_triangulated.obj``,
  ``spot_texture.png``, ``bun_zipper_res2.ply``, ...), wherever luxel is installed. Any
  other ``file:`` is a path, relative to the scene file's folder unless absolute. The
  mesh's or texture's ``source["file"]`` is ``luxel:NAME`` as written, and `save_scene`
  writes it back so.
- A mesh from a file may add ``weld: true``: its normals are computed over positions
  welded where they are equal (`Mesh.load(path, weld=True)`), so seams of split vertices
  shade smooth.
- A texture is one of ``file:`` (an image `lx.Texture.load` reads: PNG, JPEG, ...),
  ``checker:`` (`lx.Texture.checker`'s arguments, all optional: ``squares`` 8,
  ``colors`` white and black, ``texels_per_square`` 8; ``checker: {}`` for all the
  defaults) or ``pixels:`` (rows of texels, the top row first as in an image file; a
  texel is [r, g, b], [r, g, b, a] or one grey level, in [0, 1]). The texture's ``name``
  is its key in ``textures:``.
- A material's texture keys are those of `Material` (``texture_wrap``,
  ``texture_filter``, ``uv_scale``, ``uv_offset``), with the rotation in degrees:
  ``uv_rotation_degrees``.
- ``reflectivity`` (kr) and ``transparency`` (kt), colours like ``diffuse`` (three
  numbers or one grey level, >= 0; default 0), and ``ior`` (the index of refraction
  inside the object, a number > 0; default 1) are the ray tracer's (SPEC §6:
  colour = local + kr · reflected + kt · refracted); the rasterizer ignores them.
- ``instance: <node name>`` reuses a named node (it must be the only node with that
  name). Alone in its entry, it *is* that node, placed a second time under this parent;
  with other keys (name, mesh, material, transforms, children) the entry is a new node
  that has the named one as its last child. A node that would contain itself is an
  error ("cycle").
- A single ``camera:`` becomes ``Scene.cameras["default"]``; with ``cameras:`` the first
  one listed is the default.
- Empty sections (``lights:`` with nothing after it) mean none.

Limits
------
A scene file is at most 64 MB (`MAX_SCENE_BYTES`; the environment variable
``LUXEL_MAX_SCENE_BYTES`` or ``load_scene(path, max_bytes=)`` sets another) and nests
lists and mappings at most 200 levels deep (`MAX_NESTING`); an inline face's vertex index
is at most 2^31 - 1; primitive counts are bounded by ``primitives.MAX_SEGMENTS``. Long
arrays of numbers are read without a YAML node per number (`_Arrays`), with the same
values and errors.

Errors
------
Every problem raises `LuxelError` with one line
``<file>:<line>:<column>: <path in document>: <what>``, line and column 1-based, of the
offending value (of the key, for unknown or conflicting keys; of the enclosing mapping,
for missing keys). The path is ``(document)`` for problems with the file as a whole. A
scene file that does not exist or cannot be read has no position: ``<file>: <what>``.
"""

import difflib
import inspect
import json
import math
import os
import re
import stat
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Literal, Optional, Union

import numpy as np
import yaml
from pydantic import (BaseModel, BeforeValidator, ConfigDict, Discriminator, Field, Strict,
                      Tag, ValidationError, create_model, model_validator)
from pydantic_core import PydanticCustomError

from .. import data
from .. import transforms as T
from ..errors import LuxelError
from ..geometry import Mesh, primitives
from ..image import atomic_write
from ..shading import textures as tx
from ..shading.textures import Texture
from .camera import Camera, OrthographicCamera
from .lights import LIGHT_TYPES
from .materials import Material
from .scene import Node, Scene

__all__ = ["load_scene", "save_scene"]

_MAX_VALUES = 20_000_000        # values after alias expansion (a "billion laughs" guard)
MAX_NESTING = 200               # levels of lists and mappings in a document
_MAX_FLOW_DEPTH, _MAX_INDENT, _MAX_COMPACT = 200, 2000, 200   # checked before parsing
_MAX_MESSAGE = 300              # characters of an error's "what" part
_TAG = "\x00"                   # prefix of union tags in pydantic's error locations


# ============================================================== YAML, with marks

# libyaml's parser and emitter when PyYAML has them (tens of times faster on big inline
# meshes); the safe constructor and representer, and so the results, are the same.
_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_SafeDumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


class _Loader(_SafeLoader):
    """Safe loading that also reads YAML 1.2 / JSON floats such as ``1e-3`` (YAML 1.1
    wants a dot) as numbers."""


class _Constructor(yaml.SafeLoader):
    """Builds scalars (and flattens merge keys) exactly as yaml.safe_load does."""


class _Dumper(_SafeDumper):
    """Safe dumping with the same float resolver (so '1e5' strings get quoted) and lists
    of scalars in flow style."""


_FLOAT_12 = re.compile(r"^[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)[eE][-+]?[0-9]+$")
for _cls in (_Loader, _Constructor, _Dumper):
    _cls.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+.0123456789"))


def _represent_list(dumper, data):
    flow = all(not isinstance(x, (list, tuple, dict)) for x in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_Dumper.add_representer(list, _represent_list)
_Dumper.add_representer(tuple, _represent_list)

_SEQ, _MAP = "tag:yaml.org,2002:seq", "tag:yaml.org,2002:map"
_MERGE = "tag:yaml.org,2002:merge"


def _path_str(path):
    """('nodes', 2, 'transforms', 0) -> 'nodes[2].transforms[0]' (long keys and long
    paths shortened in the middle)."""
    out = ""
    for p in path:
        if isinstance(p, int):
            out += f"[{p}]"
        elif re.fullmatch(r"[A-Za-z_][\w-]{0,39}", p):
            out += f".{p}" if out else p
        else:
            out += f"[{_shorten(json.dumps(p, ensure_ascii=False), 42)}]"
    return _shorten(out, 120) if out else "(document)"


def _got(v):
    """A value as an error message shows it (YAML spelling)."""
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return repr(v if len(v) <= 40 else v[:37] + "...")
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return f"a list of {len(v)}" if v else "an empty list"
    if isinstance(v, dict):
        return "a mapping" if v else "an empty mapping"
    return f"{type(v).__name__} {str(v)[:40]}"


def _suggest(word, choices, listed=True):
    """'; did you mean 'x'?' (or the list of choices) for a misspelt name."""
    choices = [c for c in choices if isinstance(c, str)]
    match = difflib.get_close_matches(str(word), choices, n=1, cutoff=0.6)
    if match:
        return f"; did you mean {match[0]!r}?"
    if listed and choices:
        shown = ", ".join(choices[:12]) + (", ..." if len(choices) > 12 else "")
        return f" (expected one of: {shown})"
    return ""


class _Place:
    """A 0-based line and column in the file's own text (a YAML mark mapped back through
    the arrays `_Arrays` cut out before parsing)."""

    def __init__(self, line, column):
        self.line, self.column = line, column


class _Document:
    """A composed YAML node tree with its file name: finds the line and column of any
    path in the document and makes the one-line errors. ``arrays``: the `_Arrays` the
    tree was parsed with (its marks are in the shortened text), or None."""

    def __init__(self, label, root, arrays=None):
        self.label = label
        self.root = root
        self.arrays = arrays

    def place(self, mark):
        """The mark's line and column in the file itself."""
        if self.arrays is None or isinstance(mark, _Place):
            return mark
        return self.arrays.place(self.arrays.original(mark.index))

    def locate(self, path, key=False):
        """(place, depth): where the node at `path` starts (its key, with key=True);
        depth < len(path) when the document stops short of the full path."""
        node = self.root
        for depth, p in enumerate(path):
            found = None
            if isinstance(node, yaml.MappingNode) and isinstance(p, str):
                for k, v in reversed(node.value):       # the last of equal keys wins
                    if isinstance(k, yaml.ScalarNode) and k.tag != _MERGE and k.value == p:
                        found = k, v
                        break
            elif (isinstance(node, yaml.SequenceNode) and isinstance(p, int)
                  and 0 <= p < len(node.value)):
                found = None, node.value[p]
            elif self.arrays is not None and self.arrays.holds(node):
                index, inner = self.arrays.element(node.value, path[depth:])
                return self.arrays.place(index), depth + inner
            if found is None:
                return self.place(node.start_mark), depth
            if key and depth == len(path) - 1 and found[0] is not None:
                return self.place(found[0].start_mark), len(path)
            node = found[1]
        return self.place(node.start_mark), len(path)

    def has(self, path):
        return self.locate(path)[1] == len(path)

    def at_mark(self, mark, path, message):
        mark = self.place(mark)
        return LuxelError(f"{self.label}:{mark.line + 1}:{mark.column + 1}: "
                          f"{_path_str(path)}: {_shorten(message, _MAX_MESSAGE)}")

    def error(self, path, message, key=False):
        mark, depth = self.locate(tuple(path), key)
        return self.at_mark(mark, tuple(path)[:depth], message)


class _Fallback(Exception):
    """A cut-out array turned out not to be a plain YAML value (in a quoted or block
    scalar, a key...): the file is parsed again as it is."""


class _Numbers:
    """A cut-out array, parsed when it is needed (`_prepare`): into numpy for the fields
    that take arrays, or into the Python lists YAML would have made."""

    def __init__(self, arrays, placeholder):
        self.arrays, self.placeholder = arrays, placeholder

    def tolist(self):
        return self.arrays.parse(self.placeholder)


class _Arrays:
    """Large arrays of numbers, cut out of the text before YAML parses it: libyaml makes
    a Python node with two marks per number (about 10 µs each), so a 7 MB inline mesh took
    over 10 s to parse. Each array is read by ``json`` instead (its numbers are JSON
    numbers, which YAML reads as the same ints and floats) and replaced by one plain
    scalar, a placeholder; marks in the shortened text map back to the file's own lines
    and columns, and a path into an array to the element's own position.

    Two spellings are cut out: a flow sequence ``[[0, 1, 2], ...]`` of at least
    MIN_CHARS characters (JSON's, or YAML's flow style, over any number of lines), and a
    block sequence of at least MIN_ROWS rows ``- [0, 1, 2]`` under a ``key:`` line (what
    `save_scene` writes). Anything else, or any doubt, is left to YAML."""

    MIN_CHARS = 2048
    MIN_ROWS = 64
    _START = re.compile(r"\[[\s\[]*-?[0-9]")
    _NUMERIC = re.compile(r"[-+0-9.eE,\s\[\]]*")
    _ROWS = re.compile(
        r"^(?P<key>[ ]*(?:-[ ]+)*)[A-Za-z_][\w-]*:[ \t]*\n"
        r"(?P<rows>(?P<indent>[ ]*)-[ ]+\[[-+0-9.eE, \t\[\]]*\][ \t]*(?:\n|\Z)"
        r"(?:(?P=indent)-[ ]+\[[-+0-9.eE, \t\[\]]*\][ \t]*(?:\n|\Z))*)", re.M)
    _NEXT = re.compile(r"(?:[ \t]*(?:#[^\n]*)?\n)*([ ]*)(\S?)")

    def __init__(self, text):
        self.text = text
        self.prefix = "__luxel_array_"
        while self.prefix in text:
            self.prefix += "_"
        self.values = {}      # placeholder -> (value, number count)
        self.spans = []       # (new start, new end, old start, old end, placeholder, rows)
        self.new_starts = []
        self._lines = None

    # --- cutting
    def _flow(self):
        """(old start, old end, None) of each long, balanced flow array of numbers (whether
        they are all JSON numbers, which YAML reads as the same values, is up to `parse`)."""
        text, pos = self.text, 0
        while True:
            m = self._START.search(text, pos)
            if m is None:
                return
            start = m.start()
            end = self._NUMERIC.match(text, start).end()
            pos = end
            while end > start and text[end - 1] != "]":
                end -= 1
            if end - start < self.MIN_CHARS:
                continue
            # the run's first bracket must close at its end (else: part of a larger array)
            depth = text.count("[", start, end) - text.count("]", start, end)
            if depth != 0:
                continue
            yield start, end, None

    def _block(self):
        """(old start, old end, (row starts, key column, row ends)) of each long block
        sequence of rows of numbers."""
        text = self.text
        if not re.search(r"^[ ]*-[ ]+\[", text, re.M):
            return
        for m in self._ROWS.finditer(text):
            rows = m.group("rows")
            key_column = len(m.group("key"))
            indent = len(m.group("indent"))
            if rows.count("\n") + 1 < self.MIN_ROWS or indent < key_column:
                continue
            after = self._NEXT.match(text, m.end("rows"))
            next_indent, next_char = len(after.group(1)), after.group(2)
            if next_char and (next_indent > key_column
                              or (next_indent == indent and next_char == "-")):
                continue                       # the sequence goes on, or YAML would object
            start, end = m.start("rows"), m.start("rows") + len(rows.rstrip("\n"))
            starts, ends, at = [], [], start
            for line in rows.rstrip("\n").split("\n"):
                starts.append(at + line.index("["))
                ends.append(at + len(line))
                at += len(line) + 1
            yield start, end, (starts, key_column, ends)

    def parse(self, placeholder):
        """The Python lists an array stands for (JSON's numbers are YAML's ints and floats);
        _Fallback when the text is not JSON after all."""
        _, _, start, end, _, rows = next(s for s in self.spans if s[4] == placeholder)
        if rows is None:
            part = self.text[start:end]
        else:
            part = "[" + ",".join(self.text[a:b] for a, b in zip(rows[0], rows[2])) + "]"
        try:
            return json.loads(part)
        except (ValueError, RecursionError):
            raise _Fallback() from None

    def cut(self):
        """The text with the arrays replaced by placeholders (the text itself when there
        are none)."""
        found = sorted(list(self._flow()) + list(self._block()), key=lambda f: f[0])
        pieces, at, new_at = [], 0, 0
        for start, end, rows in found:
            if start < at:
                continue                             # inside an array already cut
            placeholder = f"{self.prefix}{len(self.values)}"
            if rows is not None:                     # the block's own line, indented
                replacement = " " * (rows[1] + 1) + placeholder
            else:
                replacement = placeholder
            pieces.append(self.text[at:start])
            new_at += start - at
            self.spans.append((new_at, new_at + len(replacement), start, end, placeholder,
                               rows))
            self.new_starts.append(new_at)
            pieces.append(replacement)
            new_at += len(replacement)
            at = end
            flat = self.text.count(",", start, end) + 1
            self.values[placeholder] = (_Numbers(self, placeholder), flat)
        pieces.append(self.text[at:])
        return "".join(pieces) if self.spans else self.text

    # --- reading
    def scalar(self, node):
        """The array a placeholder node stands for (and its number count), or None for an
        ordinary scalar; _Fallback when a placeholder is used in a way YAML would not
        read as that array."""
        value = node.value
        if not value.startswith(self.prefix[:14]) or self.prefix not in value:
            return None
        entry = self.values.get(value)
        if entry is None or node.style not in (None, "") or node.tag != "tag:yaml.org,2002:str":
            raise _Fallback()
        return entry

    def check_string(self, value):
        if isinstance(value, str) and self.prefix in value:
            raise _Fallback()

    def holds(self, node):
        return isinstance(node, yaml.ScalarNode) and node.value in self.values

    # --- positions
    def original(self, index):
        """The index in the file's text of index ``index`` in the shortened text."""
        import bisect

        i = bisect.bisect_right(self.new_starts, index) - 1
        if i < 0:
            return index
        new_start, new_end, old_start, old_end, _, rows = self.spans[i]
        if index < new_end:
            return old_start if rows is None else rows[0][0]
        return old_end + (index - new_end)

    def place(self, index):
        import bisect

        if self._lines is None:
            self._lines = [m.end() for m in re.finditer("\n", self.text)]
        line = bisect.bisect_right(self._lines, index)
        return _Place(line, index - (self._lines[line - 1] if line else 0))

    _BRACKETS = re.compile(r"[\[\],]")

    def _item(self, start, end, p):
        """Where item p of the flow sequence at ``start`` begins, or None."""
        i = start + 1
        if p > 0:
            level, count, i = 0, 0, None
            for m in self._BRACKETS.finditer(self.text, start, end):
                c = m.group()
                if c == "[":
                    level += 1
                elif c == "]":
                    level -= 1
                    if level == 0:
                        return None
                elif level == 1:
                    count += 1
                    if count == p:
                        i = m.end()
                        break
            if i is None:
                return None
        while i < end and self.text[i].isspace():
            i += 1
        return None if i >= end or self.text[i] == "]" else i

    def element(self, placeholder, path):
        """(index in the file, how many entries of ``path`` it follows) of an element of
        the array a placeholder stands for."""
        _, _, start, end, _, rows = next(s for s in self.spans if s[4] == placeholder)
        depth = 0
        if rows is not None:
            if not path or not isinstance(path[0], int) or not 0 <= path[0] < len(rows[0]):
                return rows[0][0], 0
            start, depth = rows[0][path[0]], 1
        for p in path[depth:]:
            if not isinstance(p, int) or p < 0 or self.text[start] != "[":
                break
            i = self._item(start, end, p)
            if i is None:
                break
            start, depth = i, depth + 1
        return start, depth


def _line_col(text, index):
    """1-based (line, column) of character `index` in `text`."""
    line = text.count("\n", 0, index) + 1
    return line, index - (text.rfind("\n", 0, index) + 1) + 1


#: The largest scene file read, in bytes (a 64 MB file of inline arrays loads in ~20 s);
#: the environment variable LUXEL_MAX_SCENE_BYTES or load_scene(max_bytes=) sets another.
MAX_SCENE_BYTES = 64 << 20


def max_scene_bytes():
    """MAX_SCENE_BYTES, or LUXEL_MAX_SCENE_BYTES when that is set (a whole number)."""
    value = os.environ.get("LUXEL_MAX_SCENE_BYTES")
    if value is None:
        return MAX_SCENE_BYTES
    try:
        limit = int(value)
    except ValueError:
        limit = -1
    if limit < 1:
        raise LuxelError(f"LUXEL_MAX_SCENE_BYTES must be a whole number of bytes >= 1, got "
                         f"{_got(value)}")
    return limit


def _shorten(text, limit=160):
    """``text`` on one line and at most ``limit`` characters (cut in the middle)."""
    text = str(text)
    if any(c in text for c in "\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"):
        text = " ".join(text.split())
    if len(text) <= limit:
        return text
    half = (limit - 5) // 2
    return f"{text[:half]} ... {text[-half:]}"


def _read_text(file, max_bytes=None):
    """The scene file's text, or LuxelError (missing, unreadable, not a regular file, larger
    than the limit, not UTF-8)."""
    label = _shorten(file)
    limit = max_scene_bytes() if max_bytes is None else max_bytes
    try:
        info = os.stat(file)
        if stat.S_ISDIR(info.st_mode):
            raise IsADirectoryError()
        if not stat.S_ISREG(info.st_mode):
            raise LuxelError(f"{label}: not a regular file (a FIFO, device or "
                             f"socket), so not a scene file")
        if info.st_size > limit:
            raise LuxelError(f"{label}: the file is {info.st_size:,} bytes, more than the "
                             f"limit of {limit:,} for a scene file (set LUXEL_MAX_SCENE_BYTES "
                             f"to allow more)")
        data = Path(file).read_bytes()
    except FileNotFoundError:
        raise LuxelError(f"{label}: no such scene file") from None
    except IsADirectoryError:
        raise LuxelError(f"{label}: is a directory, not a scene file") from None
    except OSError as e:
        raise LuxelError(f"{label}: cannot read ({e.strerror or type(e).__name__})") from None
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        start = e.start
        line = data.count(b"\n", 0, start) + 1
        line_start = data.rfind(b"\n", 0, start) + 1
        col = len(data[line_start:start].decode("utf-8", errors="replace")) + 1
        raise LuxelError(f"{label}:{line}:{col}: (document): not UTF-8 text "
                         f"(byte 0x{data[start]:02x})") from None


#: Parser contexts with an opening token that must be closed: when YAML finds the file
#: going wrong on a later line, the fault is the opener that was never closed.
_OPENERS = ("while parsing a flow", "while scanning a quoted scalar",
            "while scanning a double-quoted scalar", "while scanning a single-quoted scalar")


def _check_nesting(label, text):
    """Refuse, before parsing, text that could nest deeper than libyaml's recursive
    composer can go (it crashes the process at some 30,000 levels): more than
    _MAX_FLOW_DEPTH open brackets, lines indented over _MAX_INDENT columns or over
    _MAX_COMPACT '- ' or '? ' entries on one line. (MAX_NESTING, the limit for any
    document, is checked exactly while converting.)"""
    def fail(index, what):
        line, col = _line_col(text, index)
        raise LuxelError(f"{label}:{line}:{col}: (document): {what}")

    if text.count("[") + text.count("{") > _MAX_FLOW_DEPTH:
        codes = np.frombuffer(text.encode("utf-32-le"), dtype=np.uint32)
        step = (np.isin(codes, (ord("["), ord("{"))).astype(np.int32)
                - np.isin(codes, (ord("]"), ord("}"))))
        depth = np.cumsum(step)
        if len(depth) and depth.max() > _MAX_FLOW_DEPTH:
            fail(int(np.argmax(depth > _MAX_FLOW_DEPTH)),
                 f"brackets are nested more than {_MAX_FLOW_DEPTH} levels deep")
    m = re.search(r"^[ ]{%d}" % (_MAX_INDENT + 1), text, re.M)
    if m:
        fail(m.start(), f"a line is indented more than {_MAX_INDENT} columns")
    m = re.search(r"(?:[-?][ \t]+){%d}" % (_MAX_COMPACT + 1), text)
    if m:
        fail(m.start(), f"more than {_MAX_COMPACT} nested '-' or '?' entries on one line")


def _syntax_error(label, e):
    """A located LuxelError for a YAML syntax error: at the offending token, which for a
    bracket or quote never closed is where it opens, not where YAML noticed."""
    problem, context = e.problem_mark, e.context_mark
    what = " ".join(str(e.problem or e.context or "syntax error").split())
    what = what[4:] if what.startswith("but ") else what
    ctx = " ".join((e.context or "").split())
    if (problem is not None and context is not None and e.problem
            and ctx.startswith(_OPENERS) and problem.line > context.line):
        thing = ctx.split(" ", 2)[2]                          # 'a flow sequence', ...
        thing = "this " + thing.split(" ", 1)[1] if thing.startswith("a ") else thing
        where = f"line {problem.line + 1}, column {problem.column + 1}"
        if what.startswith("found unexpected end of stream"):
            what = "found the end of the file"
            where = ""
        detail = f"{what} at {where}" if where else what
        return LuxelError(f"{label}:{context.line + 1}:{context.column + 1}: (document): not "
                          f"valid YAML: {thing} is never closed ({detail})")
    mark = problem or context
    if e.context and e.problem and context is not None and context is not mark:
        what += f" ({ctx}, at line {context.line + 1}, column {context.column + 1})"
    line, col = (mark.line + 1, mark.column + 1) if mark is not None else (1, 1)
    return LuxelError(f"{label}:{line}:{col}: (document): not valid YAML: {what}")


def _compose(label, text):
    """The YAML node tree (None for an empty document), or a located LuxelError."""
    if text.lstrip()[:1] in ("{", "["):
        # JSON may indent with tabs, which YAML refuses; one space for one tab keeps
        # every column (a literal tab inside a JSON string is invalid JSON anyway).
        text = text.replace("\t", " ")
    try:
        return yaml.compose(text, Loader=_Loader)
    except yaml.MarkedYAMLError as e:
        raise _syntax_error(label, e) from None
    except yaml.reader.ReaderError as e:
        line, col = _line_col(text, e.position)
        c = e.character if isinstance(e.character, int) else ord(str(e.character)[:1] or "?")
        raise LuxelError(f"{label}:{line}:{col}: (document): not valid YAML: the control "
                         f"character U+{c:04X} is not allowed") from None
    except yaml.YAMLError as e:
        raise LuxelError(f"{label}:1:1: (document): not valid YAML: "
                         f"{' '.join(str(e).split())}") from None


class _Python:
    """Python data from a composed node tree, with SafeLoader's scalar rules. Refuses
    tags other than the standard ones, non-string and duplicate keys, recursive
    aliases, and documents that expand to more than _MAX_VALUES values."""

    def __init__(self, doc):
        self.doc = doc
        self.loader = _Constructor("")
        self.memo, self.sizes, self.active = {}, {}, set()

    def _tag_error(self, node, path):
        tag = node.tag.replace("tag:yaml.org,2002:", "!!")
        return self.doc.at_mark(node.start_mark, path, f"unsupported YAML tag {tag!r}")

    def convert(self, node, path=()):
        if isinstance(node, yaml.ScalarNode):
            arrays = self.doc.arrays
            if arrays is not None:
                entry = arrays.scalar(node)
                if entry is not None:                 # an array cut out before parsing
                    self.sizes[id(node)] = entry[1]
                    return entry[0]
            try:
                value = self.loader.construct_object(node, deep=True)
            except yaml.constructor.ConstructorError:
                raise self._tag_error(node, path) from None
            if arrays is not None:
                arrays.check_string(value)
            self.sizes[id(node)] = 1
            return value
        key = id(node)
        if key in self.memo:
            return self.memo[key]
        if len(path) >= MAX_NESTING:
            raise self.doc.at_mark(node.start_mark, path, f"lists and mappings are nested "
                                   f"more than {MAX_NESTING} levels deep")
        if key in self.active:
            raise self.doc.at_mark(node.start_mark, path,
                                   "recursive YAML alias (an anchor used inside itself)")
        self.active.add(key)
        size = 1
        if isinstance(node, yaml.SequenceNode):
            if node.tag != _SEQ:
                raise self._tag_error(node, path)
            value = []
            for i, child in enumerate(node.value):
                value.append(self.convert(child, path + (i,)))
                size += self.sizes[id(child)]
        else:
            if node.tag != _MAP:
                raise self._tag_error(node, path)
            seen = {}
            for k, _ in node.value:
                if isinstance(k, yaml.ScalarNode) and k.tag == _MERGE:
                    continue
                name = self._key(k, path)
                if name in seen:
                    raise self.doc.at_mark(k.start_mark, path + (name,),
                                           f"duplicate key {name!r} (first given at line "
                                           f"{self.doc.place(seen[name]).line + 1})")
                seen[name] = k.start_mark
            try:
                self.loader.flatten_mapping(node)           # '<<' merge keys
            except yaml.constructor.ConstructorError as e:
                raise self.doc.at_mark(e.problem_mark or node.start_mark, path,
                                       f"bad merge key: {e.problem}") from None
            value = {}
            for k, v in node.value:
                name = self._key(k, path)
                value[name] = self.convert(v, path + (name,))
                size += self.sizes[id(v)]
        self.active.discard(key)
        if size > _MAX_VALUES:
            raise self.doc.at_mark(node.start_mark, path, f"the document expands to more than "
                                   f"{_MAX_VALUES:,} values (through aliases)")
        self.memo[key], self.sizes[key] = value, size
        return value

    def _key(self, k, path):
        if self.doc.arrays is not None and self.doc.arrays.holds(k):
            raise _Fallback()                          # a cut-out array as a key
        if not isinstance(k, yaml.ScalarNode):
            raise self.doc.at_mark(k.start_mark, path, "mapping keys must be plain names, "
                                   "got a list or mapping")
        name = self.convert(k, path)
        if not isinstance(name, str):
            raise self.doc.at_mark(k.start_mark, path, f"mapping keys must be names, got "
                                   f"{_got(name)} (quote it to make it a name)")
        return name


# ======================================================== the schema (pydantic)

class _Spec(BaseModel):
    """Base of every mapping in the file: unknown keys are refused with a suggestion."""

    model_config = ConfigDict(extra="forbid", defer_build=True)

    @model_validator(mode="before")
    @classmethod
    def _known_keys(cls, data):
        if isinstance(data, dict):
            for key in data:
                if key not in cls.model_fields:
                    raise PydanticCustomError("unknown_key", "unknown key", {
                        "key": key, "allowed": "\n".join(cls.model_fields)})
        return data


def _fail(message):
    return PydanticCustomError("message", "{message}", {"message": message})


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _num(**constraints):
    return Annotated[float, Strict(), Field(allow_inf_nan=False, **constraints)]


_Num = _num()
_Int = Annotated[int, Strict()]
_Bool = Annotated[bool, Strict()]
_Str = Annotated[str, Strict()]


def _seq(n, element=_Num, scalar=False, what="numbers"):
    """A list of exactly n elements (a tuple after validation); with scalar=True a single
    number stands for n equal ones."""

    def check(v):
        if scalar and _is_number(v):
            return [v] * n
        if not isinstance(v, (list, tuple)):
            alt = "a number or " if scalar else ""
            raise _fail(f"expected {alt}a list of {n} {what}, got {_got(v)}")
        if len(v) != n:
            raise _fail(f"expected {n} {what}, got {len(v)}")
        return v

    return Annotated[tuple[(element,) * n], BeforeValidator(check)]


_Vec3 = _seq(3)
_Colour = _seq(3, _num(ge=0), scalar=True)
_Factors = _seq(3, scalar=True)
_Mat4 = _seq(4, _seq(4), what="rows of 4 numbers")


def _tagged(members, kind, discriminate):
    """A discriminated union; `discriminate(value)` returns a member's tag or None (which
    becomes a 'choice' error explained by _choice_error)."""
    union = Union[tuple(Annotated[m, Tag(_TAG + t)] for t, m in members.items())]

    def pick(v):
        t = discriminate(v)
        return None if t is None else _TAG + t

    return Annotated[union, Discriminator(pick, custom_error_type="choice:" + kind,
                                          custom_error_message="invalid choice")]


# --- cameras
class _Perspective(_Spec):
    type: Literal["perspective"] = "perspective"
    eye: _Vec3
    target: _Vec3
    up: Optional[_Vec3] = None
    fovy_degrees: Optional[_num(gt=0, lt=180)] = None
    near: Optional[_num(gt=0)] = None
    far: Optional[_Num] = None


class _Orthographic(_Spec):
    type: Literal["orthographic"]
    eye: _Vec3
    target: _Vec3
    up: Optional[_Vec3] = None
    height: Optional[_num(gt=0)] = None
    near: Optional[_num(gt=0)] = None
    far: Optional[_Num] = None


_CAMERAS = {"perspective": (_Perspective, Camera),
            "orthographic": (_Orthographic, OrthographicCamera)}


def _camera_tag(v):
    if isinstance(v, dict):
        t = v.get("type", "perspective")
        return t if isinstance(t, str) and t in _CAMERAS else None
    return None


_CameraSpec = _tagged({t: s for t, (s, _) in _CAMERAS.items()}, "camera", _camera_tag)


# --- lights (the classes come from LIGHT_TYPES by name)
class _Point(_Spec):
    type: Literal["point"]
    position: _Vec3
    intensity: Optional[_Colour] = None
    d0: Optional[_num(gt=0)] = None
    attenuation: Optional[_seq(3, _num(ge=0))] = None


class _Directional(_Spec):
    type: Literal["directional"]
    direction: _Vec3
    intensity: Optional[_Colour] = None


class _Spot(_Spec):
    type: Literal["spot"]
    position: _Vec3
    direction: _Vec3
    intensity: Optional[_Colour] = None
    cutoff_degrees: Optional[_num(gt=0, le=90)] = None
    exponent: Optional[_num(ge=0, le=128)] = None
    d0: Optional[_num(gt=0)] = None
    attenuation: Optional[_seq(3, _num(ge=0))] = None


_LIGHT_SPECS = {name: spec for name, spec in
                (("point", _Point), ("directional", _Directional), ("spot", _Spot))
                if name in LIGHT_TYPES}


def _light_tag(v):
    if isinstance(v, dict):
        t = v.get("type")
        return t if isinstance(t, str) and t in _LIGHT_SPECS else None
    return None


_LightSpec = _tagged(_LIGHT_SPECS, "light", _light_tag)


# --- textures
def _texel(v):
    """A texel or checker colour: 3 (RGB) or 4 (RGBA) numbers, or one grey level."""
    if _is_number(v):
        return [v] * 3
    if not isinstance(v, (list, tuple)):
        raise _fail(f"expected a number (grey) or a list of 3 (RGB) or 4 (RGBA) numbers, "
                    f"got {_got(v)}")
    if len(v) not in (3, 4):
        raise _fail(f"expected 3 (RGB) or 4 (RGBA) numbers, got {len(v)}")
    return v


_Texel = Annotated[tuple[_num(ge=0, le=1), ...], BeforeValidator(_texel)]


_Count = Annotated[int, Strict(), Field(ge=1)]
_TwoColours = _seq(2, _Texel, what="colours")


class _CheckerArgs(_Spec):
    squares: Optional[_Count] = None
    colors: Optional[_TwoColours] = None
    texels_per_square: Optional[_Count] = None


def _checker_args(v):
    return {} if v is None else v            # `checker:` alone: all the defaults


class _FileTexture(_Spec):
    file: Annotated[str, Strict(), Field(min_length=1)]


class _CheckerTexture(_Spec):
    checker: Annotated[_CheckerArgs, BeforeValidator(_checker_args)]


def _non_empty(what):
    def check(v):
        if isinstance(v, list) and not v:
            raise _fail(f"expected {what}, got an empty list")
        return v

    return BeforeValidator(check)


class _InlineTexture(_Spec):
    pixels: Annotated[list[Annotated[list[_Texel], _non_empty("a row of texels")]],
                      _non_empty("rows of texels")]


_TEXTURE_KINDS = ("file", "checker", "pixels")


def _texture_tag(v):
    if not isinstance(v, dict):
        return None
    kinds = [k for k in _TEXTURE_KINDS if k in v]
    return kinds[0] if len(kinds) == 1 else None


_TextureSpec = _tagged({"file": _FileTexture, "checker": _CheckerTexture,
                        "pixels": _InlineTexture}, "texture", _texture_tag)


# --- materials
def _named_choice(what, choices):
    """A string that must be one of `choices` (a registry), with did-you-mean."""

    def check(v):
        if not isinstance(v, str):
            raise _fail(f"expected a {what} ({', '.join(choices)}), got {_got(v)}")
        if v not in choices:
            raise _fail(f"unknown {what} {v!r}{_suggest(v, list(choices))}")
        return v

    return Annotated[str, BeforeValidator(check)]


def _wrap_pair(v):
    if isinstance(v, str):
        return [v, v]
    if isinstance(v, (list, tuple)):
        if len(v) != 2:
            raise _fail(f"expected 2 wrap modes (s, t), got {len(v)}")
        return v
    raise _fail(f"expected a wrap mode ({', '.join(tx.WRAP_MODES)}) or a list of 2 (s, t), "
                f"got {_got(v)}")


_WrapMode = _named_choice("wrap mode", tx.WRAP_MODES)
_WrapModes = Annotated[tuple[_WrapMode, _WrapMode], BeforeValidator(_wrap_pair)]   # (s, t)
_Filter = _named_choice("texture filter", tx.FILTERS)


class _MaterialSpec(_Spec):
    ambient: Optional[_Colour] = None
    diffuse: Optional[_Colour] = None
    specular: Optional[_Colour] = None
    shininess: Optional[_num(ge=0)] = None
    emission: Optional[_Colour] = None
    texture: Optional[_Str] = None
    texture_wrap: Optional[_WrapModes] = None
    texture_filter: Optional[_Filter] = None
    uv_scale: Optional[_seq(2, scalar=True)] = None
    uv_offset: Optional[_seq(2)] = None
    uv_rotation_degrees: Optional[_Num] = None
    reflectivity: Optional[_Colour] = None          # kr, the ray tracer's (SPEC §6)
    transparency: Optional[_Colour] = None          # kt
    ior: Optional[_num(gt=0)] = None


# --- meshes
def _primitive_spec(name):
    """A model of primitives.<name>'s keyword parameters, typed by their defaults."""
    fields = {"primitive": (Literal[name], ...)}
    for p in inspect.signature(getattr(primitives, name)).parameters.values():
        d = p.default
        kind = (_Bool if isinstance(d, bool) else _Int if isinstance(d, int)
                else _Vec3 if isinstance(d, tuple) else _Num)
        fields[p.name] = (kind, ...) if d is inspect.Parameter.empty else (Optional[kind], None)
    return create_model(f"_{name.title()}Spec", __base__=_Spec, **fields)


_PRIMITIVES = {name: _primitive_spec(name) for name in primitives.__all__}


class _FileMesh(_Spec):
    file: Annotated[str, Strict(), Field(min_length=1)]
    weld: Optional[Annotated[bool, Strict()]] = None


MAX_VERTEX_INDEX = 2**31 - 1       # an inline face's vertex index (the kernels' int32)
_Face = _seq(3, Annotated[int, Strict(), Field(ge=0, le=MAX_VERTEX_INDEX)],
             what="vertex indices")


class _InlineMesh(_Spec):
    positions: list[_Vec3]
    faces: list[_Face]
    normals: Optional[list[_Vec3]] = None
    uvs: Optional[list[_seq(2)]] = None


_MESH_KINDS = ("primitive", "file", "positions")


def _mesh_tag(v):
    if not isinstance(v, dict):
        return None
    kinds = [k for k in _MESH_KINDS if k in v]
    if len(kinds) != 1:
        return None
    if kinds[0] == "primitive":
        p = v["primitive"]
        return "primitive:" + p if isinstance(p, str) and p in _PRIMITIVES else None
    return kinds[0]


_MeshSpec = _tagged({**{"primitive:" + n: s for n, s in _PRIMITIVES.items()},
                     "file": _FileMesh, "positions": _InlineMesh}, "mesh", _mesh_tag)


# --- transforms
def _axis(v):
    if isinstance(v, str):
        if v in ("x", "y", "z"):
            return [float(v == "x"), float(v == "y"), float(v == "z")]
        raise _fail(f"expected x, y, z or a list of 3 numbers, got {_got(v)}")
    return v


class _RotateArgs(_Spec):
    axis: Annotated[_Vec3, BeforeValidator(_axis)]
    degrees: _Num
    about: Optional[_Vec3] = None


class _ScaleArgs(_Spec):
    factors: _Factors
    about: Optional[_Vec3] = None


def _scale_args(v):
    return {"factors": v} if _is_number(v) or isinstance(v, list) else v


class _Translate(_Spec):
    translate: _Vec3


class _Scale(_Spec):
    scale: Annotated[_ScaleArgs, BeforeValidator(_scale_args)]


class _Rotate(_Spec):
    rotate: _RotateArgs


class _Matrix(_Spec):
    matrix: _Mat4


_TRANSFORMS = {"translate": _Translate, "scale": _Scale, "rotate": _Rotate, "matrix": _Matrix}


def _transform_tag(v):
    if isinstance(v, dict) and len(v) == 1:
        (k,) = v
        return k if k in _TRANSFORMS else None
    return None


_TransformSpec = _tagged(_TRANSFORMS, "transform", _transform_tag)


# --- nodes and the document
class _NodeSpec(_Spec):
    name: Optional[_Str] = None
    mesh: Optional[_Str] = None
    material: Optional[_Str] = None
    instance: Optional[_Str] = None
    transforms: Optional[list[_TransformSpec]] = None
    children: Optional[list["_NodeSpec"]] = None


_NodeSpec.model_rebuild()


class _SceneSpec(_Spec):
    camera: Optional[_CameraSpec] = None
    cameras: Optional[dict[str, _CameraSpec]] = None
    ambient: Optional[_Colour] = None
    background: Optional[_Colour] = None
    lights: Optional[list[_LightSpec]] = None
    textures: Optional[dict[str, _TextureSpec]] = None
    materials: Optional[dict[str, _MaterialSpec]] = None
    meshes: Optional[dict[str, _MeshSpec]] = None
    nodes: Optional[list[_NodeSpec]] = None
    animation: Optional[object] = None    # checked by luxel.animation.read_animation


# ============================================ pydantic errors -> document errors

_TYPE_WORDS = {
    "float_type": "a number", "float_parsing": "a number", "int_type": "an integer",
    "int_parsing": "an integer", "int_from_float": "an integer", "string_type": "a string",
    "bool_type": "true or false", "bool_parsing": "true or false", "dict_type": "a mapping",
    "model_type": "a mapping", "model_attributes_type": "a mapping", "mapping_type": "a mapping",
    "list_type": "a list", "tuple_type": "a list", "finite_number": "a finite number",
}
_BOUNDS = {"greater_than": ("gt", ">"), "greater_than_equal": ("ge", ">="),
           "less_than": ("lt", "<"), "less_than_equal": ("le", "<=")}


def _choice(loc, v, key, what, choices):
    """(path, message, at_key) for a tag value that selects nothing."""
    if not isinstance(v, str):
        return loc + (key,), f"expected a string naming the {what}, got {_got(v)}", False
    return loc + (key,), f"unknown {what} {v!r}{_suggest(v, choices)}", False


def _choice_error(loc, v, kind):
    """Explain a discriminated union that found no member: what the entry should be."""
    if kind == "camera":
        if not isinstance(v, dict):
            return loc, f"expected a mapping (a camera), got {_got(v)}", False
        return _choice(loc, v.get("type"), "type", "camera type", list(_CAMERAS))
    if kind == "light":
        if not isinstance(v, dict):
            return loc, f"expected a mapping (a light), got {_got(v)}", False
        if "type" not in v:
            return loc, f"missing required key 'type' ({', '.join(_LIGHT_SPECS)})", False
        return _choice(loc, v["type"], "type", "light type", list(_LIGHT_SPECS))
    if kind == "mesh":
        if not isinstance(v, dict):
            return loc, f"expected a mapping (a mesh), got {_got(v)}", False
        kinds = [k for k in _MESH_KINDS if k in v]
        if not kinds:
            for k in v:
                if difflib.get_close_matches(str(k), _MESH_KINDS, n=1, cutoff=0.6):
                    return loc + (k,), f"unknown key {k!r}{_suggest(k, _MESH_KINDS)}", True
            return loc, "a mesh needs one of the keys 'primitive', 'file' or 'positions'", False
        if len(kinds) > 1:
            return (loc + (kinds[1],), f"a mesh has one of 'primitive', 'file' or 'positions', "
                    f"not both {kinds[0]!r} and {kinds[1]!r}", True)
        return _choice(loc, v["primitive"], "primitive", "primitive", list(_PRIMITIVES))
    if kind == "texture":
        if not isinstance(v, dict):
            return loc, f"expected a mapping (a texture), got {_got(v)}", False
        kinds = [k for k in _TEXTURE_KINDS if k in v]
        if not kinds:
            for k in v:
                if difflib.get_close_matches(str(k), _TEXTURE_KINDS, n=1, cutoff=0.6):
                    return loc + (k,), f"unknown key {k!r}{_suggest(k, _TEXTURE_KINDS)}", True
            return loc, "a texture needs one of the keys 'file', 'checker' or 'pixels'", False
        return (loc + (kinds[1],), f"a texture has one of 'file', 'checker' or 'pixels', "
                f"not both {kinds[0]!r} and {kinds[1]!r}", True)
    # transform
    names = ", ".join(_TRANSFORMS)
    if not isinstance(v, dict):
        return loc, f"expected a mapping with one key ({names}), got {_got(v)}", False
    if not v:
        return loc, f"empty transform: expected one key ({names})", False
    for k in v:
        if k not in _TRANSFORMS:
            return loc + (k,), f"unknown transform {k!r}{_suggest(k, list(_TRANSFORMS))}", True
    first, second = list(v)[:2]
    return (loc + (second,), f"one transform per list entry: this entry has both "
            f"{first!r} and {second!r}", True)


def _describe(err):
    """(document path, message, at_key) for one pydantic error."""
    loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and p.startswith(_TAG)))
    kind, v, ctx = err["type"], err.get("input"), err.get("ctx") or {}
    if kind == "missing" and loc and isinstance(loc[-1], str):
        return loc[:-1], f"missing required key {loc[-1]!r}", False
    if kind == "unknown_key":
        key = ctx["key"]
        return loc + (key,), f"unknown key {key!r}{_suggest(key, ctx['allowed'].split())}", True
    if kind == "extra_forbidden":
        return loc, f"unknown key {loc[-1]!r}" if loc else "unknown key", True
    if kind == "message":
        return loc, ctx["message"], False
    if kind.startswith("choice:"):
        return _choice_error(loc, v, kind[len("choice:"):])
    if kind in _TYPE_WORDS:
        return loc, f"expected {_TYPE_WORDS[kind]}, got {_got(v)}", False
    if kind in _BOUNDS:
        name, op = _BOUNDS[kind]
        return loc, f"must be {op} {ctx[name]:g}, got {_got(v)}", False
    if kind == "string_too_short":
        return loc, f"expected a non-empty string, got {_got(v)}", False
    if kind == "too_short" or kind == "too_long":
        return loc, f"expected {ctx.get('min_length', ctx.get('max_length'))} items, " \
                    f"got {ctx.get('actual_length')}", False
    if kind == "literal_error":
        return loc, f"expected {ctx.get('expected')}, got {_got(v)}", False
    return loc, " ".join(str(err["msg"]).split()), False


#: Inline mesh fields that a long array is validated for as a whole, with numpy:
#: field -> (columns, integers). Entries are then as the schema's (pydantic) rules say.
_ARRAY_FIELDS = {"positions": (3, False), "normals": (3, False), "uvs": (2, False),
                 "faces": (3, True)}


def _as_array(values, columns, integers):
    """``values`` (lists of numbers) as an (n, columns) array when every entry is valid
    (finite numbers; for faces, integers in [0, MAX_VERTEX_INDEX]), else None."""
    try:
        a = np.array(values)
    except (ValueError, TypeError, OverflowError):
        return None
    if a.ndim != 2 or a.shape[1] != columns:
        return None
    if integers:
        if a.dtype.kind != "i" or (a < 0).any() or (a > MAX_VERTEX_INDEX).any():
            return None
        return a.astype(np.int64)
    if a.dtype.kind not in "if" or not np.isfinite(a).all():
        return None
    return a.astype(np.float64)


def _prepare(doc, data):
    """(data for the schema, {(mesh name, field): array}): the document's top level with
    every cut-out array (`_Numbers`) parsed. Long inline mesh arrays whose entries are all
    valid are checked with numpy and given to the schema as empty lists (pydantic's
    validation, element by element, took seconds for a 7 MB mesh); any other array
    becomes the Python lists YAML would have made. A top-level key the schema does not
    know is refused at the key, so its value is not parsed at all."""
    if data is None:
        raise LuxelError(f"{doc.label}:1:1: (document): the file is empty (expected a mapping "
                         f"with keys such as camera, lights, materials, meshes, nodes)")
    if not isinstance(data, dict):
        raise doc.error((), f"expected a mapping at the top level (camera, lights, materials, "
                            f"meshes, nodes), got {_got(_plain_lists(data))}")
    fast = {}
    if doc.arrays is None:
        return data, fast
    data = {k: (None if k not in _SceneSpec.model_fields else v) for k, v in data.items()}
    meshes = data.get("meshes")
    if isinstance(meshes, dict):
        meshes = data["meshes"] = dict(meshes)
        for name, entry in meshes.items():
            if not isinstance(entry, dict) or "positions" not in entry:
                continue
            entry = meshes[name] = dict(entry)
            for field, (columns, integers) in _ARRAY_FIELDS.items():
                if isinstance(entry.get(field), _Numbers):
                    values = entry[field].tolist()
                    array = _as_array(values, columns, integers)
                    if array is None:
                        entry[field] = values
                    else:
                        entry[field], fast[(name, field)] = [], array
    return _plain_lists(data), fast


def _plain_lists(value):
    """``value`` with every `_Numbers` in it parsed into lists (a walk with a stack: the
    document may nest MAX_NESTING levels)."""
    if isinstance(value, _Numbers):
        return value.tolist()
    if not isinstance(value, (dict, list)):
        return value
    top = [value]
    stack = [(value, None, None)]
    done = {}
    while stack:
        item, parent, key = stack.pop()
        if isinstance(item, _Numbers):
            parent[key] = item.tolist()
            continue
        if id(item) in done:
            continue
        done[id(item)] = True
        pairs = item.items() if isinstance(item, dict) else enumerate(item)
        for k, v in list(pairs):
            if isinstance(v, (dict, list, _Numbers)):
                stack.append((v, item, k))
    return top[0]


def _validate(doc, data, model=_SceneSpec, at=()):
    """`data` (the document, or its part at path `at`) as a `model` (a _SceneSpec), or
    the first error in document order."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        found = []
        for err in exc.errors(include_url=False):
            path, message, key = _describe(err)
            path = at + path
            mark, depth = doc.locate(path, key)
            found.append(((mark.line, mark.column), mark, path[:depth], message))
        _, mark, path, message = min(found, key=lambda f: f[0])
        raise doc.at_mark(mark, path, message) from None


# ================================================================ building

_FILE_NAMES = {"fovy": "fovy_degrees", "cutoff": "cutoff_degrees", "angle": "degrees",
               "uv_rotation": "uv_rotation_degrees"}


def _kwargs(spec, skip=()):
    """Keyword arguments for a luxel constructor: given fields only, *_degrees in radians."""
    out = {}
    for name, value in spec:
        if value is None or name in skip:
            continue
        if name.endswith("_degrees"):
            name, value = name[: -len("_degrees")], math.radians(value)
        out[name] = value
    return out


class _Reader:
    def __init__(self, doc, spec, folder):
        self.doc, self.spec, self.folder = doc, spec, folder
        self.materials, self.meshes, self.textures = {}, {}, {}
        self.names = {}            # node name -> [(spec, path)]
        self.built = {}            # id(node spec) -> Node
        self.paths = {}            # id(node spec) -> path

    @contextmanager
    def luxel_errors(self, path):
        """Re-raise a luxel constructor's LuxelError at `path`, or at the key it names."""
        try:
            yield
        except LuxelError as e:
            message = str(e)
            m = re.match(r"^[\w.]+: (\w+)(?:\[(\d+)\])?", message)
            if m:
                key = _FILE_NAMES.get(m.group(1), m.group(1))
                if self.doc.has(path + (key,)):
                    path = path + (key,)
                    if m.group(2) is not None and self.doc.has(path + (int(m.group(2)),)):
                        path = path + (int(m.group(2)),)
            raise self.doc.error(path, message) from None

    def scene(self, scene_type):
        s = self.spec
        if s.camera is not None and s.cameras is not None:
            raise self.doc.error(("cameras",), "give 'camera' or 'cameras', not both", key=True)
        kwargs = {k: getattr(s, k) for k in ("ambient", "background") if getattr(s, k) is not None}
        with self.luxel_errors(()):
            scene = scene_type(**kwargs)
        cameras = {"default": s.camera} if s.camera is not None else (s.cameras or {})
        where = ("camera",) if s.camera is not None else ("cameras",)
        for name, cam in cameras.items():
            path = where if s.camera is not None else where + (name,)
            with self.luxel_errors(path):
                scene.cameras[name] = _CAMERAS[cam.type][1](**_kwargs(cam, skip=("type",)))
        for i, light in enumerate(s.lights or []):
            path = ("lights", i)
            if getattr(light, "d0", None) is not None and light.attenuation is not None:
                raise self.doc.error(path + ("attenuation",),
                                     "give d0 or attenuation, not both", key=True)
            with self.luxel_errors(path):
                scene.add_light(LIGHT_TYPES[light.type](**_kwargs(light, skip=("type",))))
        for name, tex in (s.textures or {}).items():
            self.textures[name] = self.texture(name, tex, ("textures", name))
        for name, mat in (s.materials or {}).items():
            path = ("materials", name)
            kwargs = _kwargs(mat)
            if mat.texture is not None:
                if mat.texture not in self.textures:
                    hint = (_suggest(mat.texture, list(self.textures)) if self.textures
                            else " (no textures are defined)")
                    raise self.doc.error(path + ("texture",),
                                         f"unknown texture {mat.texture!r}{hint}")
                kwargs["texture"] = self.textures[mat.texture]       # shared, not copied
            with self.luxel_errors(path):
                self.materials[name] = Material(**kwargs)
        for name, mesh in (s.meshes or {}).items():
            self.meshes[name] = self.mesh(name, mesh, ("meshes", name))
        top = s.nodes or []
        self.check_nodes(top, ("nodes",))
        self.check_cycles(top, ("nodes",))
        for i, node in enumerate(top):
            scene.root.children.append(self.node(node, ("nodes", i)))
        return scene

    def load_file(self, name, path, loader):
        """``loader`` (Mesh.load, Texture.load) on a file named relative to the scene file,
        its errors located at ``path.file``."""
        try:
            shipped = data.resolve(name)           # `luxel:teapot.obj`: luxel.data's file
        except LuxelError as e:
            raise self.doc.error(path + ("file",), str(e).removeprefix("luxel.data: ")) from None
        file = Path(name)
        full = shipped or (file if file.is_absolute() else self.folder / file)
        shown = _got(name)
        try:
            exists = full.exists()
        except OSError as e:                        # a name too long for the system, ...
            raise self.doc.error(path + ("file",), f"cannot read {shown}: "
                                 f"{e.strerror or type(e).__name__}") from None
        if not exists:
            raise self.doc.error(path + ("file",), f"no such file {shown}")
        try:
            loaded = loader(full)
        except LuxelError as e:
            message = str(e).removeprefix(f"{full}: ")
            raise self.doc.error(path + ("file",), f"cannot load {shown}: {message}") from None
        except OSError as e:                        # a name too long for the system, ...
            raise self.doc.error(path + ("file",), f"cannot read {shown}: "
                                 f"{e.strerror or type(e).__name__}") from None
        if shipped:
            loaded.source = {**loaded.source, "file": name}     # written back as luxel:NAME
        return loaded

    def mesh(self, name, spec, path):
        if isinstance(spec, _FileMesh):
            mesh = self.load_file(spec.file, path, lambda f: Mesh.load(f, weld=bool(spec.weld)))
        elif isinstance(spec, _InlineMesh):
            with self.luxel_errors(path):
                mesh = Mesh(spec.positions, np.array(spec.faces, dtype=np.int64).reshape(-1, 3),
                            spec.normals, spec.uvs)
        else:
            with self.luxel_errors(path):
                mesh = getattr(primitives, spec.primitive)(**_kwargs(spec, skip=("primitive",)))
        mesh.name = name
        return mesh

    def texture(self, name, spec, path):
        if isinstance(spec, _FileTexture):
            texture = self.load_file(spec.file, path, Texture.load)
        elif isinstance(spec, _CheckerTexture):
            args = {k: v for k, v in spec.checker if v is not None}
            with self.luxel_errors(path + ("checker",)):
                texture = Texture.checker(**args)
        else:
            rows = spec.pixels
            width, channels = len(rows[0]), len(rows[0][0])
            for j, row in enumerate(rows):
                if len(row) != width:
                    raise self.doc.error(path + ("pixels", j), f"expected {width} texels (as "
                                         f"in the first row), got {len(row)}")
                for i, texel in enumerate(row):
                    if len(texel) != channels:
                        raise self.doc.error(path + ("pixels", j, i), f"expected {channels} "
                                             f"numbers (as in the first texel), got {len(texel)}")
            with self.luxel_errors(path + ("pixels",)):
                texture = Texture(np.array(rows, dtype=np.float64))
        texture.name = name
        return texture

    # --- nodes
    def check_nodes(self, specs, path):
        """Names index, and every mesh and material reference defined."""
        for i, s in enumerate(specs):
            p = path + (i,)
            self.paths[id(s)] = p
            if s.name is not None:
                self.names.setdefault(s.name, []).append((s, p))
            for what, table in (("mesh", self.meshes), ("material", self.materials)):
                ref = getattr(s, what)
                if ref is not None and ref not in table:
                    plural = {"mesh": "meshes", "material": "materials"}[what]
                    hint = _suggest(ref, list(table)) if table else f" (no {plural} are defined)"
                    raise self.doc.error(p + (what,), f"unknown {what} {ref!r}{hint}")
            self.check_nodes(s.children or [], p + ("children",))

    def target(self, s, p):
        """The node spec an `instance:` names."""
        found = self.names.get(s.instance)
        if not found:
            hint = _suggest(s.instance, list(self.names)) if self.names else " (no node has a name)"
            raise self.doc.error(p + ("instance",), f"unknown node {s.instance!r}{hint}")
        if len(found) > 1:
            lines = ", ".join(str(self.doc.locate(q)[0].line + 1) for _, q in found)
            raise self.doc.error(p + ("instance",), f"node name {s.instance!r} is ambiguous: "
                                 f"{len(found)} nodes have it (lines {lines})")
        return found[0][0]

    def check_cycles(self, specs, path):
        done, stack = set(), []

        def visit(s, p):
            if id(s) in done:
                return
            stack.append(s)
            for i, c in enumerate(s.children or []):
                visit(c, p + ("children", i))
            if s.instance is not None:
                t = self.target(s, p)
                if any(t is x for x in stack):
                    start = next(i for i, x in enumerate(stack) if x is t)
                    chain = [x.name for x in stack[start:] if x.name is not None]
                    raise self.doc.error(p + ("instance",), f"cycle: node {t.name!r} would "
                                         f"contain itself ({' -> '.join(chain + [t.name])})")
                visit(t, self.paths[id(t)])
            stack.pop()
            done.add(id(s))

        for i, s in enumerate(specs):
            visit(s, path + (i,))

    def transform(self, t, p):
        if isinstance(t, _Translate):
            return T.translate(*t.translate)
        if isinstance(t, _Scale):
            f = t.scale.factors
            if 0.0 in f:
                raise self.doc.error(p + ("scale", "factors"),
                                     f"scale factors must be non-zero, got {list(f)}")
            return T.scale(*f, about=t.scale.about)
        if isinstance(t, _Rotate):
            r = t.rotate
            if not any(r.axis):
                raise self.doc.error(p + ("rotate", "axis"), "the rotation axis must not be zero")
            return T.rotate(math.radians(r.degrees), r.axis, about=r.about)
        M = np.array(t.matrix, dtype=np.float64)
        if T._singular(M[:3, :3]):
            raise self.doc.error(p + ("matrix",), "the matrix's upper 3x3 is singular")
        return M

    def node(self, s, p):
        if s.instance is not None and s.model_fields_set == {"instance"}:
            t = self.target(s, p)
            return self.node(t, self.paths[id(t)])
        if id(s) in self.built:
            return self.built[id(s)]
        M = np.eye(4)
        for j, t in enumerate(s.transforms or []):
            M = self.transform(t, p + ("transforms", j)) @ M      # first entry acts first
        node = Node(self.meshes.get(s.mesh), self.materials.get(s.material), M, s.name)
        for i, c in enumerate(s.children or []):
            node.children.append(self.node(c, p + ("children", i)))
        if s.instance is not None:
            t = self.target(s, p)
            node.children.append(self.node(t, self.paths[id(t)]))
        self.built[id(s)] = node
        return node


def load_scene(path, scene_type=None, max_bytes=None):
    """Read the scene file at `path` (YAML or JSON, see the module docstring) into a
    Scene; any problem raises LuxelError with ``file:line:column: path: what``. A file
    larger than ``max_bytes`` (default `max_scene_bytes()`: MAX_SCENE_BYTES, or the
    LUXEL_MAX_SCENE_BYTES environment variable) is refused before it is read."""
    scene_type = Scene if scene_type is None else scene_type
    try:
        label = os.fspath(path)
    except TypeError:
        raise LuxelError(f"Scene.from_file: path must be a str or os.PathLike, "
                         f"got {type(path).__name__}") from None
    file = os.fsdecode(label)
    label = _shorten(file)                          # as messages name the file
    text = _read_text(file, max_bytes)
    if text.lstrip()[:1] in ("{", "["):
        text = text.replace("\t", " ")           # JSON's tabs: as _compose does
    arrays = _Arrays(text)
    short = arrays.cut()
    try:
        if short is text:
            raise _Fallback()
        try:
            _check_nesting(label, short)
        except LuxelError:
            raise _Fallback() from None             # to locate it in the file's own text
        root = yaml.compose(short, Loader=_Loader)
        doc = _Document(label, root, arrays)
        data, fast = _prepare(doc, None if root is None else _Python(doc).convert(root))
    except (_Fallback, yaml.YAMLError):        # parse the file as it is, errors and all
        _check_nesting(label, text)
        root = _compose(label, text)
        doc = _Document(label, root)
        data, fast = _prepare(doc, None if root is None else _Python(doc).convert(root))
    spec = _validate(doc, data)
    for (name, field), array in fast.items():
        setattr(spec.meshes[name], field, array)
    reader = _Reader(doc, spec, Path(os.path.abspath(file)).parent)
    scene = reader.scene(scene_type)
    if spec.animation is not None:
        from ..animation import read_animation
        scene.animation = read_animation(doc, data["animation"], reader, scene)
    return scene


# ================================================================ writing

def _exact_degrees(radians):
    """Degrees d with math.radians(d) == radians when a nearby double has it: the one with
    the fewest decimals (30.0, not 29.999999999999996) when several have it."""
    d = math.degrees(radians)
    if math.isfinite(d):
        for digits in range(16):
            short = round(d, digits)
            if math.radians(short) == radians:
                return short
    if math.radians(d) == radians:
        return d
    for direction in (math.inf, -math.inf):
        x = d
        for _ in range(8):
            x = math.nextafter(x, direction)
            if math.radians(x) == radians:
                return x
    return d


def _stable_units(d, renormalise):
    """Rows w with ``renormalise(w) == d`` exactly, so a unit vector survives the reader's
    renormalisation bit for bit: d itself where that holds, else the first odd multiple
    c·d that does (a direction's length does not matter; d where none is found)."""
    d = np.atleast_2d(np.asarray(d, dtype=np.float64))
    w = d.copy()
    todo = ~np.all(renormalise(w) == d, axis=1)
    for c in range(3, 200, 2):
        if not todo.any():
            break
        trial = w.copy()
        trial[todo] = d[todo] * c
        ok = todo & np.all(renormalise(trial) == d, axis=1)
        w[ok] = trial[ok]
        todo &= ~ok
    return w


def _plain(v):
    """numpy scalars and arrays as Python numbers and lists."""
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v


_INLINE_TEXELS = 256          # a texture without a source and at most this many texels is
                              # written inline (`pixels:`); a bigger one as a PNG beside the file
_DEFAULT_MATERIAL = Material()


def _deep_plain(v):
    """_plain, through lists, tuples and dicts."""
    v = _plain(v)
    if isinstance(v, (list, tuple)):
        return [_deep_plain(x) for x in v]
    if isinstance(v, dict):
        return {k: _deep_plain(x) for k, x in v.items()}
    return v


class _Writer:
    def __init__(self, scene, folder, stem="scene"):
        self.scene, self.folder, self.stem = scene, folder, stem
        self.materials, self.meshes, self.textures = {}, {}, {}     # id -> (name, entry)
        self.mesh_names, self.texture_names, self.image_names = set(), set(), set()
        self.images = []              # (file name in folder, uint8 image) to write beside
        self.written = set()

    def document(self):
        s = self.scene
        doc = {}
        cameras = getattr(s, "cameras", None) or {}
        if not isinstance(cameras, dict):
            raise LuxelError(f"Scene.to_file: cameras must be a dict name -> Camera, "
                             f"got {type(cameras).__name__}")
        entries = {}
        for name, cam in cameras.items():
            if not isinstance(name, str):
                raise LuxelError(f"Scene.to_file: camera names must be str, got {name!r}")
            entries[name] = self.camera(name, cam)
        if list(entries) == ["default"]:
            doc["camera"] = entries["default"]
        elif entries:
            doc["cameras"] = entries
        doc["ambient"] = s.ambient.tolist()
        doc["background"] = s.background.tolist()
        doc["lights"] = [self.light(i, light) for i, light in enumerate(s.lights)]
        self.name_counts = self.count_names()
        root = s.root
        plain_root = (root.mesh is None and root.material is None
                      and np.array_equal(root.transform, np.eye(4)))
        if plain_root:
            nodes = [self.node(c, set()) for c in root.children]
        else:
            nodes = [self.node(root, set())]
        if self.textures:
            doc["textures"] = {name: entry for name, entry in self.textures.values()}
        doc["materials"] = {name: entry for name, entry in self.materials.values()}
        doc["meshes"] = {name: entry for name, entry in self.meshes.values()}
        doc["nodes"] = nodes
        return doc

    def camera(self, name, cam):
        base = {"eye": cam.eye.tolist(), "target": cam.target.tolist(), "up": cam.up.tolist()}
        if type(cam) is OrthographicCamera:
            return {"type": "orthographic", **base, "height": cam.height,
                    "near": cam.near, "far": cam.far}
        if type(cam) is Camera:
            return {"type": "perspective", **base, "fovy_degrees": _exact_degrees(cam.fovy),
                    "near": cam.near, "far": cam.far}
        raise LuxelError(f"Scene.to_file: cameras[{name!r}] is a {type(cam).__name__}; scene "
                         f"files hold Camera and OrthographicCamera")

    def light(self, i, light):
        names = [n for n, cls in LIGHT_TYPES.items() if type(light) is cls and n in _LIGHT_SPECS]
        if not names:
            raise LuxelError(f"Scene.to_file: lights[{i}] is a {type(light).__name__}, which "
                             f"scene files do not know (LIGHT_TYPES: {', '.join(LIGHT_TYPES)})")
        kind = names[0]
        entry = {"type": kind}
        if kind in ("point", "spot"):
            entry["position"] = light.position.tolist()
        if kind in ("directional", "spot"):
            entry["direction"] = _stable_units(light.direction, lambda w: np.array(
                [type(light)(direction=row).direction for row in w]))[0].tolist()
        entry["intensity"] = light.intensity.tolist()
        if kind == "spot":
            entry["cutoff_degrees"] = _exact_degrees(light.cutoff)
            entry["exponent"] = light.exponent
        if kind in ("point", "spot"):
            kc, kl, kq = light.attenuation.tolist()
            if kl == 1.0 and kq == 0.0:
                entry["d0"] = kc
            else:
                entry["attenuation"] = [kc, kl, kq]
        return entry

    def material(self, m):
        if id(m) not in self.materials:
            name = f"material_{len(self.materials) + 1}"
            entry = {"ambient": m.ambient.tolist(), "diffuse": m.diffuse.tolist(),
                     "specular": m.specular.tolist(), "shininess": float(m.shininess),
                     "emission": m.emission.tolist()}
            entry.update(self.texture_fields(m, name))
            entry.update(self.ray_fields(m))
            self.materials[id(m)] = (name, entry)
        return self.materials[id(m)][0]

    def texture_fields(self, m, name):
        """A material's texture keys that differ from Material()'s defaults, exact."""
        d, out = _DEFAULT_MATERIAL, {}
        if m.texture is not None:
            out["texture"] = self.texture(m.texture, name)
        if tuple(m.texture_wrap) != tuple(d.texture_wrap):
            s, t = m.texture_wrap
            out["texture_wrap"] = s if s == t else [s, t]
        if m.texture_filter != d.texture_filter:
            out["texture_filter"] = m.texture_filter
        if not np.array_equal(m.uv_scale, d.uv_scale):
            su, sv = m.uv_scale.tolist()
            out["uv_scale"] = su if su == sv else [su, sv]
        if not np.array_equal(m.uv_offset, d.uv_offset):
            out["uv_offset"] = m.uv_offset.tolist()
        if m.uv_rotation != d.uv_rotation:
            out["uv_rotation_degrees"] = _exact_degrees(m.uv_rotation)
        return out

    @staticmethod
    def ray_fields(m):
        """A material's ray-tracing keys (SPEC §6) that differ from Material()'s defaults."""
        d, out = _DEFAULT_MATERIAL, {}
        for key in ("reflectivity", "transparency"):
            value = getattr(m, key)
            if not np.array_equal(value, getattr(d, key)):
                r, g, b = value.tolist()
                out[key] = r if r == g == b else [r, g, b]
        if m.ior != d.ior:
            out["ior"] = float(m.ior)
        return out

    def texture(self, tex, material_name):
        if not isinstance(tex, Texture):
            raise LuxelError(f"Scene.to_file: the texture of a material ({material_name}) is a "
                             f"{type(tex).__name__}, not a luxel Texture")
        if id(tex) in self.textures:
            return self.textures[id(tex)][0]
        base = tex.name if isinstance(tex.name, str) and tex.name else "texture"
        name, k = base, 1
        while name in self.texture_names:
            k += 1
            name = f"{base}_{k}"
        self.texture_names.add(name)
        source = getattr(tex, "source", None) or {}
        checker = source.get("checker") if set(source) == {"checker"} else None
        if set(source) == {"file"}:
            entry = {"file": self.file_name(source["file"])}
        elif isinstance(checker, dict) and set(checker) <= set(_CheckerArgs.model_fields):
            entry = {"checker": _deep_plain(checker)}
        else:
            image = np.asarray(tex.levels[0], dtype=np.float64)[::-1]     # row 0 at the top
            if (image[:, :, 3] == 1.0).all():
                image = image[:, :, :3]
            if tex.width * tex.height <= _INLINE_TEXELS:
                grey = image.shape[2] == 3 and (image == image[:, :, :1]).all()
                # exact: the float32 texels as doubles; one number for a grey texel
                entry = {"pixels": (image[:, :, 0] if grey else image).tolist()}
            else:
                entry = {"file": self.image_file(name)}
                self.images.append((entry["file"], np.round(np.clip(image, 0, 1) * 255)
                                    .astype(np.uint8)))
        self.textures[id(tex)] = (name, entry)
        return name

    def file_name(self, file):
        """How the new scene file names a mesh or image file: ``luxel:NAME`` as it was
        read, else its path relative to the new file's folder."""
        if isinstance(file, str) and file.startswith(data.SCHEME):
            return file                         # loaded as `luxel:NAME`: stays so
        file = os.path.abspath(os.fspath(file))
        try:
            return Path(os.path.relpath(file, self.folder)).as_posix()
        except ValueError:                      # another drive (Windows): keep it absolute
            return file

    def image_file(self, name):
        """`<scene stem>.<texture name>.png`, made safe as a file name and unique."""
        safe = re.sub(r"[^\w.-]", "_", name).strip(".") or "texture"
        file, k = f"{self.stem}.{safe}.png", 1
        while file.lower() in self.image_names:
            k += 1
            file = f"{self.stem}.{safe}_{k}.png"
        self.image_names.add(file.lower())
        return file

    def mesh(self, mesh):
        if id(mesh) in self.meshes:
            return self.meshes[id(mesh)][0]
        base = mesh.name if isinstance(mesh.name, str) and mesh.name else "mesh"
        name, k = base, 1
        while name in self.mesh_names:
            k += 1
            name = f"{base}_{k}"
        self.mesh_names.add(name)
        source = getattr(mesh, "source", None) or {}
        primitive = _PRIMITIVES.get(source.get("primitive"))
        if primitive is not None and set(source) <= set(primitive.model_fields):
            entry = {k: _plain(v) for k, v in source.items()}
        elif "file" in source:
            entry = {"file": self.file_name(source["file"])}
            if source.get("weld"):
                entry["weld"] = True
        else:
            normals = _stable_units(mesh.normals,
                                    lambda w: Mesh(mesh.positions, mesh.faces, w).normals)
            entry = {"positions": mesh.positions.tolist(), "faces": mesh.faces.tolist(),
                     "normals": normals.tolist()}
            if mesh.uvs is not None:
                entry["uvs"] = mesh.uvs.tolist()
        self.meshes[id(mesh)] = (name, entry)
        return name

    def count_names(self):
        """How many distinct Node objects carry each name; refuses a cyclic graph."""
        counts, seen = {}, set()

        def walk(node, active):
            if id(node) in active:
                raise LuxelError(f"Scene.to_file: the scene graph has a cycle: node "
                                 f"{node.name or node!r} contains itself")
            if id(node) in seen:
                return
            seen.add(id(node))
            if node.name is not None:
                counts[str(node.name)] = counts.get(str(node.name), 0) + 1
            active.add(id(node))
            for c in node.children:
                walk(c, active)
            active.discard(id(node))

        walk(self.scene.root, set())
        return counts

    def node(self, node, active):
        if id(node) in self.written and node.name is not None \
                and self.name_counts.get(str(node.name)) == 1:
            return {"instance": str(node.name)}
        self.written.add(id(node))
        entry = {}
        if node.name is not None:
            entry["name"] = str(node.name)
        if node.mesh is not None:
            entry["mesh"] = self.mesh(node.mesh)
        if node.material is not None:
            entry["material"] = self.material(node.material)
        M = node.transform
        if np.array_equal(M[:, :3], np.eye(4)[:, :3]):      # a pure translation (or none)
            if M[:3, 3].any():
                entry["transforms"] = [{"translate": M[:3, 3].tolist()}]
        else:
            entry["transforms"] = [{"matrix": M.tolist()}]
        if node.children:
            entry["children"] = [self.node(c, active) for c in node.children]
        return entry


def save_scene(scene, path):
    """Write `scene` to `path` atomically (a temporary file beside it, then a rename): YAML,
    or JSON when the name ends in .json. `load_scene` of the result gives the same scene:
    each node's transform is written as one exact ``matrix:`` (``translate:`` when it is a
    pure translation), meshes by their ``source`` (primitive parameters, or the file path
    relative to the new file's folder) or as inline arrays, materials under generated names
    (one per distinct object), and a node met twice as ``instance:`` when its name is
    unique (else written again). Meshes and materials no node uses are not written.

    Textures are written once each, under their ``name`` (made unique), by their
    ``source``: the image file (its path relative to the new file's folder) or the checker
    parameters. A texture without a source (made from an array) is written inline as
    ``pixels:`` when it has at most 256 texels (exact: the float32 texels as numbers), and
    otherwise saved beside the scene file as ``<scene stem>.<texture name>.png``
    (atomically, before the scene file) and referenced by ``file:``. A PNG holds 8 bits
    per channel: the texels come back exactly when they are k/255 (any texture made from
    uint8 data), else rounded to the nearest k/255 (a texel's alpha stays on its side of
    0.5).
    A material's texture keys are written only when they differ from `Material`'s
    defaults, the rotation (like a camera's fovy and a spot's cutoff) as the shortest
    degrees that read back to the same radians. Every angle made from degrees
    (``math.radians(d)``) has such degrees, but about 9% of arbitrary doubles have none
    (``math.radians`` multiplies by pi/180, which skips some doubles): those come back one
    unit in the last place away."""
    label = os.fsdecode(os.fspath(path))
    target = Path(label)
    folder = Path(os.path.abspath(label)).parent
    if not folder.is_dir():
        raise LuxelError(f"{label}: folder {folder} does not exist")
    writer = _Writer(scene, folder, target.stem)
    doc = writer.document()
    if target.suffix.lower() == ".json":
        text = json.dumps(doc, indent=2) + "\n"
    else:
        text = "# luxel scene file\n" + yaml.dump(doc, Dumper=_Dumper, sort_keys=False,
                                                  allow_unicode=True, width=100)
    for file, image in writer.images:            # before the scene file that names them
        atomic_write(folder / file, lambda fh, image=image: _save_png(fh, image))
    atomic_write(target, lambda fh: fh.write(text.encode("utf-8")))


def _save_png(fh, image):
    from PIL import Image

    Image.fromarray(image, "RGBA" if image.shape[2] == 4 else "RGB").save(fh, format="PNG")
