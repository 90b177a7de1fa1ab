"""The fields of each scene type, declared once: a camera's, a light's, a material's, a
primitive's, a checker texture's.

A class lists its fields in ``FIELDS`` (`table`): the scene file's key, its kind (what
values it takes), its unit, its range and a line of description; the default is the
constructor's own (read from its signature, so it is written in one place too). The scene
file's schema (`luxel.scene.io.schema`), its writer, ``luxel info``
(`luxel.scene.io.describe`) and docs/scene-format.md (scripts/scene_format.py) are made
from these tables; the constructors check their arguments against the same ranges
(`Field.check`).
"""

import inspect
import math
import operator
from dataclasses import dataclass, field, replace

import numpy as np

#: Kinds of field (the file's spelling; the schema maps each to a pydantic type):
KINDS = {
    "vector": "3 numbers",
    "unit": "3 numbers, not all 0 (normalised)",
    "colour": "3 numbers >= 0, or one grey level",
    "number": "a number",
    "count": "a whole number",
    "triple": "3 numbers >= 0",
    "pair": "2 numbers",
    "pair_or_number": "2 numbers, or one for both",
    "name": "a name",
    "wrap": "repeat, clamp or mirror, or [s, t]",
    "filter": "nearest, bilinear or trilinear",
    "flag": "true or false",
    "colours2": "2 colours, each 3 (RGB) or 4 (RGBA) numbers in [0, 1], or one grey level",
}

_OPS = {"gt": ">", "ge": ">=", "lt": "<", "le": "<="}
_TESTS = {"gt": operator.gt, "ge": operator.ge, "lt": operator.lt, "le": operator.le}


@dataclass(frozen=True)
class Field:
    """One key of a scene type. ``bounds``: pydantic's gt / ge / lt / le, in the file's unit;
    ``unit``: 'degrees' for a key ``*_degrees`` whose attribute is in radians; ``required``:
    the file must give it; ``written``: 'always', or 'changed' (the writer writes it only
    when it differs from the default); ``shown``: ``luxel info`` lists it."""

    key: str
    kind: str
    doc: str = ""
    bounds: dict = field(default_factory=dict)
    unit: str = ""
    required: bool = False
    written: str = "always"
    shown: bool = True
    default: object = None

    @property
    def attr(self):
        """The Python attribute (and constructor argument): the key, without ``_degrees``."""
        return self.key.removesuffix("_degrees")

    def unchanged(self, obj, default):
        """Whether a field written only when 'changed' has, in ``obj``, the value it has in
        ``default`` (the class's default object): then the writer leaves it out."""
        if self.written != "changed":
            return False
        a, b = getattr(obj, self.attr), getattr(default, self.attr)
        if a is None or b is None:
            return a is b
        return np.array_equal(a, b)

    def check(self):
        """``_check.number``'s range arguments (low, high, low_open, high_open), in the
        attribute's unit (radians for degrees)."""
        to = math.radians if self.unit == "degrees" else float
        out = {}
        for op, value in self.bounds.items():
            end = "low" if op in ("gt", "ge") else "high"
            out[end] = to(value)
            out[end + "_open"] = op in ("gt", "lt")
        return out

    def admits(self, x):
        """Whether the number ``x`` (in the file's unit) lies in the range."""
        return all(_TESTS[op](x, value) for op, value in self.bounds.items())

    def range_text(self):
        """The range as the reference says it ('> 0 and <= 90'), '' for none."""
        return " and ".join(f"{_OPS[op]} {value:g}" for op, value in self.bounds.items())


def table(init, *fields):
    """``fields`` with each one's default from the constructor ``init``'s signature (in the
    file's unit: degrees for a radians argument), as a mapping key -> Field."""
    params = inspect.signature(init).parameters
    out = {}
    for f in fields:
        p = params.get(f.attr)
        default = None if p is None or p.default is inspect.Parameter.empty else p.default
        if f.unit == "degrees" and default is not None:
            default = round(math.degrees(default), 12)
        out[f.key] = replace(f, default=default)
    return out
