"""``lx.render``: one entry point for every renderer, with its arguments checked once, and
the frame's memory estimated (`frame_bytes`) against what the process can get
(`available_memory`) before anything large is allocated.

``lx.render_bands`` renders a frame as bands of rows, each a Frame bit for bit equal to
those rows of the whole frame (``lx.render(..., rows=(first, end))`` renders one band), so
a frame too large for memory is rendered and written (`image.save_png_bands`) one band at
a time: the rasterizer shares the frame's vertex, clipping and shadow-map stages between
its bands and rasterizes and shades each with the frame's pixel coordinates; the ray
tracer traces each row's rays as in the whole frame."""

import numpy as np

from . import _check
from ._numba.startup import import_arraymath_without_scipy
from .errors import LuxelError
from .image import Frame
from .raster.pipeline import SPECULAR_MODELS, raster_bands
from .raster import shadows as shadow_maps
from .raster.rasterize import SAMPLE_COUNTS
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

#: Bytes per pixel of a frame: colour float32 x 3, depth float32, face int32, and the
#: rasterizer's coverage int32; the ray tracer has no coverage. (With multisampling the
#: rasterizer also keeps a face per sample and a flag per pixel; the per-sample depths live
#: in each thread's tile.)
PIXEL_BYTES = {"raster": 24, "raytrace": 20}
#: Bytes per vertex and per triangle of the tables a frame builds from the DrawList
#: (clip and window coordinates, outcodes, snapped coordinates; set-up boxes, bins).
VERTEX_BYTES, TRIANGLE_BYTES = 80, 48
#: Bytes per shadow-map texel: each map's depth float32, kept while the whole frame is
#: shaded, and of the one map being drawn what a raster frame's pixel takes (the image's
#: own rasterizer draws the maps one after another: its face, depth and coverage, and the
#: rest of what a draw allocates, measured at 13 bytes a texel of a 700² map).
MAP_TEXEL_BYTES, MAP_DRAW_BYTES = 4, PIXEL_BYTES["raster"]
#: Memory a render needs besides its buffers (kernels' scratch, the PNG encoder's bands).
OVERHEAD_BYTES = 64 << 20


#: A band of `band_rows` holds at most this many bytes of per-pixel buffers.
BAND_BYTES = 256 << 20


def pixel_bytes(renderer="raster", samples=1):
    """Bytes per pixel of a frame's buffers (PIXEL_BYTES; multisampled, the rasterizer's
    face per sample and its flag per pixel, Fragments.multisample)."""
    per_pixel = PIXEL_BYTES[renderer]
    if renderer == "raster" and samples > 1:
        per_pixel += 4 * samples + 1
    return per_pixel


def band_rows(width, height, renderer="raster", samples=1):
    """Rows per band for a banded render: as many as keep a band's buffers within
    BAND_BYTES (a multiple of the rasterizer's 16-row tiles), at least 16, at most height."""
    rows = BAND_BYTES // (width * pixel_bytes(renderer, samples)) // 16 * 16
    return int(min(height, max(16, rows)))


def frame_bytes(width, height, renderer="raster", samples=1, vertices=0, triangles=0,
                rows=None, maps=0, map_size=0):
    """An estimate of the peak memory a render of width x height allocates: its per-pixel
    buffers (pixel_bytes; of ``rows`` rows when it is rendered in bands of that many rows)
    plus the per-vertex and per-triangle tables, ``maps`` shadow maps of map_size x
    map_size texels (the frame's, whatever its bands: shadows.map_count) and a fixed
    overhead."""
    rows = height if rows is None else min(rows, height)
    return (width * rows * pixel_bytes(renderer, samples) + vertices * VERTEX_BYTES
            + triangles * TRIANGLE_BYTES + OVERHEAD_BYTES
            + (maps * MAP_TEXEL_BYTES + MAP_DRAW_BYTES) * map_size * map_size * (maps > 0))


def _read(path):
    try:
        with open(path) as fh:
            return fh.read()
    except OSError:
        return None


def _meminfo(key):
    text = _read("/proc/meminfo") or ""
    for line in text.splitlines():
        if line.startswith(key + ":"):
            return int(line.split()[1]) * 1024
    return None


def _cgroup_room():
    """memory.max - memory.current of this process's cgroup (v2), or None when unlimited."""
    for line in (_read("/proc/self/cgroup") or "").splitlines():
        if line.startswith("0::"):
            folder = "/sys/fs/cgroup" + line[3:].strip()
            limit, used = _read(folder + "/memory.max"), _read(folder + "/memory.current")
            if limit and used and limit.strip() != "max":
                return int(limit) - int(used)
    return None


