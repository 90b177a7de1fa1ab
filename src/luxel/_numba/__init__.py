"""Numba plumbing: what the kernels need from Numba and the machine, kept out of the maths.

- ``jitcache``: drops Numba's cached kernels when any luxel source changed;
- ``startup``: Numba's numpy support imported without SciPy's BLAS probe;
- ``buffers``: large per-frame arrays recycled between renders;
- ``prefetch``: ask for table rows a few items ahead inside kernels;
- ``schedule``: how parallel loops share screen regions between threads, and those threads;
- ``borrow``: arrays as views without reference counts, for the ray tracer's per-ray calls;
- ``signatures``: read-only views, so a kernel compiles once for arrays of either kind.

Nothing is imported here: ``import luxel`` runs the stale-kernel check before any Numba
module loads, and a process that runs no kernel (``luxel info``) loads none of it.
"""
