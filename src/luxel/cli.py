"""The ``luxel`` command line.

    luxel demo -o demo.png                 # flat | Gouraud | Phong, side by side
    luxel demo --shading phong -o p.png    # one mode, one plain image
    luxel render scene.yaml -o out.png     # a scene file (luxel.scene.io), one image
    luxel render model.glb -o out.png      # a mesh file as it is (Scene.load_model)
    luxel info scene.yaml [--json]         # what a scene (or mesh) file holds; a validator
    luxel explain scene.yaml -o terms.png  # eq. (26) term by term, a labelled contact sheet
    luxel plot-transforms "rotate2d(30deg, about=(1, 1))" "scale2d(2, 1)" -o steps.png

``main`` is a click group: a new command is one more ``@main.command()`` function.
Errors the user can fix — a ``LuxelError``, a bad option value, a file that cannot be
written — end as ONE line on stderr, ``luxel: error: <message>``, with exit status 2
and no traceback. Progress goes to stderr and only when it is a terminal; stdout gets
one line per written file (path, size, time).
"""

import atexit
import errno
import gc
import os
import signal
import sys
import time
from pathlib import Path

import click

from . import __version__
from .errors import LuxelError
from .image import image_format
from .render import MAX_SIZE, RENDERERS

EXIT_USAGE = 2  # bad input of any kind: option values, scene data, unwritable output

SHADINGS = ("flat", "gouraud", "phong")
RENDER_SHADINGS = SHADINGS + ("wireframe",)  # luxel render also draws the edges alone
SPECULARS = ("phong", "blinn")


def _fail(message):
    """Print ``luxel: error: <message>`` (one line) to stderr and exit with status 2."""
    line = " ".join(str(message).split())
    click.echo(f"luxel: error: {line}", err=True)
    sys.exit(EXIT_USAGE)


def _os_message(exc):
    """One line for an OSError: 'path: reason'."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    name = exc.filename
    return f"{name}: {reason}" if name else reason


#: The collector's first-generation threshold in the luxel process (CPython's is 700).
GC_THRESHOLD0 = 10_000


def _tune_collector():
    """Garbage-collector settings for a short-lived process (the ``luxel`` command).

    Every object that exists now (what numpy, Numba and pydantic made at import) and,
    once, at exit every object left then is frozen: the collector never scans them
    again — CPython's final collections over them took a few tenths of a second at exit.
    The first generation collects after GC_THRESHOLD0 allocations instead of 700: a
    first run, while Numba compiles, then spends ~0.8 s instead of ~1.4 s in the
    collector for ~5 MB more peak memory. Objects are still freed by reference counting,
    atexit handlers still run, and the system takes back the memory of any cycles left."""
    gc.freeze()
    gc.set_threshold(GC_THRESHOLD0, *gc.get_threshold()[1:])
    if not getattr(_tune_collector, "registered", False):
        atexit.register(gc.freeze)
        _tune_collector.registered = True


class Terminated(BaseException):
    """Raised in the main thread when SIGTERM or SIGHUP arrives, as KeyboardInterrupt is for
    SIGINT: it unwinds the program (an atomic write removes its temporary file on the way)
    and `LuxelGroup.main` exits with 128 + the signal's number."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


#: Signals that end the program as SIGINT does: exit status 128 + number (143, 129).
TERMINATING = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP")
                    if hasattr(signal, name))


def _terminate(signum, frame):
    for other in TERMINATING + (signal.SIGINT,):   # no second signal during the clean-up
        signal.signal(other, signal.SIG_IGN)
    raise Terminated(signum)


