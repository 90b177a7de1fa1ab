"""prefetch: a hint only — compiled, it reads nothing the kernel can see and never faults."""

import numpy as np
from numba import njit

from luxel._numba.prefetch import prefetch, prefetch_corners


@njit(cache=True)
def _sum_with_hints(table, faces, far):
    total = 0.0
    for f in range(faces.shape[0]):
        prefetch_corners(table, faces, f)
        prefetch(table, far)  # an index past the end: a prefetch does not fault
        for c in range(3):
            total += table[faces[f, c], 0]
    return total


def test_prefetch_changes_nothing_and_never_faults():
    table = np.arange(30.0).reshape(10, 3)
    faces = np.array([[0, 1, 2], [7, 8, 9]], np.int32)
    expected = table[faces.ravel(), 0].sum()
    assert _sum_with_hints(table, faces, 10 ** 9) == expected
    assert _sum_with_hints.py_func(table, faces, 10 ** 9) == expected  # plain Python: no-op
    assert prefetch(table, 3) is None