def _address_space_used():
    for line in (_read("/proc/self/status") or "").splitlines():
        if line.startswith("VmSize:"):
            return int(line.split()[1]) * 1024
    return 0


def available_memory():
    """(bytes, where the figure comes from): the least of the system's available memory
    (MemAvailable in /proc/meminfo), the room under the address-space limit (RLIMIT_AS,
    ulimit -v) and under the cgroup's memory limit, whichever are set."""
    found = []
    available = _meminfo("MemAvailable")
    if available is not None:
        found.append((available, "available memory (MemAvailable)"))
    import resource      # POSIX; imported here, after the tests' monkeypatching

    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft != resource.RLIM_INFINITY:
        found.append((soft - _address_space_used(), "the address-space limit (RLIMIT_AS)"))
    room = _cgroup_room()
    if room is not None:
        found.append((room, "the cgroup's memory limit (memory.max)"))
    if not found:
        return 1 << 62, "no known limit"
    return min(found)


def _size_text(n):
    return f"{n / (1 << 30):.1f} GB" if n >= 1 << 30 else f"{max(n, 0) / (1 << 20):.0f} MB"


def check_memory(width, height, renderer, samples=1, vertices=0, triangles=0, rows=None,
                 maps=0, map_size=0):
    """LuxelError when the frame's estimated memory (in bands of ``rows`` rows, if given;
    with ``maps`` shadow maps of map_size² texels) exceeds what the process can get."""
    need = frame_bytes(width, height, renderer, samples, vertices, triangles, rows, maps,
                       map_size)
    have, source = available_memory()
    if need > have:
        how = f" in bands of {rows} rows" if rows is not None and rows < height else ""
        shadows = f" with {maps} shadow maps of {map_size}x{map_size}" if maps else ""
        smaller = " or its shadow maps" if maps else ""
        raise LuxelError(f"render: a {width}x{height} frame{how}{shadows} needs about "
                         f"{_size_text(need)} of memory, more than the {_size_text(have)} "
                         f"this process can get ({source}); render it{smaller} smaller")


def _whole(name, value, low, high):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not low <= value <= high:
        raise LuxelError(f"render: {name} must be a whole number from {low} to {high}, got {value!r}")
    return int(value)


def _edge_color(value, background):
    """The wireframe's colour: value (checked), or white on a dark background and black on a
    light one (Rec. 709 luma below or above 0.5)."""
    if value is None:
        luma = float(np.dot(np.clip(background, 0.0, 1.0), (0.2126, 0.7152, 0.0722)))
        return (1.0, 1.0, 1.0) if luma < 0.5 else (0.0, 0.0, 0.0)
    return tuple(float(c) for c in np.clip(_check.colour("render", "edge_color", value), 0, 1))


def render(scene, camera, width=640, height=480, shading="phong", specular="phong",
           cull_backfaces=True, renderer="raster", max_depth=5, samples=1, shadows=None,
           fresnel=False, analytic=True, progress=None, edges=False, edge_color=None,
           shadow_map_size=shadow_maps.DEFAULT_SIZE, shadow_filter="none", rows=None):
    """Render ``scene`` through ``camera`` into a width x height Frame.

    rows = (first, end): only image rows first ... end − 1 (row 0 at the top) of the width x
    height frame, as a Frame of end − first rows, bit for bit those rows of the whole
    frame's (render_bands renders all of a frame that way).

    renderer: "raster" (the z-buffer pipeline, the default) or "raytrace" (Whitted, SPEC §6).
    specular: "phong" (R·V)^n, eq. (24), or "blinn" (N·H)^n.

    Rasterizer: shading "flat" | "gouraud" | "phong" (SPEC §4); cull_backfaces drops
    triangles whose window vertices run clockwise (SPEC §1); samples 1, 2, 4, 8 or 16:
    multisampling as GL does it (SPEC §1): coverage and depth at each of GL's standard
    sample points, the shading once per pixel and triangle at the pixel centre, the
    samples' colours averaged. With samples > 1 the Frame's depth and face_id are the
    pixel's nearest sample's (its smallest depth and that sample's face; −1 and 1.0 where
    no sample is covered) and coverage counts the triangles that cover any sample.
    shadows (None, the default, or False: none; True: shadow maps, SPEC §4): a light's
    diffuse and specular terms drop out where its shadow map says the point is occluded
    (orthographic maps for directional lights, perspective for spot lights, cube maps for
    point lights; shadow_map_size texels square, 1 to 16384; shadow_filter "none" or
    "pcf", 3x3 percentage-closer filtering). A frame that does not ask has no shadows.
    edges: overlay each drawn triangle's edges as 1-pixel lines in edge_color (an RGB
    colour; None: white on a dark background, black on a light one), depth-tested against
    the surface with a small offset; shading "wireframe" draws the edges alone (over the
    background, hidden lines removed).

    Ray tracer: max_depth bounces (a ray beyond it returns black); samples per pixel
    (1, 4, 9, ...: a stratified, jittered square grid; 1 is the pixel centre); shadows
    (None, the default, means on for the ray tracer);
    fresnel (Schlick's weights for reflection/refraction); analytic: trace sphere
    primitives as exact spheres; progress(rows_done, rows) is called as rows finish.
    The ray tracer always shades per point with the exact or interpolated normal, so
    ``shading`` does not apply to it.
    """
    if rows is not None:
        rows = _rows(rows, height)
    job = checked_job("render", scene, camera, width, height, shading, specular,
                      cull_backfaces, renderer, max_depth, samples, shadows, fresnel, analytic,
                      progress, edges, edge_color, rows=None if rows is None else rows[1] - rows[0])
    _shadow_options(job, shadows, shadow_map_size, shadow_filter)
    if rows is None:
        return run_job(job)
    return next(run_bands(job, [rows]))[1]