def _handle_signals():
    """SIGTERM and SIGHUP raise Terminated (only in the main thread, where Python runs
    signal handlers; an embedding program's own handlers are kept elsewhere)."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        return
    for signum in TERMINATING:
        if signal.getsignal(signum) in (signal.SIG_DFL, None):
            signal.signal(signum, _terminate)


class LuxelGroup(click.Group):
    """A click group whose errors are one line each (``luxel: error: ...``, exit 2)."""

    def __call__(self, *args, **kwargs):
        """The program itself (the ``luxel`` script, ``python -m luxel``); tests that
        invoke ``main.main`` directly keep the collector as it is."""
        _tune_collector()
        return super().__call__(*args, **kwargs)

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:  # the caller handles exceptions itself
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        _handle_signals()
        try:
            rv = super().main(args, prog_name or "luxel", complete_var, standalone_mode=False,
                              **extra)
        except Terminated as exc:
            name = signal.Signals(exc.signum).name
            click.echo(f"luxel: stopped by {name}", err=True)
            sys.exit(128 + exc.signum)
        except MemoryError as exc:
            detail = " ".join(str(exc).split())
            _fail("out of memory" + (f": {detail}" if detail else "")
                  + " (try a smaller --width/--height)")
        except click.exceptions.NoArgsIsHelpError as exc:  # bare `luxel`: the help, as click does
            exc.show()
            sys.exit(exc.exit_code)
        except click.UsageError as exc:
            hint = ""
            if exc.ctx is not None:
                hint = f" (see '{exc.ctx.command_path} --help')"
            _fail(exc.format_message() + hint)
        except click.ClickException as exc:
            _fail(exc.format_message())
        except LuxelError as exc:
            _fail(exc)
        except click.Abort:
            click.echo("luxel: interrupted", err=True)
            sys.exit(130)
        except OSError as exc:
            if exc.errno == errno.EPIPE:  # output piped into `head` etc.: quietly stop
                sys.exit(1)
            _fail(_os_message(exc))
        sys.exit(rv if isinstance(rv, int) else 0)


def _maybe_terminal():
    """False when rich would surely find that stderr is not a terminal (so rich, tens of
    milliseconds of imports, need not be loaded to ask): no TTY_COMPATIBLE=1, no
    FORCE_COLOR and no tty. True means: ask rich."""
    if os.environ.get("TTY_COMPATIBLE") == "1" or os.environ.get("FORCE_COLOR"):
        return True
    try:
        return bool(sys.stderr.isatty())
    except (AttributeError, ValueError):  # no stream, or a closed one
        return False


def _progress_console():
    """A rich console on stderr, or None when stderr is not a terminal (keeps logs clean)."""
    if not _maybe_terminal():
        return None
    from rich.console import Console

    console = Console(stderr=True)
    return console if console.is_terminal else None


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


@click.group(cls=LuxelGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "-V", "--version", prog_name="luxel",
                      message="%(prog)s %(version)s", help="Show luxel's version and exit.")
def main():
    """luxel: a classical CPU rendering pipeline (transforms, the elementary illumination
    model of eq. (26), flat / Gouraud / Phong shading).

    Run 'luxel COMMAND --help' for a command's options.
    """


def run():
    """The ``luxel`` program (the script, ``python -m luxel``): ``main``, and then the process
    ends at once with main's exit status. Python's own shutdown would spend ~20 ms more
    tearing down the modules and objects of numpy, Numba and pydantic, memory the system
    takes back anyway; what of it can be seen still happens: the atexit handlers run and
    stdout and stderr are flushed. (``main`` itself still raises SystemExit, for callers
    that embed it; an exception other than SystemExit, or a Python thread still running,
    leaves through the usual shutdown.)"""
    try:
        main()
    except SystemExit as exc:
        code = exc.code
        if not (code is None or isinstance(code, int)) or _python_threads_running():
            raise
    else:
        code = 0
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (AttributeError, OSError, ValueError):  # no stream, a closed one or pipe
            pass
    os._exit(code or 0)


def _python_threads_running():
    """True when a Python thread other than this one runs (only the usual shutdown waits
    for it); Numba's worker threads are not Python threads."""
    threading = sys.modules.get("threading")
    return threading is not None and threading.active_count() > 1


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


@main.command(short_help="Render one sphere under flat, Gouraud and Phong shading, side by side.")
@option("output", default=Path("demo.png"), show_default=True, help=_WRITTEN)
@option("width", default=480, help="Width of EACH panel in pixels (the strip is three panels wide).")
@option("height", default=480,
        help="Height of EACH panel in pixels (the strip adds a label band below).")
@option("specular")
@option("srgb")
@click.option("--shading", type=click.Choice(SHADINGS, case_sensitive=False), default=None,
              help="Render only this shading mode, as one plain image of --width x --height "
                   "with no labels, instead of the three-panel strip.")
def demo(output, width, height, specular, srgb, shading):
    """Render the demo: one coarse sphere (24 x 12) lit by a warm key and a cool fill point
    light, under flat shading (facets), Gouraud (smeared or missed highlights) and Phong
    (crisp highlights), side by side with a label under each panel.

    --width and --height are the size of each panel; the strip is 3 x width wide.
    """
    from .demo import render_demo, render_panel
    from .image import save_image

    specular = specular.lower()
    _check_output(output)
    console = _progress_console()
    start = time.perf_counter()
    if shading is None:
        what = "flat | Gouraud | Phong strip"
        if console is None:
            pixels = render_demo(width, height, specular=specular, srgb=srgb)
        else:
            from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

            with Progress(TextColumn("[bold]luxel demo[/] {task.description}"), BarColumn(),
                          TextColumn("{task.completed}/{task.total}"), TimeElapsedColumn(),
                          console=console, transient=True) as bar:
                task = bar.add_task("rendering", total=3)

                hint = next(filter(None, (_first_run_hint("raster", mode, seconds=20)
                                          for mode in SHADINGS)), "")  # three modes

                def progress(done, total, label):
                    bar.update(task, completed=done, total=total,
                               description=f"rendering {label}{hint}" if done < total else "done")

                pixels = render_demo(width, height, specular=specular, srgb=srgb,
                                     progress=progress)
    else:
        shading = shading.lower()
        what = f"{shading} shading"
        if console is None:
            pixels = render_panel(shading, width, height, specular=specular, srgb=srgb)
        else:
            with console.status(f"luxel demo: rendering {shading}"
                                + _first_run_hint("raster", shading)):
                pixels = render_panel(shading, width, height, specular=specular, srgb=srgb)
    _write(save_image, pixels, output)
    seconds = time.perf_counter() - start
    h, w = pixels.shape[:2]
    click.echo(f"wrote {output} ({w}x{h}, {what}) in {seconds:.2f} s")


# ================================================================ scene files

