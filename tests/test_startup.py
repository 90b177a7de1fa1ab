"""Start-up: the stale-kernel check (luxel._numba.jitcache), and what `luxel render` loads."""

import inspect
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from luxel import cli
from luxel._numba import jitcache as _jitcache
from luxel.image import image_format

SRC = Path(__file__).resolve().parents[1] / "src"


# ------------------------------------------------------------ the stale-kernel check

@pytest.fixture
def package(tmp_path, monkeypatch):
    """A stand-in package folder with two sources and two cache files, and a stamp."""
    root = tmp_path / "pkg"
    (root / "sub" / "__pycache__").mkdir(parents=True)
    (root / "__pycache__").mkdir()
    (root / "a.py").write_text("x = 1\n")
    (root / "sub" / "b.py").write_text("y = 2\n")
    monkeypatch.setattr(_jitcache, "PACKAGE", root)
    monkeypatch.setattr(_jitcache, "PACKAGE_PATH", str(root))
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setattr(_jitcache, "STAMP", root / "__pycache__" / "luxel-kernels.stamp")
    _jitcache.invalidate_stale_kernels()
    for cached in ("__pycache__/a.f-1.py311.nbi", "sub/__pycache__/b.g-1.py311.1.nbc"):
        (root / cached).write_bytes(b"kernel")
    return root


def cache_files(root):
    return sorted(p.name for p in root.rglob("*.nb[ic]"))


def test_unchanged_sources_keep_the_cache_without_reading_them(package, monkeypatch):
    def read_everything(*args):
        raise AssertionError("the sources were hashed although nothing changed")

    monkeypatch.setattr(_jitcache, "source_hash", read_everything)
    _jitcache.invalidate_stale_kernels()
    assert len(cache_files(package)) == 2


def test_an_edit_anywhere_deletes_every_cache_file(package):
    (package / "sub" / "b.py").write_text("y = 3\n")  # same size, other text
    _jitcache.invalidate_stale_kernels()
    assert cache_files(package) == []


def test_an_edit_that_keeps_the_mtime_is_found_by_the_size(package):
    st = os.stat(package / "a.py")
    (package / "a.py").write_text("x = 12345\n")
    os.utime(package / "a.py", ns=(st.st_atime_ns, st.st_mtime_ns))  # size still differs
    _jitcache.invalidate_stale_kernels()
    assert cache_files(package) == []


def test_new_and_removed_sources_count_as_edits(package):
    (package / "sub" / "c.py").write_text("")
    _jitcache.invalidate_stale_kernels()
    assert cache_files(package) == []
    (package / "__pycache__" / "a.f-1.py311.nbi").write_bytes(b"kernel")
    (package / "sub" / "c.py").unlink()
    _jitcache.invalidate_stale_kernels()
    assert cache_files(package) == []


def test_a_touch_without_an_edit_keeps_the_cache_and_refreshes_the_stamp(package, monkeypatch):
    st = os.stat(package / "a.py")
    os.utime(package / "a.py", ns=(st.st_atime_ns, st.st_mtime_ns + 5_000_000_000))
    _jitcache.invalidate_stale_kernels()
    assert len(cache_files(package)) == 2
    monkeypatch.setattr(_jitcache, "source_hash", lambda *a: pytest.fail("hashed again"))
    _jitcache.invalidate_stale_kernels()  # the new fingerprint is in the stamp now


def test_a_stamp_of_the_old_format_is_honoured(package):
    _jitcache.STAMP.write_text(_jitcache.source_hash())  # before: the content hash alone
    _jitcache.invalidate_stale_kernels()
    assert len(cache_files(package)) == 2
    assert _jitcache.STAMP.read_text().split()[1] == _jitcache.source_hash()


def test_a_missing_stamp_deletes_the_cache(package):
    _jitcache.STAMP.unlink()
    _jitcache.invalidate_stale_kernels()
    assert cache_files(package) == []
    assert _jitcache.STAMP.exists()


