"""BVH speed: build time of the Stanford dragon (871k triangles) and closest_hit throughput.

    python benchmarks/bvh.py              # the dragon from ../shared/data
    python benchmarks/bvh.py --repeats 5  # (a 1M-triangle sphere if the data is absent)

Primary rays through the pixel centres of a 640x480, 45° camera looking at the mesh:
framed as in benchmarks/raster.py, and again filling the frame. Prints the median build
time, the hit rate, and Mrays/s for closest_hit and any_hit called ray by ray from a
jitted loop in one thread, then for closest_hit_rays (a prange over rays) on 1 and on
every available thread. Not a test: numbers depend on the machine (and on what else
runs on it: the load average is printed).
"""

import argparse
import os
import platform
import statistics
import time
from pathlib import Path

import numba
import numpy as np
from numba import njit

import luxel as lx
from luxel.raytrace.bvh import any_hit, build_bvh, closest_hit, closest_hit_rays

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"


def primary_rays(mesh, width, height, fovy=np.radians(45), tight=False):
    """Origins, unit directions (W*H, 3) through pixel centres (row 0 at the top), tmin, tmax.

    The camera looks down −z at the mesh: from 2.4 bounding radii away (benchmarks/raster.py's
    framing), or, ``tight``, just far enough that the box's x, y extent fills the frame.
    """
    lo, hi = mesh.bounds
    centre, radius = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
    if tight:
        half = (hi - lo) / 2
        fit = max(half[0] * height / width, half[1]) / np.tan(fovy / 2)
        eye = centre + (0, 0, fit + half[2])
    else:
        eye = centre + (0, 0, 2.4 * radius)
    forward = (centre - eye) / np.linalg.norm(centre - eye)
    right = np.cross(forward, (0.0, 1.0, 0.0))
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    th = np.tan(fovy / 2)
    xs = ((np.arange(width) + 0.5) / width * 2 - 1) * th * width / height
    ys = (1 - (np.arange(height) + 0.5) / height * 2) * th
    X, Y = np.meshgrid(xs, ys)
    d = forward + X[..., None] * right + Y[..., None] * up
    d = (d / np.linalg.norm(d, axis=-1, keepdims=True)).reshape(-1, 3)
    o = np.broadcast_to(eye, d.shape).copy()
    return np.ascontiguousarray(o), np.ascontiguousarray(d), 0.1 * radius, 10 * radius


@njit(cache=True)
def serial_closest(lo, hi, first, count, order, tri, origins, dirs, tmin, tmax):
    hits = 0
    for r in range(origins.shape[0]):
        o = (origins[r, 0], origins[r, 1], origins[r, 2])
        d = (dirs[r, 0], dirs[r, 1], dirs[r, 2])
        t, f, b1, b2 = closest_hit(lo, hi, first, count, order, tri, o, d, tmin, tmax)
        hits += f >= 0
    return hits


@njit(cache=True)
def serial_any(lo, hi, first, count, order, tri, origins, dirs, tmin, tmax):
    hits = 0
    for r in range(origins.shape[0]):
        o = (origins[r, 0], origins[r, 1], origins[r, 2])
        d = (dirs[r, 0], dirs[r, 1], dirs[r, 2])
        hits += any_hit(lo, hi, first, count, order, tri, o, d, tmin, tmax)
    return hits


def median_time(fn, repeats):
    fn()  # warm-up (and JIT)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    args = ap.parse_args()

    path = DATA / "dragon" / "dragon_vrip.ply"
    if path.exists():
        mesh, name = lx.Mesh.load(path), "dragon"
    else:
        print(f"({path} not found: a 1M-triangle sphere instead; put the project's data "
              f"folder at {DATA}, ../shared/data beside the repository)")
        mesh, name = lx.primitives.sphere(slices=1000, stacks=500), "sphere"
    F = len(mesh.faces)
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
          f"numba {numba.__version__}, load average {os.getloadavg()[0]:.2f} at start")

    build_bvh(np.eye(3), [[0, 1, 2]])  # JIT / cache load
    builds = []
    for _ in range(args.repeats):
        t = time.perf_counter()
        bvh = build_bvh(mesh.positions, mesh.faces)
        builds.append(time.perf_counter() - t)
    leaves = bvh.count[bvh.count > 0]
    print(f"{name}: {F} triangles, build {statistics.median(builds):.3f} s (median of "
          f"{args.repeats}), {bvh.node_count} nodes, {len(leaves)} leaves, "
          f"{leaves.mean():.2f} triangles per leaf")

    n_threads = numba.config.NUMBA_NUM_THREADS
    for tight in (False, True):
        o, d, tmin, tmax = primary_rays(mesh, args.width, args.height, tight=tight)
        R = len(o)
        hits = serial_closest(*bvh, o, d, tmin, tmax)
        print(f"{args.width}x{args.height} primary rays, "
              f"{'filling the frame' if tight else 'framed as in raster.py'}: {R} rays, "
              f"{hits / R:.1%} hit")
        t = median_time(lambda: serial_closest(*bvh, o, d, tmin, tmax), args.repeats)
        print(f"  closest_hit, one thread, ray by ray: {R / t / 1e6:.2f} Mrays/s "
              f"({t * 1e3:.0f} ms)")
        t = median_time(lambda: serial_any(*bvh, o, d, tmin, tmax), args.repeats)
        print(f"  any_hit,     one thread, ray by ray: {R / t / 1e6:.2f} Mrays/s "
              f"({t * 1e3:.0f} ms)")
        for threads in sorted({1, n_threads}):
            numba.set_num_threads(threads)
            t = median_time(lambda: closest_hit_rays(*bvh, o, d, tmin, tmax), args.repeats)
            print(f"  closest_hit_rays (prange), {threads} thread{'s' if threads > 1 else ''}: "
                  f"{R / t / 1e6:.2f} Mrays/s ({t * 1e3:.0f} ms)")
        numba.set_num_threads(n_threads)
    print(f"(numba threading layer: {numba.threading_layer()})")


if __name__ == "__main__":
    main()
