"""How parallel loops over screen regions share out their work between threads, and the
threads that run them.

Numba's prange gives each thread one contiguous run of iterations, while the work on screen
is uneven (a model in the middle, sky around it): a straight split leaves one thread with
most of the model. So the regions are dealt to the threads like cards: with T threads,
thread t gets regions t, t + T, t + 2T, ..., every thread a comb through the whole screen,
and all of them walk down it in step, so the busiest thread has about the mean work,
closer to it than with the golden-ratio scatter used before. (Dealing the regions by an
estimate of their work, triangles plus pixels, balanced the estimate but not the time.)
The figures: docs/performance.md.

The threads are luxel's own (`run_parts`), not Numba's ``parallel=True``: a parallel
kernel compiles its loop a second time as a gufunc, after Numba's parfor passes over the
whole inlined body, and that was half of a cold start (the first Phong render of the
bunny compiled in 41.6 s of CPU with it, 22.6 s without). A parallel kernel is an ordinary
``nogil`` kernel over a part of its loop, and the parts run at once on a pool's threads.
"""

import os
from concurrent.futures import ThreadPoolExecutor, wait

import numba
import numpy as np


def interleaved(n, threads=None):
    """int64 (n,): 0..n−1 listed thread by thread, region r going to thread r mod T
    (T = threads, default Numba's thread count), so the contiguous run of iterations that
    prange gives thread t is regions t, t + T, t + 2T, ... (Plain NumPy, passed to the
    kernels: compiled, an order would add to a cold start's compile.)"""
    T = max(1, min(n, threads or numba.get_num_threads()))
    return np.concatenate([np.arange(t, n, T, dtype=np.int64) for t in range(T)])


_pool = None   # (pid, ThreadPoolExecutor): a forked child makes its own (threads do not fork)


def _threads():
    global _pool
    if _pool is None or _pool[0] != os.getpid():
        workers = max(1, numba.config.NUMBA_NUM_THREADS - 1)
        _pool = (os.getpid(), ThreadPoolExecutor(workers, thread_name_prefix="luxel"))
    return _pool[1]


@numba.njit(cache=True, inline="always")
def tile_owner(k, tiles_x, threads):
    """The thread of ``threads`` that draws screen tile k (row-major, tiles_x across):
    (tx + ty) mod threads, the cards dealt diagonally. With k mod threads, an even number
    of tiles across (multisampled frames are 4 tiles across at 1920 wide) gave each thread
    the same columns in every band: vertical stripes, and one of two threads got 69 % of
    the bunny's 4x coverage (docs/performance.md). One tile across, it is band ty to
    thread ty mod threads, as before."""
    return (k % tiles_x + k // tiles_x) % threads


def thread_count(n, threads=None):
    """How many threads share n items: ``threads`` (default Numba's thread count,
    numba.set_num_threads), at most NUMBA_NUM_THREADS and n, at least 1."""
    return max(1, min(n, threads or numba.get_num_threads(), numba.config.NUMBA_NUM_THREADS))


def run_parts(kernel, n, *args, threads=None):
    """``kernel(first, end, *args)`` for T contiguous parts of range(n), at once on T
    threads (the caller's and T − 1 of the pool's), split as ``prange`` and `interleaved`
    split it: the first n mod T parts one item longer than the others. T = threads,
    default Numba's thread count (numba.set_num_threads), at most NUMBA_NUM_THREADS.
    ``kernel`` is ``@njit(nogil=True)`` and writes its results into arrays it is given;
    each part writes only its own items.

    It is first called with an empty part (0, 0) on the calling thread, which compiles (or
    loads) it there if it must be: in the main thread, a signal waits for that
    (luxel.stopping), and a pool thread never compiles."""
    T = thread_count(n, threads)
    if T == 1:
        kernel(0, n, *args)
        return
    kernel(0, 0, *args)
    ends = [t * (n // T) + min(t, n % T) for t in range(T + 1)]
    pool = _threads()
    others = [pool.submit(kernel, ends[t], ends[t + 1], *args) for t in range(1, T)]
    try:
        kernel(ends[0], ends[1], *args)
        for part in others:
            part.result()
    except BaseException:
        # A signal (KeyboardInterrupt) or an error: the other parts still write into the
        # arrays, which the caller's buffer pool may hand to the next frame, so they end first.
        wait(others)
        raise
