"""What several ``luxel`` commands share: their choices, the options declared once
(``_OPTIONS``, given to a command by `option`), and the checks and writing of the output."""

import errno
import os
from pathlib import Path

import click

from ..errors import LuxelError
from ..image import image_format
from ..render import MAX_SIZE, RENDERERS

SHADINGS = ("flat", "gouraud", "phong")
RENDER_SHADINGS = SHADINGS + ("wireframe",)  # luxel render also draws the edges alone
SPECULARS = ("phong", "blinn")


PIXELS = click.IntRange(1, MAX_SIZE)

_WRITTEN = ("Image file to write; the format follows the extension (.png, .jpg, ...). "
            "Written atomically: a failed write leaves no partial file.")

#: The options several commands take: declarations and everything but what a command says
#: of its own (its default, its help), given to `option`.
_OPTIONS = {
    "output": (("-o", "--output"), {"type": click.Path(dir_okay=False, path_type=Path)}),
    "width": (("--width",), {"type": PIXELS, "show_default": True, "metavar": "PIXELS"}),
    "height": (("--height",), {"type": PIXELS, "show_default": True, "metavar": "PIXELS"}),
    "specular": (("--specular",), {
        "type": click.Choice(SPECULARS, case_sensitive=False), "default": "phong",
        "show_default": True,
        "help": "Specular term: 'phong' is (R·V)^n of eq. (24); 'blinn' is Blinn-Phong (N·H)^n."}),
    "srgb": (("--srgb",), {
        "is_flag": True, "default": False,
        "help": "Encode the output as sRGB (default: linear values written as they are, "
                "as classic OpenGL does)."}),
    "camera": (("--camera", "camera_name"), {"default": None, "metavar": "NAME"}),
    "cull": (("--cull/--no-cull",), {"default": True, "show_default": True}),
    "renderer": (("--renderer",), {"type": click.Choice(RENDERERS, case_sensitive=False),
                                   "default": "raster", "show_default": True}),
    "max_depth": (("--max-depth",), {"type": click.IntRange(0, 30), "default": 5,
                                     "show_default": True}),
    "shadows": (("--shadows/--no-shadows",), {}),
    "shadow_map_size": (("--shadow-map-size",), {
        "type": int, "default": 1024, "show_default": True, "metavar": "TEXELS",
        "help": "Rasterizer with --shadows: each shadow map's side in texels (1 to 16384)."}),
    "shadow_filter": (("--shadow-filter",), {
        "type": click.Choice(("none", "pcf"), case_sensitive=False), "default": "none",
        "show_default": True,
        "help": "Rasterizer with --shadows: 'pcf' softens the shadow edge by percentage-closer "
                "filtering over 3x3 texels."}),
    "fresnel": (("--fresnel",), {"is_flag": True, "default": False}),
}


def option(name, **own):
    """The click option `name` of _OPTIONS, with the command's own settings (``own``)."""
    decls, shared = _OPTIONS[name]
    return click.option(*decls, **{**shared, **own})


SCENE_FILE = click.Path(dir_okay=True, path_type=str)


def _check_output(path):
    """Fail fast, before rendering, on an output path that cannot be written."""
    path = Path(path)
    if not path.suffix:
        raise LuxelError(f"{path}: no file extension, so no image format (use .png, .jpg, ...)")
    if image_format(path.suffix) is None:
        raise LuxelError(f"{path}: unknown image format {path.suffix!r} (use .png, .jpg, ...)")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise LuxelError(f"{path}: folder {folder} does not exist")
    if path.is_dir():
        raise LuxelError(f"{path}: is a folder, not a file name")
    if not os.access(folder, os.W_OK):
        raise LuxelError(f"{path}: folder {folder} is not writable")


def _write(save, pixels, path):
    """``save(pixels, path)`` (atomic), with an OSError reported against ``path`` itself
    rather than the temporary file beside it."""
    try:
        save(pixels, path)
    except OSError as exc:
        if exc.errno == errno.EPIPE:
            raise
        reason = exc.strerror or str(exc) or type(exc).__name__
        raise LuxelError(f"{path}: cannot write the image: {reason}") from None
