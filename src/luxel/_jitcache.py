"""Keep Numba's on-disk cache consistent with luxel's source as a whole.

Numba keys a cached kernel on its own file's timestamp only, so a kernel that inlines a
function from another module (every kernel here calls shading.illumination) would keep
stale machine code after that other module changes — an upgrade or an edit would give
wrong pictures. So: one stamp, a hash of every luxel source file, stored beside the
cache files; when it differs, luxel's cache files are deleted and Numba recompiles.
"""

import hashlib
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
STAMP = PACKAGE / "__pycache__" / "luxel-kernels.stamp"


def source_hash():
    digest = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*.py")):
        digest.update(str(path.relative_to(PACKAGE)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def invalidate_stale_kernels():
    """Delete luxel's Numba cache files when any luxel source file changed since they
    were written. Silent when the package folder is read-only (Numba then caches
    elsewhere, keyed the same way, and nothing can be done from here)."""
    try:
        current = source_hash()
        if STAMP.exists() and STAMP.read_text() == current:
            return
        for pattern in ("*.nbi", "*.nbc"):
            for stale in PACKAGE.rglob(pattern):
                stale.unlink(missing_ok=True)
        STAMP.parent.mkdir(exist_ok=True)
        STAMP.write_text(current)
    except OSError:
        pass