# Which camera a render looks through, and what `luxel info` prints, live in the library
# (luxel.scene.framing, luxel.scene.io.describe); the CLI's names for them stay.
from .scene.framing import AUTO_DIRECTION, AUTO_FOVY_DEGREES, auto_camera, pick_camera  # noqa: E402,F401


def describe_scene(scene, label):
    """`luxel.scene.io.describe.describe_scene` (imported when used: it loads pydantic)."""
    from .scene.io.describe import describe_scene
    return describe_scene(scene, label)


def format_scene_info(info):
    """`luxel.scene.io.describe.format_scene_info`."""
    from .scene.io.describe import format_scene_info
    return format_scene_info(info)


def _is_model(path):
    """A mesh file (OBJ, PLY, STL, OFF, glTF/GLB) rather than a scene file, by extension."""
    from .geometry.io import SUPPORTED_EXTENSIONS

    return Path(path).suffix.lower() in SUPPORTED_EXTENSIONS


def _load_scene(path):
    """The Scene in the file at `path`: a scene file, or a mesh file as `Scene.load_model`
    makes it (its own materials, a key and a fill light, the automatic camera); any
    problem is the reader's own one-line LuxelError, which the group prints as it is."""
    from .scene.scene import Scene

    return Scene.load_model(path) if _is_model(path) else Scene.from_file(path)



def _first_run_hint(renderer, shading, seconds=None):
    """' (first run: compiling, ~N s)' when the kernels this render needs are not compiled
    yet, else '' (a first render waits 13-25 s on Numba, with nothing else to show for it).
    seconds: how long to announce (default: one render's compile, as the README gives it)."""
    from ._numba.jitcache import compiled

    if renderer == "raster":
        from .raster.edges import draw_edges
        from .raster.shade import SHADERS, SHADING_MODES
        kernel, typical = SHADERS.get(SHADING_MODES[shading], draw_edges), 15
    else:
        from .raytrace.trace import render_rows
        kernel, typical = render_rows, 25
    if compiled(kernel):
        return ""
    return f" (first run: compiling, ~{seconds or typical} s)"


class _Spinner:
    """A rich spinner on `console` that appears only after `delay` seconds (so quick
    renders print nothing); a no-op when `console` is None (stderr is not a terminal)."""

    def __init__(self, console, delay=0.4):
        self.console, self.delay = console, delay
        self.status, self.timer, self.text = None, None, ""
        import threading
        self.lock = threading.Lock()

    def echo(self, line):
        """A line on stderr, above the spinner when it shows."""
        with self.lock:
            if self.status is not None:
                self.console.print(line, markup=False, highlight=False)
            else:
                click.echo(line, err=True)

    def update(self, text):
        with self.lock:
            self.text = text
            if self.status is not None:
                self.status.update(text)

    def _show(self):
        with self.lock:
            if self.timer is not None:
                self.status = self.console.status(self.text)
                self.status.start()

    def __enter__(self):
        if self.console is not None:
            import threading
            self.timer = threading.Timer(self.delay, self._show)
            self.timer.daemon = True
            self.timer.start()
        return self

    def __exit__(self, *exc):
        if self.console is None:
            return False
        with self.lock:
            if self.timer is not None:
                self.timer.cancel()
            self.timer = None
            if self.status is not None:
                self.status.stop()
                self.status = None
        return False


class _RayProgress:
    """The ray tracer's progress bar (rows done, primary rays/s, time left) on a terminal,
    shown once a render has run for more than about a second; otherwise nothing. Called
    as progress(rows_done, rows) between row bands."""

    def __init__(self, console, spinner, rays_per_row, unit="Mrays/s", delay=1.0):
        self.console, self.spinner, self.rays_per_row = console, spinner, rays_per_row
        self.unit, self.delay, self.bar, self.task = unit, delay, None, None

    def __enter__(self):
        self.start = time.perf_counter()
        return self if self.console is not None else None

    def __call__(self, done, total):
        elapsed = time.perf_counter() - self.start
        if self.bar is None:
            if elapsed < self.delay or done >= total:
                return
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                       TimeRemainingColumn)
            self.spinner.__exit__(None, None, None)  # the bar replaces the spinner
            self.bar = Progress(TextColumn("luxel render: rows"), BarColumn(),
                                MofNCompleteColumn(), TextColumn("{task.fields[rate]}"),
                                TimeRemainingColumn(), console=self.console, transient=True)
            self.bar.start()
            self.task = self.bar.add_task("trace", total=total, rate="")
        rate = done * self.rays_per_row / max(elapsed, 1e-9) / 1e6
        self.bar.update(self.task, completed=done, rate=f"{rate:.2f} {self.unit}")

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.stop()
        return False


SCENE_FILE = click.Path(dir_okay=True, path_type=str)


def _ray_materials_hint(drawn, spinner):
    """A one-line note on stderr when a rasterized scene draws mirrors or glass: the
    rasterizer ignores kr and kt (SPEC §6), so they show as their local colour only."""
    names = []
    for node, _, material in drawn:
        if (material.reflectivity > 0).any() or (material.transparency > 0).any():
            label = node.name or node.mesh.name or "a node"
            if label not in names:
                names.append(label)
    if names:
        shown = ", ".join(names[:3]) + (", ..." if len(names) > 3 else "")
        spinner.echo(f"luxel: note: {shown} {'is' if len(names) == 1 else 'are'} mirror or "
                     f"glass (reflectivity or transparency > 0), which the rasterizer does not "
                     f"show; '--renderer raytrace' does")