def test_numba_cache_dir_is_cleaned_too(package, tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    files = _jitcache.source_files()
    top, sub = _jitcache.numba_cache_folders(files)
    assert top.name.startswith("pkg_") and sub.name.startswith("sub_")
    _jitcache.invalidate_stale_kernels()  # a fresh NUMBA_CACHE_DIR: its stamp is written
    assert (top / _jitcache.STAMP.name).exists()
    sub.mkdir()
    (sub / "b.g-1.py311.nbi").write_bytes(b"kernel")
    _jitcache.invalidate_stale_kernels()
    assert len(cache_files(package)) == 2 and cache_files(sub) == ["b.g-1.py311.nbi"]
    (package / "a.py").write_text("x = 2\n")
    _jitcache.invalidate_stale_kernels()
    assert cache_files(package) == [] and cache_files(sub) == []


def test_the_numba_cache_dir_folders_are_numbas_own(tmp_path, monkeypatch):
    from numba.core import caching, config

    from luxel.shading import illumination

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(config, "CACHE_DIR", str(tmp_path))
    func = illumination.attenuation.py_func
    locator = caching.UserProvidedCacheLocator.from_function(func, inspect.getfile(func))
    folders = _jitcache.numba_cache_folders(_jitcache.source_files())
    assert Path(locator.get_cache_path()) in folders


def test_the_real_stamp_matches_the_installed_sources():
    files = _jitcache.source_files()
    assert "__init__.py" in files and "raster/pipeline.py" in files
    assert not any("__pycache__" in f for f in files)
    try:
        recorded = _jitcache.STAMP.read_text().split()
    except OSError:
        pytest.skip("read-only package: no stamp")
    assert recorded == [_jitcache.source_fingerprint(files), _jitcache.source_hash(files)]


# ------------------------------------------------------------ what the command loads

def test_numba_imports_its_numpy_support_without_scipy_and_keeps_its_own_probe():
    code = textwrap.dedent("""\
        import sys
        from luxel._numba import startup as _numba_init
        _numba_init.import_arraymath_without_scipy()
        from numba.np import arraymath, linalg
        print("scipy.linalg" in sys.modules, arraymath._HAVE_BLAS,
              arraymath.ensure_blas is linalg.ensure_blas, linalg.ensure_blas.__module__)
    """)
    env = dict(os.environ, PYTHONPATH=str(SRC))
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    # scipy is a test dependency, so BLAS counts as there, as Numba's own probe would say
    assert done.stdout.split() == ["False", "True", "True", "numba.np.linalg"]


def test_the_stand_in_probe_fails_without_scipy(monkeypatch):
    import importlib.util

    from luxel._numba import startup as _numba_init

    _numba_init._scipy_findable()
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None)
    with pytest.raises(ImportError):
        _numba_init._scipy_findable()


def test_image_format_loads_only_the_plugins_it_needs():
    assert image_format(".png") == "PNG"
    assert image_format(".JPG") == "JPEG"
    assert image_format(".tif") == "TIFF"   # a rarer one: every plugin is asked
    assert image_format(".nope") is None


@pytest.mark.parametrize("env, tty, maybe", [
    ({}, False, False), ({}, True, True), ({"FORCE_COLOR": "1"}, False, True),
    ({"TTY_COMPATIBLE": "1"}, False, True), ({"FORCE_COLOR": ""}, False, False),
])
def test_rich_is_asked_only_when_stderr_may_be_a_terminal(monkeypatch, env, tty, maybe):
    for name in ("FORCE_COLOR", "TTY_COMPATIBLE"):
        monkeypatch.delenv(name, raising=False)
    for name, value in env.items():
        monkeypatch.setenv(name, value)

    class Stream:
        def isatty(self):
            return tty

    monkeypatch.setattr(sys, "stderr", Stream())
    assert cli._maybe_terminal() is maybe
    if not maybe:
        assert cli._progress_console() is None


SCENE = textwrap.dedent("""\
    camera: {eye: [0, 0, 5], target: [0, 0, 0]}
    lights: [{type: point, position: [2, 3, 4]}]
    meshes: {ball: {primitive: sphere, slices: 8, stacks: 4}}
    nodes: [{mesh: ball}]
""")

PROBE = textwrap.dedent("""\
    import sys
    from luxel.cli import main
    try:
        main(sys.argv[1:])
    except SystemExit as exc:
        status = exc.code
    import gc
    print(status, gc.get_freeze_count() > 0, gc.get_threshold()[0], *sorted(
        m for m in ("rich", "trimesh", "scipy.linalg", "PIL.PdfImagePlugin",
                    "PIL.TiffImagePlugin")
        if m in sys.modules))
""")


