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
    """Regions dealt to n_lanes lanes, each in turn to the lane with the least work so far
    (greedy list scheduling: no lane gets more than the average plus one region's work),
    the regions heavier than average first, so that the light ones even out the end.
    work: float64 (n,) estimated cost per region. Returns (lane_start int64 (lanes + 1,),
    regions int64 (n,)): lane l does regions[lane_start[l]:lane_start[l + 1]]. A prange over
    the lanes, with as many lanes as threads, gives each thread one lane. (Not a full sort,
    heaviest first: Numba's argsort alone takes seconds to compile.)"""
    n = work.shape[0]
    lanes = max(1, min(n_lanes, n))
    mean = work.sum() / max(n, 1)
    load = np.zeros(lanes)
    lane_of = np.empty(n, np.int64)
    lane_start = np.zeros(lanes + 1, np.int64)
    for heavy in (True, False):
        for k in range(n):
            if (work[k] > mean) != heavy:
                continue
            best = 0
            for lane in range(1, lanes):
                if load[lane] < load[best]:
                    best = lane
            lane_of[k] = best
            load[best] += work[k]
            lane_start[best + 1] += 1
    for lane in range(lanes):
        lane_start[lane + 1] += lane_start[lane]
    regions = np.empty(n, np.int64)
    fill = lane_start[:lanes].copy()
    for k in range(n):
        regions[fill[lane_of[k]]] = k
        fill[lane_of[k]] += 1
    return lane_start, regions