def _open_scene(spinner, command, scene, camera_name):
    """(Scene, camera name, camera) of the scene file for ``luxel <command>``."""
    spinner.update(f"luxel {command}: loading {scene}")
    loaded = _load_scene(scene)
    return (loaded, *pick_camera(loaded, scene, camera_name))


@main.command(short_help="Render a scene file (YAML or JSON) to an image.")
@click.argument("scene", type=SCENE_FILE, metavar="SCENE")
@option("output", default=None, help=_WRITTEN + " [default: the scene file's name with .png, "
                                                 "in the current folder]")
@option("width", default=640, help="Image width in pixels.")
@option("height", default=480, help="Image height in pixels.")
@click.option("--shading", type=click.Choice(RENDER_SHADINGS, case_sensitive=False),
              default="phong", show_default=True,
              help="Shading mode (SPEC §4): 'flat' evaluates eq. (26) once per triangle, "
                   "'gouraud' at the vertices and interpolates the colours, 'phong' at every "
                   "pixel with interpolated normals; 'wireframe' draws only the triangles' "
                   "edges (hidden lines removed).")
@option("specular")
@option("camera", help="Which of the file's cameras to look through (its name under 'cameras:'; "
                       "a single 'camera:' is named 'default'). [default: the first one listed; "
                       "a file with no camera is framed automatically: see 'luxel info']")
@option("srgb")
@option("cull", help="Back-face culling: --no-cull also draws triangles seen from behind "
                     "(open meshes, single-sided planes seen from below). Rasterizer only.")
@option("renderer", help="'raster': the z-buffer pipeline with --shading; 'raytrace': the "
                         "Whitted ray tracer (shadows, mirror reflection, refraction; SPEC §6).")
@option("max_depth",
        help="Ray tracer: reflection/refraction bounces; a ray beyond them returns black.")
@click.option("--samples", type=click.IntRange(1, 1024), default=1, show_default=True,
              help="Samples per pixel. Rasterizer: 1, 2, 4, 8 or 16, multisampling as GL does "
                   "it (coverage and depth per sample, shading once per pixel). Ray tracer: a "
                   "square number (1, 4, 9, 16, ...) laid out as a jittered grid; 1 traces the "
                   "pixel centre.")
@option("shadows", default=None,
        help="Cast shadows. Ray tracer: shadow rays (transparent occluders pass kt of the "
             "light), on unless --no-shadows. Rasterizer: shadow maps, off unless --shadows.")
@option("shadow_map_size")
@option("shadow_filter")
@click.option("--edges", is_flag=True, default=False,
              help="Rasterizer: draw each triangle's edges over the shaded image.")
@option("fresnel", help="Ray tracer: Schlick's Fresnel weights for reflection and refraction.")
@click.option("--frame", type=int, default=None, metavar="K",
              help="Render frame K of the file's animation (its 'animation:' section) as a "
                   "still: the same pixels as frame K of 'luxel animate'. [default: the scene "
                   "as the file writes it, before any track applies]")
@click.option("--workers", type=click.IntRange(1, 512), default=None, metavar="N",
              help="Render the image's bands of rows on a Dask LocalCluster of N worker "
                   "processes on this machine, assembled into the PNG as they come.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Render the image's bands on the existing Dask cluster whose scheduler "
                   "is at ADDRESS (tcp://HOST:PORT).")
