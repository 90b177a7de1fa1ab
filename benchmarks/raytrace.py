"""Ray tracer speed: the dragon's primary rays and the glass sphere over a checkerboard.

    python benchmarks/raytrace.py            # 1920x1080
    python benchmarks/raytrace.py --quick    # 640x360, fewer repetitions

Prints, for each case, the BVH build time, ms per frame (median after a warm-up that
also compiles) and primary rays per second. Not a test: numbers depend on the machine.
"""

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import luxel as lx
from luxel import transforms as T
from luxel.raytrace.bvh import build_bvh

sys.path.insert(0, str(Path(__file__).resolve().parent))
from raster import DATA, WHERE, camera_for, scene_with  # noqa: E402


def glass_sphere_scene():
    """SPEC §6's classic: a glass sphere (kt 0.9, ior 1.5) over a checkerboard, one light."""
    scene = lx.Scene(ambient=(0.1, 0.1, 0.1), background=(0.1, 0.1, 0.15))
    board = lx.Texture.checker(squares=8, texels_per_square=1)
    scene.add(lx.primitives.plane(width=20, depth=20),
              lx.Material(diffuse=1, texture=board, texture_filter="nearest", uv_scale=(2, 2)),
              transform=T.translate(0, -1, 0))
    scene.add(lx.primitives.sphere(),
              lx.Material(ambient=0, diffuse=0, specular=1, shininess=200, transparency=0.9,
                          ior=1.5))
    scene.add_light(lx.PointLight(position=(2, 5, 4), intensity=(20, 20, 20)))
    camera = lx.Camera(eye=(0, 1.5, 5), target=(0, -0.3, 0), fovy=np.radians(45))
    return scene, camera


def time_trace(scene, camera, width, height, repeats, **options):
    lx.render(scene, camera, width, height, renderer="raytrace", **options)  # warm-up, JIT
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        lx.render(scene, camera, width, height, renderer="raytrace", **options)
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1000.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="640x360, 3 repetitions")
    args = parser.parse_args()
    width, height = (640, 360) if args.quick else (1920, 1080)
    repeats = 3 if args.quick else 5
    print(f"luxel {lx.__version__} | {os.cpu_count()} cores | numba threads "
          f"{__import__('numba').get_num_threads()} | {width}x{height}, 1 sample per pixel")
    rays = width * height
    cases = []
    if (DATA / "dragon/dragon_vrip.ply").exists():
        dragon = lx.Mesh.load(DATA / "dragon/dragon_vrip.ply")
        small = lx.primitives.sphere()
        build_bvh(small.positions, small.faces)  # compile first: time the build alone
        t = time.perf_counter()
        build_bvh(dragon.positions, dragon.faces)
        build = time.perf_counter() - t
        cases.append((f"dragon {dragon.triangle_count:,} tris, primary rays only (BVH build "
                      f"{build:.2f} s, once per scene)", scene_with(dragon), camera_for(dragon),
                      dict(max_depth=0, shadows=False)))
    else:
        print(f"({DATA / 'dragon/dragon_vrip.ply'} not found: dragon skipped; {WHERE})")
    cases.append(("glass sphere over a checkerboard, max depth 5, shadows",
                  *glass_sphere_scene(), dict(max_depth=5)))
    for name, scene, camera, options in cases:
        ms = time_trace(scene, camera, width, height, repeats, **options)
        print(f"{name}: {ms:.0f} ms/frame, {rays / ms / 1000:.2f} M primary rays/s")


if __name__ == "__main__":
    main()
