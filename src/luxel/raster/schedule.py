"""How parallel loops over screen regions share out their work between threads.

Numba's prange gives each thread one contiguous run of iterations, while the work on screen
is uneven (a model in the middle, sky around it): a straight split leaves one thread with
most of the model.
"""

import math

import numpy as np
from numba import njit


@njit(cache=True)
def scattered(n):
    """int64 (n,): 0..n−1 in an order that scatters neighbours, for parallel loops over
    screen regions. prange gives each thread a contiguous range of iterations and the
    work on screen is uneven (a model in the middle, sky above), so iteration k does
    region (k · stride) mod n — a permutation, with stride coprime to n, near n / φ."""
    stride = max(1, int(n * 0.618)) if n > 2 else 1
    while math.gcd(stride, n) != 1:
        stride += 1
    return (np.arange(n) * stride) % n


@njit(cache=True)
def deal(work, n_lanes):
    """Regions dealt to n_lanes lanes, heaviest first, each to the lane with the least work
    so far (longest-processing-time first: within 4/3 of the best split). work: float64 (n,)
    estimated cost per region. Returns (lane_start int64 (n_lanes + 1,), regions int64 (n,)):
    lane l does regions[lane_start[l]:lane_start[l + 1]]. A prange over the lanes, with as
    many lanes as threads, gives each thread one lane."""
    n = work.shape[0]
    lanes = max(1, min(n_lanes, n))
    load = np.zeros(lanes)
    lane_of = np.empty(n, np.int64)
    for k in np.argsort(-work, kind="mergesort"):
        lane = np.argmin(load)
        lane_of[k] = lane
        load[lane] += work[k]
    lane_start = np.zeros(lanes + 1, np.int64)
    for k in range(n):
        lane_start[lane_of[k] + 1] += 1
    lane_start = np.cumsum(lane_start)
    regions = np.empty(n, np.int64)
    fill = lane_start[:-1].copy()
    for k in range(n):
        regions[fill[lane_of[k]]] = k
        fill[lane_of[k]] += 1
    return lane_start, regions