def render(scene, output, width, height, shading, specular, camera_name, srgb, cull, renderer,
           max_depth, samples, shadows, shadow_map_size, shadow_filter, edges, fresnel, frame,
           workers, scheduler):
    """Render the scene file SCENE (luxel's YAML scene format, or JSON in the same
    structure) through one of its cameras and write one image. SCENE may also be a mesh
    file (.obj, .ply, .stl, .off, .gltf, .glb): it is shown with its own materials (OBJ's
    MTL, glTF's base colour), a key and a fill light and the automatic camera.

    A problem in the file is reported as one line, file:line:column: where: what, with
    exit status 2. A file with no camera is rendered through a perspective camera that
    frames the whole scene (its world bounding box) from the front, a little right and
    above; 'luxel info SCENE' shows it.

    A PNG of 8 megapixels or more is rendered and written in bands of rows (the same
    pixels as one piece, a band's memory at a time); --workers or --scheduler render the
    bands on Dask workers.
    """
    from .image import BANDED_PIXELS

    shading, specular = shading.lower(), specular.lower()
    if output is None:
        output = Path(Path(scene).stem + ".png")
    _check_output(output)
    distributed = workers is not None or scheduler is not None
    if workers is not None and scheduler is not None:
        raise LuxelError("give --workers N or --scheduler ADDRESS, not both")
    png = image_format(output.suffix) == "PNG"
    if distributed and not png:
        raise LuxelError(f"{output}: --workers and --scheduler write a PNG (.png), band by band")
    banded = distributed or (png and width * height >= BANDED_PIXELS)
    console = _progress_console()
    start = time.perf_counter()
    with _Spinner(console) as spinner:
        spinner.update(f"luxel render: loading {scene}")
        loaded = _load_scene(scene)
        if frame is not None:
            loaded = _scene_at(loaded, scene, frame)
        name, camera = pick_camera(loaded, scene, camera_name)
        drawn = loaded.nodes()
        triangles = sum(node.mesh.triangle_count for node, _, _ in drawn)
        if renderer == "raster":
            _ray_materials_hint(drawn, spinner)
        what = shading if renderer == "raster" else "ray traced"
        spinner.update(f"luxel render: {triangles:,} triangles, {width}x{height}, {what}"
                       + _first_run_hint(renderer, shading))
        rendered = time.perf_counter()
        options = dict(width=width, height=height, shading=shading, specular=specular,
                       cull_backfaces=cull, renderer=renderer, max_depth=max_depth,
                       samples=samples, shadows=shadows, fresnel=fresnel, edges=edges,
                       shadow_map_size=shadow_map_size, shadow_filter=shadow_filter.lower())
        unit = "Mrays/s" if renderer == "raytrace" else "Mpx/s"
        with _RayProgress(console, spinner, width * samples if unit == "Mrays/s" else width,
                          unit) as progress:
            if banded:
                spinner.update(f"luxel render: rendering {output} in bands")
                _render_bands(loaded, camera_name, scene, camera, srgb, options, output,
                              progress, workers, scheduler, spinner)
            else:
                from .render import render as render_scene
                still = render_scene(loaded, camera, progress=progress, **options)
        rendered = time.perf_counter() - rendered
        if not banded:
            spinner.update(f"luxel render: writing {output}")
            _write(lambda _, path: still.save(path, srgb=srgb), None, output)
    seconds = time.perf_counter() - start
    how = f"{shading} shading" if renderer == "raster" else f"ray traced, depth {max_depth}"
    click.echo(f"wrote {output} ({width}x{height}, {triangles:,} triangles, {how}, "
               f"camera {name!r}) in {seconds:.2f} s (render {rendered:.2f} s)")


def _band_pixels(bands, srgb):
    """uint8 rows of each (first, Frame) of ``bands``, each Frame dropped before the next
    band is rendered (so the buffer pool can hand its memory to the next)."""
    for _, band in bands:
        pixels = band.to_uint8(srgb)
        del band
        yield pixels


def _render_bands(loaded, camera_name, label, camera, srgb, options, output, progress,
                  workers, scheduler, spinner):
    """`render`'s large or distributed still: bands of rows into the PNG as they come, from
    this process (lx.render_bands) or from Dask workers (distributed.render_bands)."""
    from .image import save_png_bands
    from .render import band_rows, render_bands

    width, height = options["width"], options["height"]
    if workers is None and scheduler is None:
        blocks = _band_pixels(render_bands(loaded, camera, progress=progress, **options), srgb)
        return _write(lambda _, path: save_png_bands(path, height, width, blocks), None, output)
    from . import distributed as dd

    rows = band_rows(width, height, options["renderer"], options["samples"])
    bands = [(first, min(first + rows, height)) for first in range(0, height, rows)]
    spinner.update(f"luxel render: starting the Dask workers" if workers else
                   f"luxel render: connecting to {scheduler}")
    client, cluster = dd.connect(workers, scheduler)
    try:
        data = dd.scatter_scene(client, loaded)       # already at --frame
        spinner.update(f"luxel render: warming up the workers")
        report, first = dd.warm(client, data, None, camera_name, label, srgb,
                                {**options, "rows": bands[0]})
        for address, host, seconds, cold in report:
            spinner.echo(f"luxel render: warm-up: worker {address} ({host}): kernels "
                         f"{'compiled' if cold else 'loaded'} in {seconds:.2f} s")
        spinner.update(f"luxel render: {len(bands)} bands on {len(report)} workers")

        def blocks():
            yield first
            done = bands[0][1]
            for (_, end), pixels in zip(bands[1:], dd.render_bands(
                    client, data, bands[1:], None, camera_name, label, srgb, **options)):
                if progress is not None:
                    progress(done, height)
                done = end
                yield pixels
            if progress is not None:
                progress(height, height)

        _write(lambda _, path: save_png_bands(path, height, width, blocks()), None, output)
    finally:
        dd.close(client, cluster)


@main.command(short_help="Every term of eq. (26) of a scene as a labelled contact sheet.")
@click.argument("scene", type=SCENE_FILE, metavar="SCENE")
@option("output", default=None,
        help="Image file for the contact sheet (.png, .jpg, ...), written atomically. "
             "[default: the scene file's name with -terms.png, in the current folder]")
@option("width", default=320, help="Width of each panel's render in pixels.")
@option("height", default=240, help="Height of each panel's render in pixels.")
@click.option("--shading", type=click.Choice(SHADINGS, case_sensitive=False), default="phong",
              show_default=True, help="Shading mode (SPEC §4), as for 'luxel render'.")
@option("specular", help="'phong' (R·V)^n or 'blinn' (N·H)^n.")
@option("camera", help="Which of the file's cameras to look through, as for 'luxel render'.")
@option("renderer", help="'raster', or 'raytrace' (adds each light's shadow verdict and the "
                         "first hit's local, reflected and refracted colour).")
@click.option("--light", "lights", type=int, multiple=True, metavar="K",
              help="Show only light K's panels (0 is the file's first light; repeat for "
                   "several). [default: every light]")
