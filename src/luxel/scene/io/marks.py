"""YAML with locations: a scene file's text read (size, encoding and nesting limits,
syntax errors at the offending token), composed into a node tree that finds the line and
column of any path in the document (`_Document`), and converted into Python data with
the safe loader's rules (`_Python`). Also the YAML dialect `save_scene` writes (`_Dumper`).
"""

import os
import re
import stat
from pathlib import Path

import numpy as np
import yaml

from ...errors import LuxelError
from .arrays import _Fallback, _Place
from .errors import _MAX_MESSAGE, _got, _path_str, _shorten

_MAX_VALUES = 20_000_000        # values after alias expansion (a "billion laughs" guard)
MAX_NESTING = 200               # levels of lists and mappings in a document
_MAX_FLOW_DEPTH, _MAX_INDENT, _MAX_COMPACT = 200, 2000, 200   # checked before parsing




# libyaml's parser and emitter when PyYAML has them (much faster on big inline meshes); the safe constructor and representer, and so the results, are the same.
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


def _line_col(text, index):
    """1-based (line, column) of character `index` in `text`."""
    line = text.count("\n", 0, index) + 1
    return line, index - (text.rfind("\n", 0, index) + 1) + 1


#: The largest scene file read, in bytes (what such a file costs: docs/performance.md);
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

