"""One large still, whole, in bands and in bands on Dask workers: time and peak memory.

    python benchmarks/tiles.py                          # 16384 x 16384, examples/bunny.yaml
    python benchmarks/tiles.py --size 4096 --cases bands workers2
    python benchmarks/tiles.py --scene examples/mirror_sphere.yaml --renderer raytrace --size 2048

Cases, each in a fresh process, one after another (the kernels are compiled into the cache
by a small render first, so no case pays for compiling them):
  whole     lx.render of the whole frame, then Frame.save (the PNG written in bands of rows
            from the whole colour array): what `luxel render` did before it rendered in bands
  bands     `luxel render` (in this process, through click), which renders a frame of 8
            megapixels or more in bands of rows (lx.render_bands) and encodes each into the
            PNG as it comes
  workersN  `luxel render --workers N`: a Dask LocalCluster of N worker processes renders the
            bands, the client encodes them in order
Reported per case: wall time, the peak resident memory (VmHWM) of the process that writes
the PNG and, with workers, of the largest worker (asked just before the cluster closes),
and whether the PNG's pixels equal the first case's. Not a test:
the numbers depend on the machine and on what else runs on it (the load average is printed).
"""

import argparse
import hashlib
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def peak_rss():
    """This process's peak resident memory in bytes: VmHWM, which (unlike ru_maxrss, which
    keeps the forking parent's peak across exec) counts only this program's own memory."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def child(case, scene, size, renderer, out):
    """Run one case in this process; print its figures as JSON."""
    from luxel import cli
    from luxel import distributed as dd

    workers = []
    close = dd.close

    def close_after_asking(client, cluster):         # each worker's peak, before it goes
        workers.extend(client.run(peak_rss).values())
        close(client, cluster)

    dd.close = close_after_asking
    start = time.perf_counter()
    if case == "whole":
        import luxel as lx

        loaded = lx.Scene.from_file(scene)
        _, camera = cli.pick_camera(loaded, scene, None)
        lx.render(loaded, camera, size, size, renderer=renderer).save(out)
    else:
        args = ["render", scene, "-o", out, "--width", str(size), "--height", str(size),
                "--renderer", renderer]
        if case.startswith("workers"):
            args += ["--workers", case[len("workers"):]]
        cli.main(args, standalone_mode=False)
    seconds = time.perf_counter() - start
    print(json.dumps({"seconds": seconds, "client": peak_rss(),
                      "worker": max(workers) if workers else None}))


def _gb(n):
    return "-" if n is None else f"{n / 2**30:.2f} GiB"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--size", type=int, default=16384)
    parser.add_argument("--scene", default=str(ROOT / "examples" / "bunny.yaml"))
    parser.add_argument("--renderer", default="raster", choices=("raster", "raytrace"))
    parser.add_argument("--cases", nargs="+", default=["whole", "bands", "workers1", "workers2"])
    parser.add_argument("--child", help=argparse.SUPPRESS)
    parser.add_argument("--out", help=argparse.SUPPRESS)
    a = parser.parse_args()
    if a.child:
        return child(a.child, a.scene, a.size, a.renderer, a.out)

    import numpy as np
    from PIL import Image

    Image.MAX_IMAGE_PIXELS = None
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    with tempfile.TemporaryDirectory() as folder:                     # compile into the cache
        subprocess.run([sys.executable, "-m", "luxel", "render", a.scene, "-o",
                        str(Path(folder) / "warm.png"), "--width", "64", "--height", "64",
                        "--renderer", a.renderer], env=env, check=True, capture_output=True)
    print(f"{a.size}x{a.size}, {Path(a.scene).name}, {a.renderer}; "
          f"load average {os.getloadavg()[0]:.2f} at the start")
    print(f"{'case':<10} {'seconds':>8} {'writer peak':>12} {'worker peak':>12}  pixels")
    reference = None
    with tempfile.TemporaryDirectory() as folder:
        for case in a.cases:
            out = str(Path(folder) / f"{case}.png")
            run = subprocess.run([sys.executable, __file__, "--child", case, "--scene", a.scene,
                                  "--size", str(a.size), "--renderer", a.renderer, "--out", out],
                                 env=env, capture_output=True, text=True)
            if run.returncode != 0:
                print(f"{case:<10} failed: {run.stderr.strip().splitlines()[-1:]}")
                continue
            figures = json.loads(run.stdout.strip().splitlines()[-1])
            with Image.open(out) as im:               # a digest: this process stays small
                digest = hashlib.sha256(np.asarray(im).tobytes()).hexdigest()
            same = "reference" if reference is None else \
                ("identical" if digest == reference else "DIFFERENT")
            reference = digest if reference is None else reference
            os.unlink(out)
            print(f"{case:<10} {figures['seconds']:>8.1f} {_gb(figures['client']):>12} "
                  f"{_gb(figures['worker']):>12}  {same}", flush=True)
    print(f"load average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()
