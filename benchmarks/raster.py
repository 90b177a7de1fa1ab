"""Rasterizer speed: ms per frame by mesh size, resolution and shading mode, and JIT cost.

    python benchmarks/raster.py            # full table
    python benchmarks/raster.py --quick    # fewer repetitions, 640x480 only

Prints the median of several renders after a warm-up, per shading mode, for the
Stanford bunny (69k triangles) and dragon (871k) from ../shared/data, and UV spheres
of 100k and 1M triangles (which need no data files), and
the first-call cost (import + first render) in a fresh process with a cold and with
a warm Numba cache. Not a test: numbers depend on the machine.
"""

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time

from pathlib import Path

import numpy as np

import luxel as lx

MODES = ("flat", "gouraud", "phong")


DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
#: What to do when a large model is missing (the small ones ship in luxel.data).
WHERE = (f"the large models (bunny/bun_zipper.ply, dragon/dragon_vrip.ply) are read from {DATA}: "
         "put the project's data folder there, ../shared/data beside the repository")


def camera_for(mesh):
    """A 45° camera that frames the mesh's bounding sphere, looking down −z."""
    lo, hi = mesh.bounds
    centre, radius = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
    return lx.Camera(eye=centre + (0, 0, 2.4 * radius), target=centre, fovy=np.radians(45),
                     near=0.1 * radius, far=10 * radius)


def scene_with(mesh):
    scene = lx.Scene(ambient=(0.1, 0.1, 0.1))
    scene.add(mesh, lx.Material(diffuse=(0.8, 0.3, 0.2), specular=(1, 1, 1), shininess=40))
    lo, hi = mesh.bounds
    scene.add_light(lx.PointLight(position=hi + (hi - lo), intensity=(6, 6, 6), d0=1.0))
    return scene


#: Issue 21's framings: the share of the frame's pixels the model covers
COVERAGES = (0.15, 0.50)


def framed_camera(scene, mesh, coverage, aspect=16 / 9):
    """A 45° camera looking down −z at the mesh's centre from the distance at which it
    covers ``coverage`` of a frame of that aspect (found by bisection on small renders)."""
    lo, hi = mesh.bounds
    centre, radius = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2

    def camera(k):
        return lx.Camera(eye=centre + (0, 0, k * radius), target=centre, fovy=np.radians(45),
                         near=0.05 * radius, far=20 * radius)

    def covered(k):
        frame = lx.render(scene, camera(k), round(120 * aspect), 120, cull_backfaces=False)
        return float((frame.face_id >= 0).mean())

    near, far = 0.6, 12.0  # distances in bounding radii: near covers more than far
    for _ in range(14):
        mid = (near * far) ** 0.5
        near, far = (mid, far) if covered(mid) > coverage else (near, mid)
    return camera((near * far) ** 0.5)


def lit(scene, mesh, n_lights):
    """The scene with ``n_lights`` point lights around the mesh (their sum as bright as the
    one light of scene_with)."""
    lo, hi = mesh.bounds
    size = hi - lo
    out = lx.Scene(ambient=scene.ambient)
    (node,) = scene.root.children
    out.add(node.mesh, node.material)
    corners = [(1, 1, 1), (-1, 1, 1), (1, -1, 1), (-1, 0.5, -1)][:n_lights]
    for c in corners:
        out.add_light(lx.PointLight(position=(lo + hi) / 2 + np.multiply(c, size),
                                    intensity=(6 / n_lights,) * 3, d0=1.0))
    return out


def time_render(scene, camera, width, height, mode, repeats):
    lx.render(scene, camera, width, height, shading=mode)  # warm-up (and JIT)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        lx.render(scene, camera, width, height, shading=mode)
        times.append((time.perf_counter() - t) * 1000.0)
    return statistics.median(times)


def texture_costs(repeats, size):
    """A tiled floor receding to the horizon (every pixel below it textured) and Spot the cow
    with its texture: Phong untextured vs each texture filter."""
    width, height = size
    texture = lx.Texture.load(lx.data.path("spot_texture.png"))
    floor = lx.primitives.plane(width=400, depth=400)
    camera = lx.Camera(eye=(0, 1.5, 3), target=(0, 0.5, -4), fovy=np.radians(60), near=0.05, far=500)
    cells = []
    for filt in (None, "nearest", "bilinear", "trilinear"):
        scene = lx.Scene(ambient=(0.2, 0.2, 0.2))
        options = {} if filt is None else dict(texture=texture, texture_filter=filt)
        scene.add(floor, lx.Material(diffuse=1, specular=0.3, shininess=20, uv_scale=(100, 100),
                                     **options))
        scene.add_light(lx.PointLight(position=(0, 5, 0), intensity=(8, 8, 8)))
        cells.append(time_render(scene, camera, width, height, "phong", repeats))
    print(f"textured floor {width}x{height}, phong: untextured {cells[0]:.1f} ms | nearest "
          f"{cells[1]:.1f} | bilinear {cells[2]:.1f} | trilinear {cells[3]:.1f} ms "
          f"(trilinear / untextured = {cells[3] / cells[0]:.2f}x)")


