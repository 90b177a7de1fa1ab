"""``lx.render``: one entry point for every renderer, with its arguments checked once."""

import numpy as np

from ._numba_init import import_arraymath_without_scipy
from .errors import LuxelError
from .image import Frame
from .raster.pipeline import SPECULAR_MODELS, render_raster
from .raster.shade import SHADING_MODES
from .scene.camera import Camera
from .scene.scene import Scene

MAX_SIZE = 16384  # pixels per side; larger images would also overflow the exact edge tests


def _choice(name, value, options):
    if not isinstance(value, str) or value not in options:
        raise LuxelError(f"render: unknown {name} {value!r}; choose one of "
                         + ", ".join(repr(o) for o in options))
    return options[value]


def _size(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise LuxelError(f"render: {name} must be a whole number of pixels, got {value!r}")
    if not 1 <= value <= MAX_SIZE:
        raise LuxelError(f"render: {name} must be between 1 and {MAX_SIZE} pixels, got {value}")
    return int(value)


RENDERERS = ("raster", "raytrace")


def _whole(name, value, low, high):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not low <= value <= high:
        raise LuxelError(f"render: {name} must be a whole number from {low} to {high}, got {value!r}")
    return int(value)


def render(scene, camera, width=640, height=480, shading="phong", specular="phong",
           cull_backfaces=True, renderer="raster", max_depth=5, samples=1, shadows=True,
           fresnel=False, analytic=True, progress=None):
    """Render ``scene`` through ``camera`` into a width x height Frame.

    renderer: "raster" (the z-buffer pipeline, the default) or "raytrace" (Whitted, SPEC §6).
    specular: "phong" (R·V)^n, eq. (24), or "blinn" (N·H)^n.

    Rasterizer: shading "flat" | "gouraud" | "phong" (SPEC §4); cull_backfaces drops
    triangles whose window vertices run clockwise (SPEC §1).

    Ray tracer: max_depth bounces (a ray beyond it returns black); samples per pixel
    (1, 4, 9, ...: a stratified, jittered square grid; 1 is the pixel centre); shadows;
    fresnel (Schlick's weights for reflection/refraction); analytic: trace sphere
    primitives as exact spheres; progress(rows_done, rows) is called as rows finish.
    The ray tracer always shades per point with the exact or interpolated normal, so
    ``shading`` does not apply to it.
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
    if not isinstance(renderer, str) or renderer not in RENDERERS:
        raise LuxelError(f"render: unknown renderer {renderer!r}; choose one of "
                         + ", ".join(repr(r) for r in RENDERERS))
    import_arraymath_without_scipy()  # before the first kernel loads (see _numba_init)
    draw = scene.flatten()
    if renderer == "raytrace":
        from .raytrace.pipeline import render_raytrace
        max_depth = _whole("max_depth", max_depth, 0, 30)
        samples = _whole("samples", samples, 1, 1024)
        side = int(round(samples ** 0.5))
        if side * side != samples:
            raise LuxelError(f"render: samples must be a square number (1, 4, 9, 16, ...), "
                             f"got {samples}")
        color, depth, face_id = render_raytrace(draw, camera, width, height, specular_model,
                                                scene.background, max_depth, side, shadows,
                                                fresnel, analytic, progress)
        return Frame(color, depth, face_id, None)
    color, fragments = render_raster(draw, camera, width, height, mode, specular_model,
                                     bool(cull_backfaces), scene.background)
    return Frame(color, fragments.depth, fragments.face, fragments.coverage)
