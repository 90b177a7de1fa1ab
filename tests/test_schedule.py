"""schedule.interleaved: the order parallel loops visit screen regions in; run_parts: the
threads that run them."""

import threading

import numba
import numpy as np
import pytest
from numba import njit

from luxel._numba.schedule import interleaved, run_parts


@njit(nogil=True)
def _owners(first, end, order, owner):
    for i in range(first, end):
        owner[order[i]] = first     # the part's first item names the part


@pytest.mark.parametrize("n", [0, 1, 2, 7, 68, 135])
def test_interleaved_is_a_permutation_dealt_round_robin(n):
    for threads in (1, 2, 3, 4):
        order = interleaved(n, threads)
        assert order.dtype == np.int64 and sorted(order.tolist()) == list(range(n))
        T = min(threads, max(n, 1))
        cut = np.cumsum([len(range(t, n, T)) for t in range(T)])[:-1]
        for t, share in enumerate(np.split(order, cut)):
            assert share.tolist() == list(range(t, n, T))


@pytest.mark.parametrize("n", [68, 135, 30, 60])  # bands and blocks of 1080 and 480 rows
def test_run_parts_gives_each_thread_every_other_region(n):
    """What the order is for: run_parts' contiguous parts are then regions t, t + T, ..."""
    T = numba.get_num_threads()
    owner = np.full(n, -1, np.int64)
    order = interleaved(n)
    run_parts(_owners, n, order, owner)
    assert (owner >= 0).all()
    # one thread per residue class, a different one for each class
    classes = [set(owner[t::T].tolist()) for t in range(min(T, n))]
    assert all(len(c) == 1 for c in classes), classes
    assert len(set.union(*classes)) == len(classes)


@pytest.mark.parametrize("n, threads", [(0, 2), (1, 2), (2, 2), (7, 2), (7, 3), (100, 4), (5, 1)])
def test_run_parts_covers_the_range_once_in_parts_on_their_own_threads(n, threads):
    """Contiguous parts cover range(n) once, each on a thread of its own, the first on the
    calling thread; before them an empty part, on the calling thread too (where a Numba
    kernel compiles, so a signal waits for it: luxel.stopping)."""
    T = max(1, min(n, threads, numba.config.NUMBA_NUM_THREADS))  # (no more than Numba's)
    calls, barrier = [], threading.Barrier(T, timeout=10)

    def kernel(first, end, tag):
        assert tag == "args"
        if end > first and T > 1:
            barrier.wait()          # every part at once, or this times out
        calls.append((first, end, threading.get_ident()))

    run_parts(kernel, n, "args", threads=threads)
    parts = sorted(c for c in calls if c[1] > c[0])
    sizes = [len(range(t, n, T)) for t in range(T)]       # as interleaved deals them
    ends = np.cumsum([0] + sizes)
    assert [(a, b) for a, b, _ in parts] == [(ends[t], ends[t + 1]) for t in range(T) if sizes[t]]
    assert len({who for _, _, who in parts}) == len(parts)
    me = threading.get_ident()
    if T > 1:
        assert calls[0] == (0, 0, me)                     # the empty part, first
    assert not parts or parts[0][2] == me


def test_run_parts_raises_what_a_part_raised():
    def kernel(first, end):
        if first > 0:
            raise ValueError(f"part at {first}")

    with pytest.raises(ValueError, match="part at 5"):
        run_parts(kernel, 10, threads=2)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two threads")
def test_a_stop_in_the_callers_part_waits_for_the_other_parts():
    """Ctrl-C (or an error) in the calling thread's part: the other parts, which write into
    the same arrays, have ended when it reaches the caller."""
    ended = []

    def kernel(first, end):
        if first == 0 and end > 0:
            raise KeyboardInterrupt
        if end > first:
            threading.Event().wait(0.3)
            ended.append(first)

    with pytest.raises(KeyboardInterrupt):
        run_parts(kernel, 10, threads=2)
    assert ended == [5]
