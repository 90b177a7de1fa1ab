"""Signals: a real `luxel render` process stopped by SIGTERM, SIGHUP, SIGINT or SIGKILL at
several moments (while loading, while writing the PNG) exits cleanly with 128 + the signal's
number, leaves no temporary file and no partial image, and a later write into the folder
removes the temporaries a killed writer left (luxel.image.remove_stale_temporaries); a stop
that a library swallows still stops the run, and one that comes while Numba compiles or
loads a kernel waits for it (luxel.stopping)."""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

import numpy as np

from luxel import atomic, image, stopping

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
def warmed(tmp_path_factory):
    """The scene's kernels compiled, once for the module (one small render)."""
    path = tmp_path_factory.mktemp("signals")
    (path / "s.yaml").write_text(SCENE)
    proc = luxel(path, "-o", "warm.png", "--width", "64", "--height", "48")
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    return path


@pytest.fixture
def folder(warmed, tmp_path):
    """A folder of the test's own with the scene (what one test leaves, no other sees)."""
    (tmp_path / "s.yaml").write_text(SCENE)
    return tmp_path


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


def handles_sigterm(pid, signum=signal.SIGTERM):
    """Whether the process has its own handler for signum yet (Linux: SigCgt in /proc)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) >> (signum - 1) & 1)
    return False


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs Linux's /proc")
def test_sigint_while_the_program_imports_exits_130_without_a_traceback(folder):
    """Ctrl-C in the first second, while ``luxel`` still imports numpy and Numba (before its
    command installs luxel.stopping's handlers), ends it as a later one does: 130, one
    line, no traceback (it used to print numpy's import stack and exit -2)."""
    proc = luxel(folder, "-o", "early.png")
    end = time.monotonic() + 300
    while "numpy" not in Path(f"/proc/{proc.pid}/maps").read_text():  # luxel is importing
        assert proc.poll() is None and time.monotonic() < end
        time.sleep(0.002)
    assert not handles_sigterm(proc.pid), "the command started before the signal was sent"
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and err.strip() == "luxel: interrupted" and out == ""
    assert not (folder / "early.png").exists() and temporaries(folder) == []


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


SWALLOWING = """\
import signal, sys
from luxel import cli
module = sys.modules["luxel.render"]
render = module.render

def swallowing(*args, **kwargs):   # what trimesh's optional imports do to a stop
    try:
        signal.raise_signal(signal.SIGTERM)
    except BaseException:
        pass
    return render(*args, **kwargs)

module.render = swallowing
sys.argv = ["luxel", "render", "s.yaml", "-o", "swallowed.png", "--width", "64", "--height", "48"]
cli.run()
"""


def test_a_stop_a_library_swallows_still_ends_the_run_without_a_file(folder):
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    proc = subprocess.run([sys.executable, "-c", SWALLOWING], cwd=folder, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 143, proc.stderr
    assert proc.stdout == "" and proc.stderr.strip() == "luxel: stopped by SIGTERM"
    assert not (folder / "swallowed.png").exists() and temporaries(folder) == []


# In this process: the handlers luxel's program installs, put back as they were after.
@pytest.fixture
def handlers():
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signal handlers are set in the main thread only")
    before = {n: signal.getsignal(n) for n in stopping.STOPPING}

    def fresh():
        stopping.uninstall()
        stopping.install()

    stopping.install()
    yield fresh
    stopping.uninstall()
    assert {n: signal.getsignal(n) for n in stopping.STOPPING} == before


def test_a_swallowed_stop_is_raised_again_before_a_file_is_renamed_into_place(handlers, tmp_path):
    try:
        signal.raise_signal(signal.SIGTERM)
    except BaseException:
        pass
    with pytest.raises(stopping.Terminated):
        image.save_image(np.zeros((4, 4, 3), np.uint8), tmp_path / "a.png")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("signum, stop", [(signal.SIGTERM, stopping.Terminated),
                                          (signal.SIGINT, KeyboardInterrupt)])
def test_a_stop_just_after_the_temporary_is_made_leaves_no_file(handlers, tmp_path,
                                                                 monkeypatch, signum, stop):
    """The window a CI run hit: the signal came after mkstemp had made the file and before
    its name was known to the clean-up, and the temporary stayed behind (exit 143)."""
    real = atomic.tempfile.mkstemp

    def mkstemp_then_signal(*args, **kwargs):
        made = real(*args, **kwargs)
        signal.raise_signal(signum)
        return made

    monkeypatch.setattr(atomic.tempfile, "mkstemp", mkstemp_then_signal)
    with pytest.raises(stop):
        image.save_image(np.zeros((4, 4, 3), np.uint8), tmp_path / "a.png")
    assert list(tmp_path.iterdir()) == []


def test_held_delivers_a_stop_as_it_ends_and_a_second_one_at_once(handlers):
    ran = []
    with pytest.raises(stopping.Terminated):
        with stopping.held():
            with stopping.held():          # re-entrant: the outermost end delivers
                signal.raise_signal(signal.SIGTERM)
                ran.append("inner")
            ran.append("outer")
    assert ran == ["inner", "outer"]
    handlers()
    with pytest.raises(KeyboardInterrupt):
        with stopping.held():
            signal.raise_signal(signal.SIGINT)
            ran.append("after one")
            signal.raise_signal(signal.SIGINT)  # asked twice: now
            ran.append("after two")
    assert ran[2:] == ["after one"]


def test_a_stop_while_numba_compiles_waits_for_the_kernel(handlers):
    """The signal comes while Numba types the kernel (under its compiler lock): without the
    hold it would be raised inside Numba's typing (and come out as a TypingError, the
    kernel half made); with it the kernel is compiled whole, then the stop is raised."""
    from numba import njit
    from numba.extending import overload

    def poke():
        pass

    sent = []

    @overload(poke)
    def _poke():
        if not sent:
            sent.append(True)
            signal.raise_signal(signal.SIGTERM)
        return lambda: None

    @njit
    def kernel(x):
        poke()
        return x + 1

    with pytest.raises(stopping.Terminated):
        kernel(1)
    assert sent and kernel.signatures          # compiled whole before the stop came out
    assert kernel(2) == 3