def explain_costs(mesh, name, repeats, size):
    """lx.explain against lx.render of the same frame (two lights), per mode: the terms come
    out of the same kernels, in the same pass, so the ratio is the price of writing them.
    The two take turns (render, explain, render, ...: the machine's load changes under
    both alike); the medians, and the load average at the end, are printed. Each call
    drops the last one's result, so the buffer pool recycles its arrays (a first call in
    a process also pays the page faults of its memory: docs/performance.md)."""
    width, height = size
    scene, camera = scene_with(mesh), camera_for(mesh)
    scene.add_light(lx.DirectionalLight(direction=(0, -1, 0), intensity=(0.2, 0.2, 0.2)))
    cells = []
    for mode in MODES:
        times = {lx.render: [], lx.explain: []}
        for fn in times:  # warm-up (and JIT)
            fn(scene, camera, width, height, shading=mode)
        for _ in range(repeats):
            for fn, spent in times.items():
                t = time.perf_counter()
                fn(scene, camera, width, height, shading=mode)
                spent.append((time.perf_counter() - t) * 1000.0)
        render, explain = (statistics.median(spent) for spent in times.values())
        cells.append(f"{mode} {explain:.1f} / {render:.1f} ms = {explain / render:.2f}x")
    print(f"explain / render, {name} {width}x{height}, 2 lights: " + " | ".join(cells)
          + f" (load average {os.getloadavg()[0]:.2f})")


FIRST_CALL = textwrap.dedent("""
    import time
    t = time.perf_counter()
    import luxel as lx
    scene = lx.Scene()
    scene.add(lx.primitives.sphere(), lx.Material())
    scene.add_light(lx.PointLight(position=(2, 2, 2)))
    for mode in ("flat", "gouraud", "phong"):
        lx.render(scene, lx.Camera(eye=(0, 0, 4)), 64, 64, shading=mode)
    print(time.perf_counter() - t)
""")


# The first explain after a render of the same frame, in a fresh process: explain runs the
# render's compiled kernels (illumination.NO_TERMS), so it should compile nothing more.
FIRST_EXPLAIN = textwrap.dedent("""
    import time
    import luxel as lx
    scene = lx.Scene()
    scene.add(lx.primitives.sphere(), lx.Material())
    scene.add_light(lx.PointLight(position=(2, 2, 2)))
    camera = lx.Camera(eye=(0, 0, 4))
    for renderer in ("raster", "raytrace"):
        t = time.perf_counter()
        lx.render(scene, camera, 64, 64, renderer=renderer)
        rendered = time.perf_counter() - t
        t = time.perf_counter()
        lx.explain(scene, camera, 64, 64, renderer=renderer)
        print(renderer, rendered, time.perf_counter() - t)
""")


def fresh_process(script, cache_dir):
    """The lines a fresh Python process running ``script`` prints, Numba's cache in cache_dir."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    out = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                         text=True, check=True)
    return out.stdout.strip().splitlines()


def first_call_seconds(cache_dir):
    return float(fresh_process(FIRST_CALL, cache_dir)[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="3 repetitions, 640x480 only")
    args = parser.parse_args()
    repeats = 3 if args.quick else 7
    sizes = [(640, 480)] if args.quick else [(640, 480), (1920, 1080)]
    meshes = {}
    for name, file in (("bunny", "bunny/bun_zipper.ply"), ("dragon", "dragon/dragon_vrip.ply")):
        if (DATA / file).exists():
            meshes[name] = lx.Mesh.load(DATA / file)
        else:
            print(f"({DATA / file} not found: {name} skipped; {WHERE})")
    meshes["sphere 100k"] = lx.primitives.sphere(slices=317, stacks=158)
    meshes["sphere 1M"] = lx.primitives.sphere(slices=1000, stacks=500)
    print(f"luxel {lx.__version__} | Python {platform.python_version()} | "
          f"{platform.machine()} | {os.cpu_count()} cores | numba threads "
          f"{__import__('numba').get_num_threads()}")
    print(f"{'mesh':<14}{'triangles':>10}{'size':>11}" + "".join(f"{m + ' ms':>12}" for m in MODES))
    for name, mesh in meshes.items():
        scene, camera = scene_with(mesh), camera_for(mesh)
        for width, height in sizes:
            cells = [time_render(scene, camera, width, height, m, repeats) for m in MODES]
            print(f"{name:<14}{mesh.triangle_count:>10,}{f'{width}x{height}':>11}"
                  + "".join(f"{c:>12.1f}" for c in cells))
    texture_costs(repeats, sizes[-1])
    name = "bunny" if "bunny" in meshes else "sphere 100k"
    for size in sizes:
        explain_costs(meshes[name], name, repeats, size)
    with tempfile.TemporaryDirectory() as cache:
        cold = first_call_seconds(cache)
        warm = first_call_seconds(cache)
    print(f"first call (import + first render of each mode, fresh process): "
          f"cold cache {cold:.1f} s, warm cache {warm:.2f} s")
    with tempfile.TemporaryDirectory() as cache:
        cells = [f"{name}: render {float(r):.1f} s, then explain {float(e):.2f} s"
                 for name, r, e in map(str.split, fresh_process(FIRST_EXPLAIN, cache))]
    print("first explain after a first render (cold cache, fresh process): " + " | ".join(cells))


if __name__ == "__main__":
    main()
