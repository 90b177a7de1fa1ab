"""Numba start-up without SciPy's import.

When the first kernel of a process loads (even from the cache), Numba imports its
implementation modules, and ``numba.np.arraymath`` probes for BLAS at import by
importing ``scipy.linalg.cython_blas``: all of ``scipy.linalg``, which walks every
attribute of numpy (importing ``numpy.f2py``, ``numpy.testing``, ...): a large part of a
small render's whole process (docs/performance.md). The probe only decides whether
``np.correlate`` / ``np.convolve`` compiled later may call ``np.dot``; no luxel kernel
uses BLAS, and Numba's BLAS calls import SciPy themselves when they first run, and
re-check it (Numba's ``ensure_blas``) whenever a kernel using it compiles.

So ``lx.render`` first imports ``arraymath`` here, with the probe replaced by a check
that SciPy can be found (``find_spec`` reads no module), which gives the same answer
wherever SciPy's BLAS imports; the real probe is put back at once. (Not at ``import
luxel``: a process that runs no kernel, such as ``luxel info``, needs none of it.)
"""

import importlib.util
import sys


def _scipy_findable():
    if importlib.util.find_spec("scipy") is None:
        raise ImportError("scipy is required for linear algebra")


def import_arraymath_without_scipy():
    """Import ``numba.np.arraymath`` with its BLAS probe answered by ``_scipy_findable``
    (nothing to do when it is already imported or Numba's layout differs)."""
    if "numba.np.arraymath" in sys.modules:
        return
    try:
        from numba.np import linalg
        probe = linalg.ensure_blas
    except (ImportError, AttributeError):
        return
    linalg.ensure_blas = _scipy_findable
    try:
        from numba.np import arraymath
        arraymath.ensure_blas = probe  # it imported the name: the real one again
    finally:
        linalg.ensure_blas = probe