@option("srgb", help="Show the colour panels sRGB-encoded (default: linear, as the render).")
@option("cull", help="Back-face culling (rasterizer).")
@option("max_depth", help="Ray tracer: reflection/refraction bounces.")
@option("shadows", default=None,
        help="Cast shadows, as for 'luxel render': ray tracer: shadow rays, on unless "
             "--no-shadows; rasterizer: shadow maps, off unless --shadows. Each light's panels "
             "then show its visibility s.")
@option("shadow_map_size")
@option("shadow_filter")
@option("fresnel", help="Ray tracer: Schlick's Fresnel weights.")
def explain(scene, output, width, height, shading, specular, camera_name, renderer, lights, srgb,
            cull, max_depth, shadows, shadow_map_size, shadow_filter, fresnel):
    """Render the scene file SCENE once and write a contact sheet of eq. (26) term by term:
    ambient, diffuse, specular and emission, each light's diffuse and specular with its
    formula, its attenuation, N·L and R·V in false colour, and the combined image last.
    Colour panels share the render's scale (linear, clamped to [0, 1]); nothing is
    normalised per panel. Errors are one line, exit status 2, as for 'luxel render'.
    """
    from .explain import explain as explain_scene
    from .sheet import PANEL_INCHES, selected_lights

    shading, specular = shading.lower(), specular.lower()
    if output is None:
        output = Path(Path(scene).stem + "-terms.png")
    _check_output(output)
    console = _progress_console()
    start = time.perf_counter()
    with _Spinner(console) as spinner:
        loaded, name, camera = _open_scene(spinner, "explain", scene, camera_name)
        if lights:
            n = len(loaded.lights)
            for k in lights:
                if not 0 <= k < n:
                    have = (f"lights 0 to {n - 1}" if n > 1 else "light 0" if n == 1
                            else "no lights")
                    raise LuxelError(f"--light {k}: {scene} has {n} light{'' if n == 1 else 's'} "
                                     f"({have})")
        spinner.update(f"luxel explain: {width}x{height}, "
                       f"{shading if renderer == 'raster' else 'ray traced'}"
                       + _first_run_hint(renderer, shading))
        with _RayProgress(console, spinner, width) as progress:
            ex = explain_scene(loaded, camera, width=width, height=height, shading=shading,
                               specular=specular, cull_backfaces=cull, renderer=renderer,
                               max_depth=max_depth, shadows=shadows, fresnel=fresnel,
                               progress=progress, shadow_map_size=shadow_map_size,
                               shadow_filter=shadow_filter.lower())
        spinner.update(f"luxel explain: drawing {output}")
        dpi = min(200, max(80, width / PANEL_INCHES))  # a panel about as wide as the render
        chosen = selected_lights(ex, list(lights) or None)
        _write(lambda _, path: ex.save(path, lights=chosen, srgb=srgb, dpi=dpi), None, output)
    seconds = time.perf_counter() - start
    click.echo(f"wrote {output} (terms of {width}x{height}, {len(chosen)} of "
               f"{len(ex.lights)} lights, camera {name!r}) in {seconds:.2f} s")


@main.command("plot-transforms",
              short_help="Draw a shape before and after each step of a transformation.")
@click.argument("steps", nargs=-1, required=True, metavar="STEP...")
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path),
              default=Path("transforms.png"), show_default=True,
              help="Image file to write (.png, .jpg, ...), atomically.")
def plot_transforms(steps, output):
    """Draw the composition STEP @ STEP @ ... applied to the letter F, one panel per step
    in the order the steps act (the last one written acts first, as A @ B applies B
    first), then the whole product at once; each panel shows its matrix. A STEP is a call
    as in Python: translate2d(tx, ty), scale2d(sx, sy, about=(x, y)),
    rotate2d(30deg, about=(x, y)) for 2D; translate, scale, rotate_x / rotate_y /
    rotate_z(angle), rotate(angle, (ax, ay, az), about=(x, y, z)) for 3D. Angles are
    radians unless written 30deg, 30° or pi/6. The text is parsed, never evaluated.

    Example: luxel plot-transforms "rotate2d(30deg, about=(1, 1))" "scale2d(2, 1)" -o steps.png
    """
    from .plots import STEPS_3D, parse_steps, save_figure, transform2d, transform3d

    _check_output(output)
    parsed = [s for text in steps for s in parse_steps(text)]
    dims = {s.dims for s in parsed}
    if len(dims) > 1:
        raise LuxelError("plot-transforms: the steps mix 2D (translate2d, scale2d, rotate2d) and "
                         "3D (" + ", ".join(STEPS_3D) + ") steps; give one kind")
    fig = (transform2d if dims == {2} else transform3d)(None, *parsed)
    _write(lambda _, path: save_figure(fig, path), None, output)
    click.echo(f"wrote {output} ({len(parsed)} step{'' if len(parsed) == 1 else 's'}, "
               f"{dims.pop()}D)")


@main.command(short_help="Show what a scene file holds (and check it).")
@click.argument("scene", type=SCENE_FILE, metavar="SCENE")
@click.option("--json", "as_json", is_flag=True, default=False,
              help="Print the same facts as one JSON object (cameras, lights, materials, "
                   "meshes, nodes, totals, bounds) instead of text.")
