"""The ``luxel`` command line.

    luxel demo -o demo.png                 # flat | Gouraud | Phong, side by side
    luxel demo --shading phong -o p.png    # one mode, one plain image

``main`` is a click group: a new command is one more ``@main.command()`` function.
Errors the user can fix — a ``LuxelError``, a bad option value, a file that cannot be
written — end as ONE line on stderr, ``luxel: error: <message>``, with exit status 2
and no traceback. Progress goes to stderr and only when it is a terminal; stdout gets
one line per written file (path, size, time).
"""

import errno
import os
import sys
import time
from pathlib import Path

import click
from PIL import Image

from . import __version__
from .errors import LuxelError
from .render import MAX_SIZE

EXIT_USAGE = 2  # bad input of any kind: option values, scene data, unwritable output

SHADINGS = ("flat", "gouraud", "phong")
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


class LuxelGroup(click.Group):
    """A click group whose errors are one line each (``luxel: error: ...``, exit 2)."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:  # the caller handles exceptions itself
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            rv = super().main(args, prog_name or "luxel", complete_var, standalone_mode=False,
                              **extra)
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


def _progress_console():
    """A rich console on stderr, or None when stderr is not a terminal (keeps logs clean)."""
    from rich.console import Console

    console = Console(stderr=True)
    return console if console.is_terminal else None


def _check_output(path):
    """Fail fast, before rendering, on an output path that cannot be written."""
    path = Path(path)
    if not path.suffix:
        raise LuxelError(f"{path}: no file extension, so no image format (use .png, .jpg, ...)")
    Image.init()
    if path.suffix.lower() not in Image.registered_extensions():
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


PIXELS = click.IntRange(1, MAX_SIZE)


@main.command(short_help="Render one sphere under flat, Gouraud and Phong shading, side by side.")
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path),
              default=Path("demo.png"), show_default=True,
              help="Image file to write; the format follows the extension (.png, .jpg, ...). "
                   "Written atomically: a failed write leaves no partial file.")
@click.option("--width", type=PIXELS, default=480, show_default=True, metavar="PIXELS",
              help="Width of EACH panel in pixels (the strip is three panels wide).")
@click.option("--height", type=PIXELS, default=480, show_default=True, metavar="PIXELS",
              help="Height of EACH panel in pixels (the strip adds a label band below).")
@click.option("--specular", type=click.Choice(SPECULARS, case_sensitive=False), default="phong",
              show_default=True,
              help="Specular term: 'phong' is (R·V)^n of eq. (24); 'blinn' is Blinn-Phong (N·H)^n.")
@click.option("--srgb", is_flag=True, default=False,
              help="Encode the output as sRGB (default: linear values written as they are, "
                   "as classic OpenGL does).")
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

                def progress(done, total, label):
                    bar.update(task, completed=done, total=total,
                               description=f"rendering {label}" if done < total else "done")

                pixels = render_demo(width, height, specular=specular, srgb=srgb,
                                     progress=progress)
    else:
        shading = shading.lower()
        what = f"{shading} shading"
        if console is None:
            pixels = render_panel(shading, width, height, specular=specular, srgb=srgb)
        else:
            with console.status(f"luxel demo: rendering {shading}"):
                pixels = render_panel(shading, width, height, specular=specular, srgb=srgb)
    _write(save_image, pixels, output)
    seconds = time.perf_counter() - start
    h, w = pixels.shape[:2]
    click.echo(f"wrote {output} ({w}x{h}, {what}) in {seconds:.2f} s")


if __name__ == "__main__":  # pragma: no cover
    main()
