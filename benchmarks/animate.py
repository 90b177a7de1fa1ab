"""Animation throughput: frames per second of a bunny orbit, in one process and on Dask.

    python benchmarks/animate.py                  # 120 frames at 640x480
    python benchmarks/animate.py --frames 24      # a shorter run

The scene is examples/bunny.yaml (the Stanford bunny from ../shared/data) with a camera
track that orbits it once (a smooth track through 9 keys). Prints frames per second for
the plain loop (animation.render_frame in this process), for a Dask LocalCluster of 1
and of 2 worker processes (frames as tasks, pixels streamed back with as_completed; the
warm-up is timed apart), and the Dask path's overhead per frame (1 worker against the
plain loop). Frames are not written to disk, so this is rendering and transport only.
Not a test: the numbers depend on the machine and on what else runs on it.
"""

import argparse
import math
import os
import time
from pathlib import Path

import luxel as lx
from luxel import distributed as dd
from luxel.animation import Animation, Track, render_frame

ROOT = Path(__file__).resolve().parents[1]


def bunny_orbit(frames):
    scene = lx.Scene.from_file(ROOT / "examples" / "bunny.yaml")
    camera = scene.cameras["default"]
    target = camera.target
    dx, dz = camera.eye[0] - target[0], camera.eye[2] - target[2]
    radius, height = math.hypot(dx, dz), camera.eye[1]
    keys = [((frames - 1) * i / 8, (target[0] + radius * math.sin(2 * math.pi * i / 8), height,
                                    target[2] + radius * math.cos(2 * math.pi * i / 8)))
            for i in range(9)]
    scene.animation = Animation(frames, 24, [Track(camera, "eye", keys, "smooth")])
    return scene


def plain_loop(scene, frames, options):
    render_frame(scene, 0, **options)                      # warm: compile or load
    start = time.perf_counter()
    for k in range(frames):
        render_frame(scene, k, **options)
    return time.perf_counter() - start


def on_dask(scene, frames, options, workers):
    client, cluster = dd.connect(workers=workers)
    try:
        client.wait_for_workers(workers, timeout=120)
        begin = time.perf_counter()
        data = dd.scatter_scene(client, scene)
        report, _ = dd.warm(client, data, 0, None, "bunny", False, options)
        warm = time.perf_counter() - begin
        start = time.perf_counter()
        n = sum(1 for _ in dd.render_frames(client, data, range(frames), **options))
        assert n == frames
        return time.perf_counter() - start, warm, report
    finally:
        dd.close(client, cluster)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=120)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    args = parser.parse_args()
    scene = bunny_orbit(args.frames)
    options = {"width": args.width, "height": args.height}
    print(f"bunny orbit, {args.frames} frames at {args.width}x{args.height}, "
          f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}")
    loop = plain_loop(scene, args.frames, options)
    print(f"  plain loop      {args.frames / loop:6.2f} frames/s  ({loop / args.frames * 1e3:.0f} "
          f"ms a frame)")
    per_frame = {}
    for workers in (1, 2):
        seconds, warm, report = on_dask(scene, args.frames, options, workers)
        per_frame[workers] = seconds / args.frames
        warmups = ", ".join(f"{s:.1f} s ({'compiled' if c else 'loaded'})"
                            for _, _, s, c in report)
        print(f"  Dask, {workers} worker{'s' if workers > 1 else ' '} {args.frames / seconds:6.2f} "
              f"frames/s  (warm-up {warm:.1f} s: {warmups})")
    print(f"  Dask overhead   {(per_frame[1] - loop / args.frames) * 1e3:+.0f} ms a frame "
          f"(1 worker against the plain loop)")


if __name__ == "__main__":
    main()
