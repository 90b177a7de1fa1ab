"""The words of a scene file's errors, and pydantic's validation errors translated into
one-line document errors (``file:line:column: path: what``) at the offending value."""

import difflib
import json
import re

from pydantic import ValidationError

_MAX_MESSAGE = 300              # characters of an error's "what" part
_TAG = "\x00"                   # prefix of union tags in pydantic's error locations

#: kind -> explain(loc, value) -> (path, message, at_key): why a discriminated union of
#: the schema (`schema._tagged`) found no member for a value, registered by the schema.
CHOICE_ERRORS = {}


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


def _shorten(text, limit=160):
    """``text`` on one line and at most ``limit`` characters (cut in the middle)."""
    text = str(text)
    if any(c in text for c in "\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"):
        text = " ".join(text.split())
    if len(text) <= limit:
        return text
    half = (limit - 5) // 2
    return f"{text[:half]} ... {text[-half:]}"


_TYPE_WORDS = {
    "float_type": "a number", "float_parsing": "a number", "int_type": "an integer",
    "int_parsing": "an integer", "int_from_float": "an integer", "string_type": "a string",
    "bool_type": "true or false", "bool_parsing": "true or false", "dict_type": "a mapping",
    "model_type": "a mapping", "model_attributes_type": "a mapping", "mapping_type": "a mapping",
    "list_type": "a list", "tuple_type": "a list", "finite_number": "a finite number",
}
_BOUNDS = {"greater_than": ("gt", ">"), "greater_than_equal": ("ge", ">="),
           "less_than": ("lt", "<"), "less_than_equal": ("le", "<=")}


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
        return CHOICE_ERRORS[kind[len("choice:"):]](loc, v)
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


def _validate(doc, data, model, at=()):
    """`data` (the document, or its part at path `at`) as a `model` (a schema's
    `_SceneSpec`, or a part's model), or the first error in document order."""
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