def info(scene, as_json):
    """Load the scene file SCENE and print what it holds: cameras, lights, materials, every
    node that draws a mesh (its path in the graph, mesh, triangle count and material),
    the total triangles and vertices, and the world-space bounding box. A mesh file
    (.obj, .ply, .stl, .off, .gltf, .glb) is shown as `luxel render` would draw it.

    Also a quick validator: exit status 0 when the file is valid, 2 with the one-line
    file:line:column error otherwise.
    """
    import json

    loaded = _load_scene(scene)
    facts = describe_scene(loaded, scene)
    if as_json:
        click.echo(json.dumps(facts, indent=2, ensure_ascii=False))
    else:
        click.echo(format_scene_info(facts))

@main.command(short_help="Look at a scene file in the browser: orbit, switch shading, edit lights.")
@click.argument("scene", type=SCENE_FILE, metavar="SCENE")
@click.option("--host", default="127.0.0.1", show_default=True,
              help="Address to listen on. The default answers this machine only; 0.0.0.0 "
                   "listens on every interface (a warning says so). From elsewhere, prefer "
                   "an SSH tunnel: ssh -L 8000:127.0.0.1:8000 host, then --port 8000.")
@click.option("--port", type=click.IntRange(0, 65535), default=0, show_default=True,
              help="Port to listen on; 0 picks a free one.")
@click.option("--no-browser", is_flag=True, default=False,
              help="Print the URL only; do not open a browser.")
@click.option("--width", type=click.IntRange(1, 4096), default=640, show_default=True,
              metavar="PIXELS", help="Frame width in pixels.")
@click.option("--height", type=click.IntRange(1, 4096), default=480, show_default=True,
              metavar="PIXELS", help="Frame height in pixels.")
@option("camera", help="Start from this camera of the file [default: the first one; a file "
                       "with no camera is framed automatically].")
def view(scene, host, port, no_browser, width, height, camera_name):
    """Serve an interactive view of the scene file SCENE on a local web page: drag to
    orbit, right/shift-drag to pan, wheel to zoom, double-click to reframe; switch
    renderer, shading, specular model, culling and term; turn lights on and off and move
    them; edit the materials. Keys: 1/2/3 flat/Gouraud/Phong, r renderer, b Blinn,
    c culling, t next term, f reframe, s save a PNG.

    The URL carries a token made for this run: only a browser given the URL can use the
    viewer. Ctrl-C stops it.
    """
    from .view.server import run_view

    run_view(scene, host, port, not no_browser, width, height, camera_name)


# ================================================================ animation

def _scene_at(loaded, label, frame):
    """``loaded.at(frame)``, its error naming the file and the option."""
    try:
        return loaded.at(frame)
    except LuxelError as e:
        raise LuxelError(f"{label}: --frame {frame}: {str(e).removeprefix('Scene.at: ')}") \
            from None


def parse_frames(text, frames, label="scene"):
    """The frames ``--frames A:B[:STEP]`` selects of an animation of ``frames`` frames, as
    a range: A (default 0) up to B exclusive (default: the end), every STEP-th (default
    1); a single K is frame K alone. LuxelError for anything else or beyond the frames."""
    if text is None:
        return range(frames)
    parts = text.split(":")
    try:
        if len(parts) > 3:
            raise ValueError
        numbers = [int(p) if p.strip() else None for p in parts]
    except ValueError:
        raise LuxelError(f"--frames {text!r}: expected A:B or A:B:STEP (whole numbers, B "
                         f"exclusive) or one frame K") from None
    last = frames - 1
    span = f"the animation has frames 0 to {last}" if frames > 1 else \
        "the scene has only frame 0 (no animation)"
    if len(numbers) == 1:
        if numbers[0] is None or not 0 <= numbers[0] <= last:
            raise LuxelError(f"{label}: --frames {text}: outside the frames ({span})")
        return range(numbers[0], numbers[0] + 1)
    a, b = numbers[0] or 0, frames if numbers[1] is None else numbers[1]
    step = 1 if len(numbers) < 3 or numbers[2] is None else numbers[2]
    if step < 1:
        raise LuxelError(f"--frames {text}: STEP must be >= 1, got {step}")
    if not (0 <= a <= last and a < b <= frames):
        raise LuxelError(f"{label}: --frames {text}: outside the frames ({span}; B is "
                         f"exclusive, so 0:{frames} is all of them)")
    return range(a, b, step)


def _render_kwargs(options):
    """(camera name, srgb, lx.render's keyword arguments) of `render`'s options."""
    options = dict(options)
    camera_name, srgb = options.pop("camera_name"), options.pop("srgb")
    options["cull_backfaces"] = options.pop("cull")
    for key in ("shading", "specular", "renderer"):
        options[key] = options[key].lower()
    return camera_name, srgb, options


class _FrameProgress:
    """A rich bar of frames done, with the time left, on a terminal; else nothing."""

    def __init__(self, console, total, what):
        self.console, self.total, self.what = console, total, what
        self.bar = None

    def __enter__(self):
        if self.console is not None and self.total:
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                       TimeElapsedColumn, TimeRemainingColumn)
            self.bar = Progress(TextColumn("luxel animate: {task.description}"), BarColumn(),
                                MofNCompleteColumn(), TimeElapsedColumn(), TextColumn("ETA"),
                                TimeRemainingColumn(), console=self.console, transient=True)
            self.bar.start()
            self.task = self.bar.add_task(self.what, total=self.total)
        return self

    def describe(self, text):
        if self.bar is not None:
            self.bar.update(self.task, description=text)

    def advance(self):
        if self.bar is not None:
            self.bar.advance(self.task)

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.stop()
        return False