def _luxel_process(*args, pythonpath=(SRC,)):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(map(str, pythonpath)))
    for name in ("FORCE_COLOR", "TTY_COMPATIBLE"):
        env.pop(name, None)
    return subprocess.run([sys.executable, "-c", PROBE, *map(str, args)], env=env,
                          capture_output=True, text=True, timeout=600)


def test_render_in_a_fresh_process_loads_no_more_than_it_needs(tmp_path):
    scene = tmp_path / "s.yaml"
    scene.write_text(SCENE)
    out = tmp_path / "s.png"
    done = _luxel_process("render", scene, "--width", 16, "--height", 12, "-o", out)
    assert done.returncode == 0, done.stderr
    # exit status 0; the collector frozen and tuned; no rich (stderr is a pipe), no
    # trimesh (no mesh file), no scipy.linalg (Numba's BLAS probe), none of Pillow's
    # rarer plugins
    assert done.stdout.splitlines()[-1].split() == ["0", "True", str(cli.GC_THRESHOLD0)]
    assert out.stat().st_size > 0


def test_a_mesh_file_without_a_working_trimesh_is_one_line(tmp_path):
    broken = tmp_path / "broken"
    (broken / "trimesh").mkdir(parents=True)
    (broken / "trimesh" / "__init__.py").write_text("raise ImportError('broken trimesh')\n")
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    scene = tmp_path / "s.yaml"
    scene.write_text(SCENE.replace("{primitive: sphere, slices: 8, stacks: 4}",
                                   "{file: m.obj}"))
    done = _luxel_process("render", scene, "-o", tmp_path / "s.png",
                          pythonpath=(broken, SRC))
    lines = done.stderr.splitlines()
    assert done.stdout.splitlines()[-1].split()[0] == "2"
    assert len(lines) == 1 and lines[0].startswith("luxel: error: ")
    assert "needs trimesh: pip install trimesh" in lines[0]


# ------------------------------------------------------------ how the program ends

@pytest.fixture
def ending(monkeypatch):
    """cli.run with os._exit and the atexit handlers recorded instead of done."""
    seen = []

    class Exited(Exception):
        pass

    def exit_now(status):
        seen.append(("exit", status))
        raise Exited

    monkeypatch.setattr(cli.os, "_exit", exit_now)
    monkeypatch.setattr(cli.atexit, "_run_exitfuncs", lambda: seen.append("atexit"))
    monkeypatch.setattr(cli, "_python_threads_running", lambda: False)

    def end(*args):
        monkeypatch.setattr(sys, "argv", ["luxel", *args])
        with pytest.raises(Exited):
            cli.run()
        return seen

    return end


def test_the_program_ends_with_mains_status_after_the_atexit_handlers(ending, capsys):
    assert ending("--version") == ["atexit", ("exit", 0)]
    assert capsys.readouterr().out == f"luxel {cli.__version__}\n"


def test_an_error_ends_the_program_with_status_2(ending, capsys):
    assert ending("render", "no-such-scene.yaml") == ["atexit", ("exit", 2)]
    assert capsys.readouterr().err.startswith("luxel: error: ")


def test_a_running_python_thread_gets_the_usual_shutdown(monkeypatch):
    monkeypatch.setattr(cli, "_python_threads_running", lambda: True)
    monkeypatch.setattr(cli.os, "_exit", lambda status: pytest.fail("os._exit"))
    monkeypatch.setattr(sys, "argv", ["luxel", "--version"])
    with pytest.raises(SystemExit) as exc:
        cli.run()
    assert exc.value.code == 0


def test_python_m_luxel_runs_atexit_handlers_and_flushes(tmp_path):
    # a handler registered before the program runs, and output still in the buffer
    code = ("import atexit, sys, runpy; atexit.register(lambda: print('handler ran')); "
            "sys.argv = ['luxel', '--version']; runpy.run_module('luxel', run_name='__main__')")
    env = dict(os.environ, PYTHONPATH=str(SRC))
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [f"luxel {cli.__version__}", "handler ran"]
