"""luxel.distributed: frames rendered by a real Dask cluster — a distributed.LocalCluster
of 2 worker processes (not threads) on 127.0.0.1, started once for the module and closed
after it — are the same bits as local renders, survive a killed worker, and an
unreachable scheduler is a one-line error (exit 2) within seconds.

Images are tiny (48x36) and the workers load the kernels the test process compiled from
the shared cache: the module takes 20-40 s beyond that compile (the workers' start,
mostly importing numpy, Numba and luxel; a 3 s connect timeout; a replaced worker).
"""

import importlib
import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

pytest.importorskip("distributed")

import luxel as lx  # noqa: E402
from luxel import cli  # noqa: E402
from luxel import distributed as dd  # noqa: E402
from luxel.animation import render_frame  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
ORBIT = ROOT / "examples" / "orbit.yaml"
W, H = 48, 36
OPTIONS = {"width": W, "height": H}


@pytest.fixture(scope="module")
def scene():
    return lx.Scene.from_file(ORBIT)


@pytest.fixture(scope="module")
def local(scene):
    """frame -> pixels rendered in this process (compiling the kernels for the workers)."""
    cache = {}

    def get(k):
        if k not in cache:
            cache[k] = render_frame(scene, k, **OPTIONS)
        return cache[k]

    get(0)
    return get


@pytest.fixture(scope="module")
def cluster(local):
    client, cluster = dd.connect(workers=2)
    client.wait_for_workers(2, timeout=60)
    yield client, cluster
    dd.close(client, cluster)


def test_frames_from_workers_are_the_local_bits(cluster, scene, local):
    client, _ = cluster
    data = dd.scatter_scene(client, scene)
    report, first = dd.warm(client, data, 0, None, "orbit", False, OPTIONS)
    assert len(report) == 2 and all(seconds > 0 for _, _, seconds, _ in report)
    np.testing.assert_array_equal(first, local(0))
    got = dict(dd.render_frames(client, data, (24, 48, 96), **OPTIONS))
    assert sorted(got) == [24, 48, 96]
    for k, pixels in got.items():
        np.testing.assert_array_equal(pixels, local(k), err_msg=f"frame {k}")
    workers = {w for w in client.who_has(data)[data.key]}
    assert len(workers) == 2                               # the scene went to both, once


def test_a_killed_worker_loses_only_its_frames(cluster, scene, local):
    client, _ = cluster
    data = dd.scatter_scene(client, scene)
    pids = client.run(os.getpid)
    frames = list(range(30, 42))
    stream = dd.render_frames(client, data, frames, **OPTIONS)
    got = dict([next(stream)])
    victim = next(iter(pids.values()))
    os.kill(victim, signal.SIGKILL)                        # mid-job: frames still in flight
    got.update(stream)
    assert sorted(got) == frames
    for k in frames:
        np.testing.assert_array_equal(got[k], local(k), err_msg=f"frame {k}")


def test_animate_on_the_cluster_writes_the_local_frames(cluster, tmp_path):
    client, _ = cluster
    args = ["--frames", "40:44", "--width", str(W), "--height", str(H)]
    runner = CliRunner()
    result = runner.invoke(cli.main, ["animate", str(ORBIT), "-o", str(tmp_path / "dask"), *args,
                                      "--scheduler", client.scheduler.address])
    assert result.exit_code == 0, result.output
    assert "warm-up: worker" in result.stderr
    result = runner.invoke(cli.main, ["animate", str(ORBIT), "-o", str(tmp_path / "here"), *args])
    assert result.exit_code == 0, result.output
    for k in range(40, 44):
        name = f"{k:04d}.png"
        assert (tmp_path / "dask" / name).read_bytes() == (tmp_path / "here" / name).read_bytes()


def test_a_still_in_bands_on_the_cluster_is_the_local_render(cluster, tmp_path, monkeypatch):
    """`luxel render --scheduler`: the frame's bands of rows rendered by the workers and
    written in order into the PNG are the pixels of the local render."""
    monkeypatch.setattr(importlib.import_module("luxel.render"), "BAND_BYTES", W * 16 * 24)
    client, _ = cluster
    client.wait_for_workers(2, timeout=60)          # the one a test before may have killed
    args = ["--frame", "12", "--width", str(W), "--height", str(H), "--srgb"]
    runner = CliRunner()
    result = runner.invoke(cli.main, ["render", str(ORBIT), "-o", str(tmp_path / "dask.png"),
                                      *args, "--scheduler", client.scheduler.address])
    assert result.exit_code == 0, result.output
    assert result.stderr.count("warm-up: worker") == 2
    result = runner.invoke(cli.main, ["render", str(ORBIT), "-o", str(tmp_path / "here.png"),
                                      *args])
    assert result.exit_code == 0, result.output
    with Image.open(tmp_path / "dask.png") as a, Image.open(tmp_path / "here.png") as b:
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))
    # three bands (16, 16 and 4 rows), in order, straight from the workers
    data = dd.scatter_scene(client, lx.Scene.from_file(ORBIT).at(12))
    bands = [(0, 16), (16, 32), (32, H)]
    got = list(dd.render_bands(client, data, bands, srgb=True, ahead=1, **OPTIONS))
    assert [len(b) for b in got] == [16, 16, 4]
    with Image.open(tmp_path / "here.png") as b:
        np.testing.assert_array_equal(np.concatenate(got), np.asarray(b))


def test_an_unreachable_scheduler_is_one_line_within_seconds(tmp_path):
    start = time.monotonic()
    result = CliRunner().invoke(cli.main, ["animate", str(ORBIT), "-o", str(tmp_path / "f"),
                                           "--scheduler", "tcp://127.0.0.1:9", "--width", "8",
                                           "--height", "8"])
    elapsed = time.monotonic() - start
    assert result.exit_code == 2, result.output
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in result.output
    assert result.output.count("\n") == 1 and elapsed < 15
    assert not list((tmp_path / "f").glob("*.png"))
