"""How parallel loops over screen regions share out their work between threads.

Numba's prange gives each thread one contiguous run of iterations, while the work on screen
is uneven (a model in the middle, sky around it): a straight split leaves one thread with
most of the model. So the regions are dealt to the threads like cards: with T threads,
thread t gets regions t, t + T, t + 2T, ..., every thread a comb through the whole screen,
and all of them walk down it in step, so the busiest thread has about the mean work,
closer to it than with the golden-ratio scatter used before. (Dealing the regions by an
estimate of their work, triangles plus pixels, balanced the estimate but not the time.)
The figures: docs/performance.md.
"""

import numba
import numpy as np


def interleaved(n, threads=None):
    """int64 (n,): 0..n−1 listed thread by thread, region r going to thread r mod T
    (T = threads, default Numba's thread count), so the contiguous run of iterations that
    prange gives thread t is regions t, t + T, t + 2T, ... (Plain NumPy, passed to the
    kernels: compiled, an order would add to a cold start's compile.)"""
    T = max(1, min(n, threads or numba.get_num_threads()))
    return np.concatenate([np.arange(t, n, T, dtype=np.int64) for t in range(T)])
