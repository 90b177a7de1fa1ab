"""Signals: a real `luxel render` process stopped by SIGTERM, SIGHUP, SIGINT or SIGKILL at
several moments (while loading, while writing the PNG) exits cleanly with 128 + the signal's
number, leaves no temporary file and no partial image, and a later write into the folder
removes the temporaries a killed writer left (luxel.image.remove_stale_temporaries)."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from luxel import image

SRC = Path(__file__).resolve().parents[1] / "src"
SCENE = """\
camera: {eye: [0, 0, 4], target: [0, 0, 0]}
lights: [{type: point, position: [3, 4, 5]}]
materials: {red: {diffuse: [0.8, 0.2, 0.2], specular: 1, shininess: 32}}
meshes: {ball: {primitive: sphere, slices: 16, stacks: 8}}
nodes: [{mesh: ball, material: red}]
"""
SIZE = "2048"   # a PNG write that lasts long enough (a few tenths of a second) to be caught

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")


def luxel(folder, *args):
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    return subprocess.Popen([sys.executable, "-m", "luxel", "render", "s.yaml", *args],
                            cwd=folder, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A folder with the scene, whose kernels are compiled (one small render)."""
    path = tmp_path_factory.mktemp("signals")
    (path / "s.yaml").write_text(SCENE)
    proc = luxel(path, "-o", "warm.png", "--width", "64", "--height", "48")
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    return path


def temporaries(folder):
    return [p.name for p in folder.iterdir() if p.name.endswith(".tmp")]


def wait_for_temporary(proc, folder, timeout=300):
    """Poll until the writer's temporary file appears (the PNG write has begun)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        found = temporaries(folder)
        if found:
            return found
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.002)
    raise AssertionError("the temporary file never appeared")


@pytest.mark.parametrize("signum, status", [(signal.SIGTERM, 143), (signal.SIGHUP, 129),
                                            (signal.SIGINT, 130)])
def test_a_signal_during_the_png_write_removes_the_temporary(folder, signum, status):
    (folder / "out.png").write_bytes(b"the previous image")
    proc = luxel(folder, "-o", "out.png", "--width", SIZE, "--height", SIZE)
    seen = wait_for_temporary(proc, folder)
    assert seen[0].startswith(f".out.png.{proc.pid}.")         # the pid is in the name
    proc.send_signal(signum)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == status, err
    assert temporaries(folder) == []
    assert (folder / "out.png").read_bytes() == b"the previous image"   # not replaced
    assert "Traceback" not in err and out == ""
    assert len(err.strip().splitlines()) == 1


def handles_sigterm(pid):
    """Whether the process has its own SIGTERM handler yet (Linux: SigCgt in /proc)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) >> (signal.SIGTERM - 1) & 1)
    return False


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs Linux's /proc")
def test_sigterm_before_the_write_exits_143(folder):
    """Once the program runs (its handler installed: loading, compiling or rendering),
    SIGTERM ends it with 143 and no file; before that, Python itself is still starting
    and the signal's default action applies (nothing is written yet either)."""
    proc = luxel(folder, "-o", "early.png", "--width", SIZE, "--height", SIZE)
    end = time.monotonic() + 300
    while not handles_sigterm(proc.pid):
        assert proc.poll() is None and time.monotonic() < end
        time.sleep(0.002)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 143, err
    assert "Traceback" not in err
    assert not (folder / "early.png").exists() and temporaries(folder) == []


def test_a_killed_writers_temporary_is_removed_at_the_next_write(folder):
    proc = luxel(folder, "-o", "k.png", "--width", SIZE, "--height", SIZE)
    (left,) = wait_for_temporary(proc, folder)
    proc.kill()                      # SIGKILL: nothing can clean up
    proc.wait(timeout=60)
    assert temporaries(folder) == [left]
    # a concurrent writer's fresh temporary (a live pid) is kept
    live = folder / f".other.png.{os.getpid()}.abcdefgh.tmp"
    live.write_bytes(b"")
    stale_time = time.time() - image.STALE_SECONDS - 5      # as if written a while ago
    os.utime(folder / left, (stale_time, stale_time))
    done = luxel(folder, "-o", "next.png", "--width", "32", "--height", "24")
    out, err = done.communicate(timeout=300)
    assert done.returncode == 0, err
    assert temporaries(folder) == [live.name]
    live.unlink()


def test_stale_rules(tmp_path):
    """Which temporaries a write removes: the writer gone and quiet for STALE_SECONDS, or
    anything quiet for ABANDONED_SECONDS; never a live writer's, nor other files."""
    now = time.time()
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    names = {
        "dead_old": (f".a.png.{gone.pid}.abcdefgh.tmp", now - image.STALE_SECONDS - 1),
        "dead_new": (f".b.png.{gone.pid}.abcdefgh.tmp", now),
        "live_old": (f".c.png.{os.getppid()}.abcdefgh.tmp", now - image.STALE_SECONDS - 1),
        "abandoned": (f".d.png.{os.getppid()}.abcdefgh.tmp", now - image.ABANDONED_SECONDS - 1),
        "not_ours": (".e.png.tmp", now - image.ABANDONED_SECONDS - 1),
    }
    for name, when in names.values():
        (tmp_path / name).write_bytes(b"x")
        os.utime(tmp_path / name, (when, when))
    removed = image.remove_stale_temporaries(tmp_path, now=now)
    assert sorted(removed) == sorted([names["dead_old"][0], names["abandoned"][0]])
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == sorted(names[k][0] for k in ("dead_new", "live_old", "not_ours"))
