"""Long arrays of numbers cut out of a scene file's text before YAML parses it
(`_Arrays`), with the positions of their elements mapped back to the file's own lines
and columns (`_Place`)."""

import json
import re

import yaml


class _Place:
    """A 0-based line and column in the file's own text (a YAML mark mapped back through
    the arrays `_Arrays` cut out before parsing)."""

    def __init__(self, line, column):
        self.line, self.column = line, column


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
    a Python node with two marks per number, so a big inline mesh took long to parse
    (docs/performance.md). Each array is read by ``json`` instead (its numbers are JSON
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