@main.command(short_help="Render a scene file's animation: frames, an .mp4 or a .gif.")
@click.argument("scene", type=SCENE_FILE, metavar="SCENE")
@click.option("-o", "--output", "out", required=True, metavar="OUT",
              type=click.Path(path_type=Path),
              help="A folder of frames (frames/: 0000.png, 0001.png, ... numbered by frame), "
                   "a frame pattern (shots/take_%04d.png), or a video: .mp4 (H.264) or .gif. "
                   "Every frame is written atomically and a re-run skips the frames already "
                   "done, so an interrupted job resumes; a video is encoded at the end into "
                   "a temporary file renamed over OUT.")
@click.option("--frames", "frame_range", default=None, metavar="A:B[:STEP]",
              help="Which frames: A up to B exclusive, every STEP-th (0:97:2), or one frame "
                   "K. [default: all of the file's animation]")
@click.option("--fps", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Frames per second of a video. [default: the file's animation.fps]")
@click.option("--workers", type=click.IntRange(1, 512), default=None, metavar="N",
              help="Render on a Dask LocalCluster of N worker processes on this machine.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Render on the existing Dask cluster whose scheduler is at ADDRESS "
                   "(tcp://HOST:PORT); the workers need luxel, not the scene's files.")
def animate(scene, out, frame_range, fps, workers, scheduler, **options):
    """Render the frames of the scene file SCENE's animation (its 'animation:' section:
    keyframed tracks of nodes, cameras, lights and materials) and write them to OUT.

    Every option of 'luxel render' applies to each frame; frame K written here has the
    same pixels as 'luxel render SCENE --frame K'. With --workers or --scheduler the frames
    are rendered by Dask workers: the scene (meshes and textures included) is sent to each
    worker once, and frames are written here as they come back.
    """
    from .animation import render_frame
    from .sequence import FrameSink

    if workers is not None and scheduler is not None:
        raise LuxelError("give --workers N or --scheduler ADDRESS, not both")
    camera_name, srgb, kwargs = _render_kwargs(options)
    start = time.perf_counter()
    loaded = _load_scene(scene)
    animation = loaded.animation
    if animation is None:
        raise LuxelError(f"{scene}: no 'animation:' section, so nothing to animate (use "
                         f"'luxel render' for a still)")
    frames = parse_frames(frame_range, animation.frames, scene)
    sink = FrameSink(out, fps or animation.fps)
    pick_camera(loaded.at(frames[0]), scene, camera_name)       # an unknown --camera: now
    record = {"camera": camera_name, "srgb": srgb, **kwargs}
    client = cluster = None
    if workers is not None or scheduler is not None:     # before anything is written
        from . import distributed as dd

        client, cluster = dd.connect(workers, scheduler)
    try:
        done = sink.start(scene, record)
        todo = [k for k in frames if k not in done]
        console = _progress_console()
        what = f"{len(todo)} frames, {kwargs['width']}x{kwargs['height']}"
        with _FrameProgress(console, len(todo), what) as progress:
            if todo and client is not None:
                data = dd.scatter_scene(client, loaded)
                progress.describe("warming up the workers")
                report, pixels = dd.warm(client, data, todo[0], camera_name, scene, srgb,
                                         kwargs)
                for address, host, seconds, cold in report:
                    click.echo(f"luxel animate: warm-up: worker {address} ({host}): kernels "
                               f"{'compiled' if cold else 'loaded'} in {seconds:.2f} s",
                               err=True)
                _write(lambda px, _: sink.write(todo[0], px), pixels, sink.path(todo[0]))
                progress.describe(what)
                progress.advance()
                for k, pixels in dd.render_frames(client, data, todo[1:], camera_name, scene,
                                                  srgb, **kwargs):
                    _write(lambda px, _: sink.write(k, px), pixels, sink.path(k))
                    progress.advance()
            else:
                for k in todo:
                    pixels = render_frame(loaded, k, camera_name, scene, srgb, **kwargs)
                    _write(lambda px, _: sink.write(k, px), pixels, sink.path(k))
                    progress.advance()
    finally:
        if client is not None:
            dd.close(client, cluster)
    if sink.kind == "video":
        _write(lambda *_: sink.finish(frames), None, out)
    seconds = time.perf_counter() - start
    skipped = len(frames) - len(todo)
    click.echo(f"wrote {sink} ({len(frames)} frames, {len(todo)} rendered"
               + (f", {skipped} already done" if skipped else "")
               + f", {kwargs['width']}x{kwargs['height']}) in {seconds:.2f} s"
               + (f" ({len(todo) / seconds:.2f} frames/s)" if todo else ""))


# every option of `render` (but its output and --frame) is an option of `animate` too
animate.params.extend(p for p in render.params
                      if p.name not in ("scene", "output", "frame", "workers", "scheduler"))

if __name__ == "__main__":  # pragma: no cover
    main()
