"""What ``luxel`` shows on stderr while it works: rich spinners and bars, only on a
terminal (rich is not even imported otherwise), and the first run's compile hint."""

import os
import sys
import time

import click

def _maybe_terminal():
    """False when rich would surely find that stderr is not a terminal (so rich, whose
    imports slow start-up, need not be loaded to ask): no TTY_COMPATIBLE=1, no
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


#: What a first render waits on Numba, in seconds, as the README's "First run" gives it (a
#: fresh cache, measured on the idle 2-core development machine): one raster render, the
#: demo's three shading modes, one ray-traced render.
FIRST_COMPILE_SECONDS = {"raster": 25, "demo": 35, "raytrace": 95}


def _first_run_hint(renderer, shading, seconds=None):
    """' (first run: compiling, ~N s)' when the kernels this render needs are not compiled
    yet, else '' (a first render waits on Numba, with nothing else to show for it).
    seconds: how long to announce (default: one render's, FIRST_COMPILE_SECONDS)."""
    from .._numba.jitcache import compiled

    if renderer == "raster":
        from ..raster.edges import draw_edges
        from ..raster.shade import SHADERS, SHADING_MODES
        kernel = SHADERS.get(SHADING_MODES[shading], draw_edges)
    else:
        from ..raytrace.trace import render_rows
        kernel = render_rows
    if compiled(kernel):
        return ""
    return f" (first run: compiling, ~{seconds or FIRST_COMPILE_SECONDS[renderer]} s)"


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