def render_bands(scene, camera, width=640, height=480, rows=None, **options):
    """Render ``scene`` through ``camera`` as a width x height frame in bands of ``rows``
    rows (default `band_rows`: a band's buffers within BAND_BYTES): yields (first row,
    Frame of its rows) from the top down, each Frame bit for bit those rows of
    ``render(scene, camera, width, height, **options)``. Only one band's buffers are
    needed at a time (drop each Frame before taking the next); the memory check counts one
    band. ``options`` are render's; progress(rows_done, height) is called as rows finish."""
    import inspect

    try:
        bound = inspect.signature(render).bind(scene, camera, width, height, **options)
    except TypeError as exc:
        raise LuxelError(f"render_bands: {exc}") from None
    bound.apply_defaults()
    a = bound.arguments
    if a["rows"] is not None:
        raise LuxelError("render_bands: rows is the band height here, a number")
    height = _size("height", height)
    if rows is None:
        renderer, samples = a["renderer"], a["samples"]
        rows = band_rows(_size("width", width), height,
                         renderer if renderer in RENDERERS else "raster",
                         samples if isinstance(samples, int) else 1)
    rows = _whole("rows", rows, 1, height)
    job = checked_job("render_bands", *(a[k] for k in _CHECKED_ARGS), rows=rows)
    _shadow_options(job, a["shadows"], a["shadow_map_size"], a["shadow_filter"])
    bands = [(first, min(first + rows, height)) for first in range(0, height, rows)]
    yield from run_bands(job, bands, a["progress"])


#: render's arguments that checked_job takes, in its order.
_CHECKED_ARGS = ("scene", "camera", "width", "height", "shading", "specular", "cull_backfaces",
                 "renderer", "max_depth", "samples", "shadows", "fresnel", "analytic",
                 "progress", "edges", "edge_color")


def _rows(rows, height):
    try:
        first, end = (int(r) for r in rows)
    except (TypeError, ValueError):
        raise LuxelError(f"render: rows must be (first, end), got {rows!r}") from None
    if not 0 <= first < end <= height:
        raise LuxelError(f"render: rows must be (first, end) with 0 <= first < end <= height "
                         f"({height}), got {rows!r}")
    return first, end


def _shadow_options(job, shadows, shadow_map_size, shadow_filter):
    if job["renderer"] == "raster":
        options = (shadow_maps.check_size(shadow_map_size), shadow_maps.check_filter(shadow_filter))
        job["shadow_maps"] = options if shadows else None


def checked_job(caller, *args, rows=None):
    """render's arguments (in render's order, after ``caller``) checked once, as the dict
    run_job takes: a LuxelError naming ``caller`` otherwise. lx.explain checks its
    arguments with the same function. rows: the rows of a band, when the frame is
    rendered in bands (its memory is then one band's)."""
    try:
        job = _checked(*args, rows=rows)
    except LuxelError as exc:
        raise _named(exc, caller) from None
    job["caller"] = caller
    return job


def _named(exc, caller):
    """The LuxelError ``exc`` of render's checks, naming ``caller`` instead."""
    message = str(exc)
    if caller != "render" and message.startswith("render:"):
        message = caller + ":" + message[len("render:"):]
    return LuxelError(message)


