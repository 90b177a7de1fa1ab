"""Atomic file writes: a file appears whole or not at all.

Every file is written into a temporary file beside the target, named
``.<name>.<pid>.<random>.tmp``, then renamed over it (`atomic_path`, `atomic_write`), so a
failure or a signal never leaves half a file. Temporaries that a killed writer left
behind are removed at the next write into the same folder (`remove_stale_temporaries`).
"""

import os
import re
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

from . import stopping


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: A temporary file of `atomic_write`: .<target name>.<writer's pid>.<8 random>.tmp
TEMPORARY = re.compile(r"\.(.+)\.([0-9]+)\.[a-z0-9_]{8}\.tmp")
#: A temporary whose writer is gone and that nobody wrote to for this long is stale...
STALE_SECONDS = 60
#: ...and any temporary untouched this long (its pid may have been reused, or be another
#: machine's on a shared folder).
ABANDONED_SECONDS = 24 * 3600


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


def remove_stale_temporaries(folder, now=None):
    """Remove the temporaries of `atomic_write` in ``folder`` that a killed writer left:
    ones whose writer's process is gone and that were not written to for STALE_SECONDS,
    and any untouched for ABANDONED_SECONDS. A concurrent writer's temporary (its process
    alive, or written to just now) is left alone. Returns the names removed."""
    now = time.time() if now is None else now
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        m = TEMPORARY.fullmatch(entry.name)
        if m is None or os.getpid() == int(m.group(2)):
            continue
        try:
            if not entry.is_file(follow_symlinks=False):
                continue
            age = now - entry.stat(follow_symlinks=False).st_mtime
            if age >= ABANDONED_SECONDS or (age >= STALE_SECONDS and not _alive(int(m.group(2)))):
                os.unlink(entry.path)
                removed.append(entry.name)
        except OSError:          # gone meanwhile, or not ours to remove
            continue
    return removed


@contextmanager
def atomic_path(target, suffix=""):
    """The name of a new, empty temporary file beside ``target`` (ending in ``.tmp`` and
    ``suffix``, for writers that pick a format by the extension), renamed over ``target``
    when the block ends, so a failure (or a signal) never leaves half a file; the
    temporary is removed on any exception. Stale temporaries of earlier, killed writers
    are removed first."""
    target = Path(target)
    folder = target.parent if str(target.parent) else Path(".")
    remove_stale_temporaries(folder)
    name = target.name[:100]                 # room for the pid and the random part
    tmp = None
    try:
        # Held: a stop that came between the file's creation and the name reaching `tmp`
        # left the file behind (a CI run caught one). It is delivered as the block ends,
        # inside this try, with the name known.
        with stopping.held():
            fd, tmp = tempfile.mkstemp(prefix=f".{name}.{os.getpid()}.",
                                       suffix=".tmp" + suffix, dir=folder)
            os.close(fd)
        yield tmp
        stopping.check()  # a stop a library swallowed meanwhile: no file, as for any stop
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, target)
    except BaseException:
        if tmp is not None:
            with stopping.held():        # a second Ctrl-C must not leave it either
                try:
                    os.unlink(tmp)
                except OSError:
                    pass
        raise


def atomic_write(target, write):
    """``write(binary file)`` into a temporary file beside ``target``, then a rename over
    it (`atomic_path`)."""
    with atomic_path(target) as tmp, open(tmp, "wb") as fh:
        write(fh)
