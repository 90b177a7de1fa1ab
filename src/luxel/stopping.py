"""Stopping a run cleanly on SIGINT, SIGTERM and SIGHUP: at a safe point, never leaving a
half-made kernel or file, and never carrying on as if the signal had not come.

Three rules, for the ``luxel`` program (`install` ... `uninstall`; a program that embeds
the library keeps its own handlers, and only `held` sections apply there):

- A stop is an exception in the main thread: KeyboardInterrupt for SIGINT, `Terminated`
  for SIGTERM and SIGHUP (exit status 130, 143, 129), so every ``finally`` and atomic
  write cleans up on the way out.
- It is remembered. A library may swallow it: trimesh wraps its optional imports in
  ``except BaseException``, so a SIGTERM during a mesh file's first load used to vanish,
  and the run went on to write its image and exit 0. `check` raises the stop again:
  the atomic writer calls it before it renames a file into place, the CLI when a command
  returns.
- It waits where an interruption corrupts state (`held`): while Numba compiles or loads
  a kernel from its cache (an exception in there leaves llvmlite's objects half made:
  "AttributeError: _ptr" at exit, or glibc's "double free detected" and an abort) and
  while Pillow's encoders run (C state driven from a Python loop). The signal is
  delivered as the section ends; a second one during the section stops at once.
"""

import signal
import threading
from contextlib import contextmanager


class Terminated(BaseException):
    """Raised in the main thread when SIGTERM or SIGHUP arrives, as KeyboardInterrupt is for
    SIGINT: it unwinds the program and `LuxelGroup.main` exits with 128 + the signal's
    number."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


#: Signals that end the program as SIGINT does: exit status 128 + number (143, 129).
TERMINATING = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP")
                    if hasattr(signal, name))
#: Every signal that stops the program.
STOPPING = (signal.SIGINT,) + TERMINATING

_requested = None  # the signal of a stop asked for in this run (see `check`)


def _stop(signum):
    return KeyboardInterrupt() if signum == signal.SIGINT else Terminated(signum)


def _on_signal(signum, frame):
    """The handler `install` sets: remember the stop, then raise it."""
    global _requested
    if _requested is None:
        _requested = signum
    if signum != signal.SIGINT:
        for other in STOPPING:   # no second signal during the clean-up
            signal.signal(other, signal.SIG_IGN)
    raise _stop(signum)


_installed = {}   # the handlers `install` replaced, by signal


def install():
    """Handle the stopping signals as the module says, for the run that starts now (no stop
    asked for yet), until `uninstall`. In the main thread only (Python runs handlers
    there); a handler other than Python's defaults is the embedding program's, and kept."""
    global _requested
    _requested = None
    if threading.current_thread() is not threading.main_thread():
        return
    _watch_numba()  # first: a stop raised from here on must find the caller's try
    for signum in STOPPING:
        handler = signal.getsignal(signum)
        # (the luxel program's handler while it imports stands for Python's: luxel/__init__)
        handler = getattr(handler, "replaces", handler)
        if handler in (signal.SIG_DFL, signal.default_int_handler, None):
            _installed.setdefault(signum, handler)
            signal.signal(signum, _on_signal)


def uninstall():
    """Put back the handlers `install` replaced and forget the run's stop (for a caller that
    runs the program in its own process: a notebook, click's test runner)."""
    global _requested
    _requested = None
    if threading.current_thread() is threading.main_thread():
        for signum, handler in _installed.items():
            signal.signal(signum, handler)
        _installed.clear()


def handled():
    """Forget the run's stop: the program has ended on it as it means to (the viewer, whose
    Ctrl-C is how it is closed)."""
    global _requested
    _requested = None


def check():
    """Raise the stop asked for in this run, if one was (and something swallowed it)."""
    if _requested is not None:
        raise _stop(_requested)


# --- held sections
_depth = 0      # how deep the main thread is in held sections
_saved = {}     # the handlers held sections replaced, by signal
_pending = []   # the signals that came meanwhile


def _defer(signum, frame):
    _pending.append(signum)
    if len(_pending) > 1:        # asked twice: stop now, whatever is half made
        _pending.clear()         # (delivered here, not again as the section ends)
        _restore()
        signal.raise_signal(signum)


def _restore():
    for signum, handler in _saved.items():
        signal.signal(signum, handler)
    _saved.clear()


def _enter():
    global _depth
    if threading.current_thread() is not threading.main_thread():
        return False
    if _depth == 0:
        _pending.clear()
        _saved.update({n: signal.signal(n, _defer) for n in STOPPING})
    _depth += 1
    return True


def _leave():
    global _depth
    _depth -= 1
    if _depth == 0:
        _restore()
        for signum in _pending[:1]:
            signal.raise_signal(signum)   # delivered to the handler it had before


@contextmanager
def held():
    """A block that the stopping signals wait for (see the module notes); re-entrant, and
    nothing in threads other than the main one (signals never interrupt those)."""
    entered = _enter()
    try:
        yield
    finally:
        if entered:
            _leave()


_watching = False


def _watch_numba():
    """Hold the stopping signals while Numba holds its compiler lock, which it takes to
    compile a kernel and to load one from its cache (Numba's event API)."""
    global _watching
    if _watching:
        return
    from numba.core import event

    class _HoldWhileCompiling(event.Listener):   # the lock is re-entrant, as held is
        def on_start(self, ev):
            _enter()

        def on_end(self, ev):
            if threading.current_thread() is threading.main_thread():
                _leave()

    event.register("numba:compiler_lock", _HoldWhileCompiling())
    _watching = True
