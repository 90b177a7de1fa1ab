"""The ``luxel`` command line.

    luxel demo -o demo.png                 # flat | Gouraud | Phong, side by side
    luxel demo --shading phong -o p.png    # one mode, one plain image
    luxel render scene.yaml -o out.png     # a scene file (luxel.scene.io), one image
    luxel render model.glb -o out.png      # a mesh file as it is (Scene.load_model)
    luxel info scene.yaml [--json]         # what a scene (or mesh) file holds; a validator
    luxel explain scene.yaml -o terms.png  # eq. (26) term by term, a labelled contact sheet
    luxel plot-transforms "rotate2d(30deg, about=(1, 1))" "scale2d(2, 1)" -o steps.png

``main`` is a click group; the commands are click commands in luxel/commands/ (one module
a group of them: stills, figures, scenes, animation), added to it here, so a new command is
one more ``@click.command()`` function there and one ``main.add_command`` line below.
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

import click

from . import __version__
from . import stopping
from .stopping import TERMINATING, Terminated  # noqa: F401 (luxel.cli's names, as before)
from .errors import LuxelError
from .render import MAX_SIZE, RENDERERS  # noqa: F401 (luxel.cli's names, as before)

EXIT_USAGE = 2  # bad input of any kind: option values, scene data, unwritable output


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
    again (CPython's final collections over them are wasted at exit). The first
    generation collects after GC_THRESHOLD0 allocations instead of 700: a first run,
    while Numba compiles, spends much less time in the collector for a little more peak
    memory (docs/performance.md). Objects are still freed by reference counting,
    atexit handlers still run, and the system takes back the memory of any cycles left."""
    gc.freeze()
    gc.set_threshold(GC_THRESHOLD0, *gc.get_threshold()[1:])
    if not getattr(_tune_collector, "registered", False):
        atexit.register(gc.freeze)
        _tune_collector.registered = True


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
        try:
            self._run(args, prog_name, complete_var, **extra)
        finally:
            stopping.uninstall()

    def _run(self, args, prog_name, complete_var, **extra):
        """The program, its errors and stops each ended as one line and an exit status."""
        try:
            stopping.install()  # inside the try: a stop from its first moment is handled
            rv = super().main(args, prog_name or "luxel", complete_var, standalone_mode=False,
                              **extra)
            stopping.check()  # a stop that a library swallowed still ends the run
        except stopping.Terminated as exc:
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
        except (click.Abort, KeyboardInterrupt):
            click.echo("luxel: interrupted", err=True)
            sys.exit(130)
        except OSError as exc:
            if exc.errno == errno.EPIPE:  # output piped into `head` etc.: quietly stop
                sys.exit(1)
            _fail(_os_message(exc))
        sys.exit(rv if isinstance(rv, int) else 0)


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
    ends at once with main's exit status. Python's own shutdown would spend more time
    (docs/performance.md) tearing down the modules and objects of numpy, Numba and pydantic, memory the system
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


# The commands, in the order `luxel --help` has always listed them, and the names they and
# their helpers had when they lived here.
from .commands.animation import animate, parse_frames  # noqa: E402
from .commands.figures import explain, plot_transforms  # noqa: E402
from .commands.options import (_OPTIONS, PIXELS, RENDER_SHADINGS, SCENE_FILE,  # noqa: E402,F401
                               SHADINGS, SPECULARS, option)
from .commands.progress import (_first_run_hint, _maybe_terminal,  # noqa: E402,F401
                                _progress_console, _Spinner)
from .commands.scenes import describe_scene, format_scene_info, info, view  # noqa: E402,F401
from .commands.stills import demo, render  # noqa: E402
# Which camera a render looks through, and what `luxel info` prints, live in the library
# (luxel.scene.framing, luxel.scene.io.describe); the CLI's names for them stay.
from .scene.framing import AUTO_DIRECTION, AUTO_FOVY_DEGREES, auto_camera, pick_camera  # noqa: E402,F401

for _command in (demo, render, explain, plot_transforms, info, view, animate):
    main.add_command(_command)
del _command

if __name__ == "__main__":  # pragma: no cover
    main()
