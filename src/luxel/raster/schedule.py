"""How parallel loops over screen regions share out their work between threads.

Numba's prange gives each thread one contiguous run of iterations, while the work on screen
is uneven (a model in the middle, sky around it): a straight split leaves one thread with
most of the model. (Dealing the tiles to the threads by an estimate of their work, triangles
plus pixels, balanced the estimate exactly but measured slower than this order on the
dragon and the small bunny, so it is not used.)
"""

import math

import numpy as np


def scattered(n):
    """int64 (n,): 0..n−1 in an order that scatters neighbours, for parallel loops over
    screen regions. prange gives each thread a contiguous range of iterations and the
    work on screen is uneven (a model in the middle, sky above), so iteration k does
    region (k · stride) mod n — a permutation, with stride coprime to n, near n / φ.
    (Plain NumPy, passed to the kernels: compiled, it cost half a second of a cold start.)"""
    stride = max(1, int(n * 0.618)) if n > 2 else 1
    while math.gcd(stride, n) != 1:
        stride += 1
    return (np.arange(n) * stride) % n
