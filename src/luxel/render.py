"""``lx.render``: one entry point for every renderer, with its arguments checked once."""

import numpy as np

from .errors import LuxelError
from .image import Frame
from .raster.pipeline import SPECULAR_MODELS, render_raster
from .raster.shade import SHADING_MODES
from .scene.camera import Camera
from .scene.scene import Scene

MAX_SIZE = 16384  # pixels per side; larger images would also overflow the exact edge tests


def _choice(name, value, options):
    if value not in options:
        raise LuxelError(f"render: unknown {name} {value!r}; choose one of "
                         + ", ".join(repr(o) for o in options))
    return options[value]


def _size(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise LuxelError(f"render: {name} must be a whole number of pixels, got {value!r}")
    if not 1 <= value <= MAX_SIZE:
        raise LuxelError(f"render: {name} must be between 1 and {MAX_SIZE} pixels, got {value}")
    return int(value)


def render(scene, camera, width=640, height=480, shading="phong", specular="phong",
           cull_backfaces=True):
    """Render ``scene`` through ``camera`` into a width x height Frame.

    shading: "flat" | "gouraud" | "phong" (SPEC §4); specular: "phong" (R·V)^n, eq. (24),
    or "blinn" (N·H)^n; cull_backfaces: drop triangles whose window vertices run
    clockwise (SPEC §1).
    """
    if not isinstance(scene, Scene):
        raise LuxelError(f"render: scene must be a luxel Scene, got {type(scene).__name__}")
    if not isinstance(camera, Camera):
        raise LuxelError(f"render: camera must be a luxel Camera or OrthographicCamera, "
                         f"got {type(camera).__name__}")
    width = _size("width", width)
    height = _size("height", height)
    mode = _choice("shading mode", shading, SHADING_MODES)
    specular_model = _choice("specular model", specular, SPECULAR_MODELS)
    draw = scene.flatten()
    color, fragments = render_raster(draw, camera, width, height, mode, specular_model,
                                     bool(cull_backfaces), scene.background)
    return Frame(color, fragments.depth, fragments.face, fragments.coverage)
