"""What each kernel costs to compile on a first run (issue 21: 10 s for the rasterizer's first
Phong render, 15 s for the ray tracer's first render).

A fresh process on a fresh Numba cache imports luxel and renders one scene; a listener on
Numba's "numba:compile" events records, per kernel, the CPU seconds of its compile
exclusive of the kernels compiled inside it (its callees, each counted as its own row) and
inclusive of them. CPU seconds (time.process_time), not wall: other processes on the
machine then change them little, and Numba compiles on one thread.

    python -m benchmarks.compile                    # both renderers, the 12 dearest kernels
    python -m benchmarks.compile raster --top 40
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: renderer -> (scene file, what `lx.render` is given besides the scene's first camera)
FIRST_RUNS = {
    "raster": ("examples/bunny.yaml", {"shading": "phong"}),
    "raytrace": ("examples/mirror_sphere.yaml", {"renderer": "raytrace"}),
}

CHILD = textwrap.dedent("""
    import time
    cpu, wall = time.process_time(), time.perf_counter()
    import collections, json, sys
    from numba.core import event  # (imported by luxel anyway)

    exclusive, inclusive, count = collections.Counter(), collections.Counter(), collections.Counter()
    stack = []  # [name, CPU at its start, CPU of the compiles nested in it]

    class Compiles(event.Listener):
        def on_start(self, ev):
            f = ev.data["dispatcher"].py_func
            stack.append([f.__module__ + "." + f.__qualname__, time.process_time(), 0.0])

        def on_end(self, ev):
            name, start, nested = stack.pop()
            spent = time.process_time() - start
            exclusive[name] += spent - nested
            count[name] += 1
            if all(s[0] != name for s in stack):  # a recursive compile counts once
                inclusive[name] += spent
            if stack:
                stack[-1][2] += spent

    event.register("numba:compile", Compiles())
    import luxel as lx
    imported = time.process_time() - cpu
    scene = lx.Scene.from_file(sys.argv[1])
    camera = next(iter(scene.cameras.values()))
    cpu = time.process_time()
    lx.render(scene, camera, 64, 48, **json.loads(sys.argv[2]))
    print(json.dumps(dict(
        import_cpu=imported, render_cpu=time.process_time() - cpu,
        wall=time.perf_counter() - wall,
        kernels=[(n, exclusive[n], inclusive[n], count[n]) for n in exclusive])))
""")


def first_run(renderer):
    """The compile profile of `renderer`'s first render in a fresh process on a fresh cache:
    dict(import_cpu, render_cpu, wall, kernels=[(name, exclusive s, inclusive s, compiles)])."""
    scene, options = FIRST_RUNS[renderer]
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = subprocess.run([sys.executable, "-c", CHILD, str(ROOT / scene), json.dumps(options)],
                             env=env, capture_output=True, text=True, check=True, cwd=ROOT)
    return json.loads(out.stdout.strip().splitlines()[-1])


def summary(renderer, profile, top):
    """One line for RESULTS.md: the totals, then the `top` dearest kernels (exclusive)."""
    scene, _ = FIRST_RUNS[renderer]
    kernels = sorted(profile["kernels"], key=lambda k: -k[1])
    compiled = sum(k[1] for k in kernels)
    ours = sum(k[1] for k in kernels if k[0].startswith("luxel."))
    dearest = ", ".join(f"{name.removeprefix('luxel.')} {excl:.1f} s"
                        + (f" ({incl:.1f} s with its callees)" if incl > excl + 0.05 else "")
                        for name, excl, incl, _ in kernels[:top])
    return (f"first-run compile, {renderer} ({scene} at 64x48, fresh Numba cache, fresh "
            f"process, CPU seconds): import {profile['import_cpu']:.1f} s + first render "
            f"{profile['render_cpu']:.1f} s (wall, import included: {profile['wall']:.1f} s); "
            f"{len(kernels)} kernels compiled in {compiled:.1f} s, {ours:.1f} s of them "
            f"luxel's (the rest Numba's own implementations: np.empty, min, ...)"
            + (f"; dearest, exclusive of callees: {dearest}" if top else ""))


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m benchmarks.compile",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("renderers", nargs="*", choices=sorted(FIRST_RUNS),
                        default=sorted(FIRST_RUNS))
    parser.add_argument("--top", type=int, default=12, help="how many kernels to list")
    args = parser.parse_args(argv)
    for renderer in args.renderers:
        profile = first_run(renderer)
        print(summary(renderer, profile, 0))
        print(f"{'exclusive s':>12}{'inclusive s':>12}{'compiles':>9}  kernel")
        for name, excl, incl, n in sorted(profile["kernels"], key=lambda k: -k[1])[:args.top]:
            print(f"{excl:12.2f}{incl:12.2f}{n:9d}  {name}")
        print()


if __name__ == "__main__":
    main()