def _checked(scene, camera, width, height, shading, specular, cull_backfaces, renderer,
             max_depth, samples, shadows, fresnel, analytic, progress, edges, edge_color,
             rows=None):
    if not isinstance(scene, Scene):
        raise LuxelError(f"render: scene must be a luxel Scene, got {type(scene).__name__}")
    if not isinstance(camera, Camera):
        raise LuxelError(f"render: camera must be a luxel Camera or OrthographicCamera, "
                         f"got {type(camera).__name__}")
    width = _size("width", width)
    height = _size("height", height)
    job = dict(scene=scene, camera=camera, width=width, height=height, shading=shading,
               mode=_choice("shading mode", shading, SHADING_MODES), specular=specular,
               specular_model=_choice("specular model", specular, SPECULAR_MODELS),
               renderer=renderer, progress=progress)
    if not isinstance(renderer, str) or renderer not in RENDERERS:
        raise LuxelError(f"render: unknown renderer {renderer!r}; choose one of "
                         + ", ".join(repr(r) for r in RENDERERS))
    import_arraymath_without_scipy()  # before the first kernel loads (see _numba.startup)
    check_memory(width, height, renderer, samples if isinstance(samples, int) else 1,
                 rows=rows)
    draw = job["draw"] = scene.flatten()
    check_memory(width, height, renderer, samples if isinstance(samples, int) else 1,
                 len(draw.positions), len(draw.faces), rows)
    if renderer == "raytrace":
        if shading == "wireframe" or edges:
            raise LuxelError("render: wireframe and edges are the rasterizer's "
                             "(renderer='raster')")
        job["shadows"] = True if shadows is None else bool(shadows)
        job["max_depth"] = _whole("max_depth", max_depth, 0, 30)
        samples = _whole("samples", samples, 1, 1024)
        side = job["side"] = int(round(samples ** 0.5))
        if side * side != samples:
            raise LuxelError(f"render: samples must be a square number (1, 4, 9, 16, ...), "
                             f"got {samples}")
        job.update(fresnel=fresnel, analytic=analytic)
        return job
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) \
            or samples not in SAMPLE_COUNTS:
        raise LuxelError(f"render: samples must be one of {', '.join(map(str, SAMPLE_COUNTS))} "
                         f"for the rasterizer (multisampling), got {samples!r}")
    job["samples"] = int(samples)
    job["edge_rgb"] = None
    if edges or shading == "wireframe":
        job["edge_rgb"] = _edge_color(edge_color, scene.background)
    job["cull_backfaces"] = bool(cull_backfaces)
    return job


def run_job(job, terms=None):
    """Render a checked job (checked_job) → Frame. terms: None, or the float32 array the
    same kernels fill with each term of eq. (26) beside the colour (lx.explain)."""
    return next(run_bands(job, [(0, job["height"])], job["progress"], terms))[1]


def run_bands(job, bands, progress=None, terms=None):
    """Render a checked job's image rows band by band: yields (first, Frame of rows [first,
    end)) for each (first, end) of ``bands``; progress(rows done, height) after each band
    (the ray tracer's also within a band); terms as for run_job (one band, the frame)."""
    draw, camera, width, height = job["draw"], job["camera"], job["width"], job["height"]
    background = job["scene"].background
    if job["renderer"] == "raytrace":
        from .raytrace.pipeline import render_raytrace
        for first, end in bands:
            within = None if progress is None else \
                (lambda done, _, first=first: progress(first + done, height))
            color, depth, face_id = render_raytrace(
                draw, camera, width, height, job["specular_model"], background,
                job["max_depth"], job["side"], job["shadows"], job["fresnel"], job["analytic"],
                within, terms, (first, end))
            yield first, Frame(color, depth, face_id, None, renderer="raytrace")
        return
    draw = draw.for_camera(camera, width / height)  # infinite planes, as quads in view
    if job.get("shadow_maps") is not None and len(draw.lights):  # the maps' memory too
        try:
            check_memory(width, height, "raster", job["samples"], len(draw.positions),
                         len(draw.faces), max(end - first for first, end in bands),
                         shadow_maps.map_count(draw.lights), job["shadow_maps"][0])
        except LuxelError as exc:
            raise _named(exc, job.get("caller", "render")) from None
    frames = raster_bands(draw, camera, width, height, job["mode"], job["specular_model"],
                          job["cull_backfaces"], background, bands, job["samples"],
                          job["edge_rgb"], terms, job.get("shadow_maps"))
    for (first, end), (color, fragments) in zip(bands, frames):
        frame = Frame(color, fragments.depth, fragments.face, fragments.coverage,
                      renderer="raster", shading=job["shading"])
        del color, fragments
        yield first, frame
        del frame  # the next band may reuse its buffers once the caller drops it too
        if progress is not None and len(bands) > 1:
            progress(end, height)
