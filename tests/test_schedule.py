"""schedule.interleaved: the order parallel loops visit screen regions in."""

import numba
import numpy as np
import pytest
from numba import njit, prange

from luxel._numba.schedule import interleaved


@njit(parallel=True)
def _owners(order, owner):
    for i in prange(order.shape[0]):
        owner[order[i]] = numba.get_thread_id()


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
def test_prange_gives_each_thread_every_other_region(n):
    """What the order is for: prange's contiguous runs are then regions t, t + T, ..."""
    T = numba.get_num_threads()
    owner = np.full(n, -1, np.int64)
    _owners(interleaved(n), owner)
    assert (owner >= 0).all()
    # one thread per residue class, a different one for each class
    classes = [set(owner[t::T].tolist()) for t in range(min(T, n))]
    assert all(len(c) == 1 for c in classes), classes
    assert len(set.union(*classes)) == len(classes)
