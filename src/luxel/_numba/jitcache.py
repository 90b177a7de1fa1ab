"""Keep Numba's on-disk cache consistent with luxel's source as a whole.

Numba keys a cached kernel on its own source file only, so a kernel that inlines a
function from another module (every kernel here calls shading.illumination) would keep
stale machine code after that other module changes — an upgrade or an edit would give
wrong pictures. So: one stamp beside the cache files, and when luxel's source differs
from the one the stamp records, luxel's cache files are deleted and Numba recompiles.
That is done wherever Numba keeps luxel's kernels: the package's own __pycache__
folders and, when the environment sets NUMBA_CACHE_DIR, Numba's folders for luxel there.
(With neither — a read-only install and no NUMBA_CACHE_DIR — Numba falls back to a
per-user folder that this module does not clean.)

The check runs at every import, so it is made cheap: the stamp holds a fingerprint of
every source file's name, size and modification time in nanoseconds (one ``stat`` each:
the test make and rsync rely on) and a SHA-256 of their contents. Only when the
fingerprint differs are the files read and hashed, and the cache is deleted only when
the contents differ too (a ``touch`` or a checkout of the same text keeps it). An edit,
a checkout or an upgrade gives a file a new modification time; what is not seen is a
file replaced by another of the same size with its modification time set back to the
nanosecond. Deleting the stamp forces the full comparison.
"""

import hashlib
import os
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]  # luxel/, this module being luxel/_numba/
PACKAGE_PATH = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # as imported: Numba's view of it
STAMP = PACKAGE / "__pycache__" / "luxel-kernels.stamp"


#: Sub-packages that hold no Numba kernel and that no kernel calls into: editing them
#: cannot make a cached kernel stale, so they are left out (the viewer's web code).
NO_KERNELS = ("view",)


def source_files():
    """Every luxel source file (*.py below the package, outside NO_KERNELS), sorted, as
    paths relative to it."""
    found = []

    def walk(folder, prefix):
        with os.scandir(folder) as entries:
            for entry in entries:
                if entry.is_dir(follow_symlinks=False):
                    if entry.name != "__pycache__" and not (prefix == "" and
                                                            entry.name in NO_KERNELS):
                        walk(entry.path, prefix + entry.name + "/")
                elif entry.name.endswith(".py"):
                    found.append(prefix + entry.name)

    walk(PACKAGE, "")
    return sorted(found)


def source_fingerprint(files):
    """A digest of each file's name, size and modification time (nanoseconds)."""
    digest = hashlib.sha256()
    for name in files:
        st = os.stat(PACKAGE / name)
        digest.update(f"{name}\0{st.st_size}\0{st.st_mtime_ns}\n".encode())
    return digest.hexdigest()


def source_hash(files=None):
    """A digest of each file's name and contents."""
    digest = hashlib.sha256()
    for name in source_files() if files is None else files:
        digest.update(name.encode())
        digest.update((PACKAGE / name).read_bytes())
    return digest.hexdigest()


def numba_cache_folders(files):
    """Numba's folders for luxel's source folders under NUMBA_CACHE_DIR, the package's
    own first; [] when it is not set. Numba names the folder of the sources in folder D
    ``<name of D>_<SHA-1 of D's absolute path>`` (UserProvidedCacheLocator)."""
    root = os.environ.get("NUMBA_CACHE_DIR", "")
    if not root:
        return []
    package = PACKAGE_PATH
    folders = sorted({os.path.dirname(os.path.join(package, name)) for name in files} | {package})
    return [Path(os.path.abspath(root)) / f"{os.path.basename(d)}_{hashlib.sha1(d.encode()).hexdigest()}"
            for d in folders]


def _stale_files(folders):
    if folders is None:  # the package itself: every __pycache__ below it
        yield from PACKAGE.rglob("*.nbi")
        yield from PACKAGE.rglob("*.nbc")
        return
    for folder in folders:
        if folder.is_dir():
            yield from folder.glob("*.nbi")
            yield from folder.glob("*.nbc")


def invalidate_stale_kernels():
    """Delete luxel's Numba cache files, wherever Numba keeps them (see the module notes),
    when any luxel source file changed since they were written. Silent where a folder is
    read-only (nothing can be done from here)."""
    try:
        files = source_files()
        fingerprint = source_fingerprint(files)
    except OSError:
        return
    locations = [(STAMP, None)]
    mirrors = numba_cache_folders(files)
    if mirrors:
        locations.append((mirrors[0] / STAMP.name, mirrors))
    current = None
    for stamp, folders in locations:
        try:
            try:
                recorded = stamp.read_text().split()
            except FileNotFoundError:
                recorded = []
            if recorded[:1] == [fingerprint]:
                continue
            if current is None:
                current = source_hash(files)
            if recorded[-1:] != [current]:
                for stale in list(_stale_files(folders)):
                    stale.unlink(missing_ok=True)
            stamp.parent.mkdir(parents=folders is not None, exist_ok=True)
            stamp.write_text(f"{fingerprint}\n{current}\n")
        except OSError:
            pass


def compiled(dispatcher):
    """Whether a call of the Numba kernel ``dispatcher`` can use machine code that already
    exists (compiled in this process, or in Numba's cache on disk): False means its first
    call compiles. Answers True when that cannot be told (Numba's cache layout is not
    public), so at worst a first-run hint is left out."""
    if dispatcher.overloads:
        return True
    try:
        return os.path.exists(dispatcher._cache._cache_file._index_path)
    except AttributeError:
        return True
