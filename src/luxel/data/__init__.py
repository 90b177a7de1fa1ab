"""Small meshes and textures that ship with luxel (`lx.data.path("teapot.obj")`).

They are the files the examples read, small enough for a wheel (about 2 MB in all),
each byte for byte as its origin ships it; README.md in this folder gives every file's
origin, licence and checksum. Scene files name them as ``file: luxel:teapot.obj`` (a
mesh or a texture). The large models (the full-resolution bunny, the 871k-triangle
dragon) do not ship: tests and benchmarks read them from ``../shared/data`` beside the
repository and skip, saying so, when it is absent.
"""

import difflib
from pathlib import Path

from ..errors import LuxelError

__all__ = ["FOLDER", "SCHEME", "names", "path", "resolve"]

#: The folder holding the files (inside the installed package).
FOLDER = Path(__file__).resolve().parent
#: The prefix that names one of these files in a scene file: ``luxel:teapot.obj``.
SCHEME = "luxel:"

_ASSETS = (".obj", ".ply", ".png")


def names():
    """The file names `path` knows, sorted: meshes and textures (not the licence texts)."""
    return sorted(p.name for p in FOLDER.iterdir() if p.suffix.lower() in _ASSETS)


def path(name) -> Path:
    """The absolute path of the shipped file `name` (e.g. ``"teapot.obj"``).

    A bare file name from `names()`; anything else (a path, an unknown name) raises
    LuxelError naming the files there are.
    """
    known = names()
    if not isinstance(name, str) or name not in known:
        close = difflib.get_close_matches(str(name)[:100], known, n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
        shown = repr(name) if len(repr(name)) <= 60 else repr(name)[:56] + "...'"
        raise LuxelError(f"luxel.data: no file {shown} ships with luxel ({hint}"
                         f"available: {', '.join(known)})")
    return FOLDER / name


def resolve(name):
    """A scene file's ``file:`` value ``luxel:NAME`` -> `path`(NAME); None for a value
    that does not use the scheme (an ordinary path)."""
    if isinstance(name, str) and name.startswith(SCHEME):
        return path(name[len(SCHEME):])
    return None
