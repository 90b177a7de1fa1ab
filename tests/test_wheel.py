"""The wheel: built from this checkout, installed into a fresh venv, it renders every
example from a folder with nothing beside it (the small models ship in luxel.data).

Marked `wheel` (pyproject's markers); CI runs it with the rest. It reuses the
installed dependencies (`--system-site-packages`, `--no-deps`), so nothing is downloaded.
"""

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))


def _run(args, **kwargs):
    result = subprocess.run(args, capture_output=True, text=True, timeout=900, **kwargs)
    assert result.returncode == 0, f"{args[:4]}: {result.stdout[-2000:]}{result.stderr[-2000:]}"
    return result


def _reads_large_data(path):
    """A file: that is not luxel:NAME (a large model in ../shared/data)."""
    data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    return [m["file"] for section in ("meshes", "textures")
            for m in (data.get(section) or {}).values()
            if isinstance(m, dict) and "file" in m and not str(m["file"]).startswith("luxel:")]


@pytest.mark.wheel
def test_the_wheel_renders_every_example_from_anywhere(tmp_path):
    try:
        import setuptools
        version = tuple(int(x) for x in setuptools.__version__.split(".")[:2])
    except ImportError:
        version = (0, 0)
    if version < (70, 1):
        pytest.skip("building the wheel offline needs setuptools >= 70.1 (the test extra)")
    # Build from a copy of what the wheel is made of, so the checkout gets no build/.
    src = tmp_path / "src"
    shutil.copytree(ROOT / "src", src / "src", ignore=shutil.ignore_patterns(
        "__pycache__", "*.egg-info", "*.nbi", "*.nbc", "*.pyc"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    _run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
          "-w", str(tmp_path / "dist"), str(src)])
    wheel, = (tmp_path / "dist").glob("luxel-*.whl")

    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip", str(venv)])
    python = venv / "bin" / "python"
    _run([sys.executable, "-m", "pip", "--python", str(python), "install", "-q", "--no-deps",
          "--no-index", str(wheel)])

    # The examples alone in a folder, with no ../shared beside it; luxel from the venv.
    work = tmp_path / "elsewhere" / "examples"
    work.mkdir(parents=True)
    names = []
    for path in EXAMPLES:
        if not _reads_large_data(path):
            shutil.copy(path, work / path.name)
            names.append(path.name)
    assert len(names) == len(EXAMPLES), "every example renders from shipped data"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    script = textwrap.dedent("""\
        import json, sys
        from pathlib import Path
        import luxel as lx
        from luxel.cli import pick_camera
        out = {"luxel": lx.__file__, "data": str(lx.data.path("teapot.obj")), "drawn": {}}
        for name in sys.argv[1:]:
            scene = lx.Scene.from_file(name)
            frame = lx.render(scene, pick_camera(scene, name)[1], 32, 24)
            out["drawn"][name] = float((frame.face_id >= 0).mean())
        print(json.dumps(out))
        """)
    result = _run([str(python), "-c", script, *names], cwd=work, env=env)
    facts = json.loads(result.stdout.strip().splitlines()[-1])
    assert facts["luxel"].startswith(str(venv)), facts["luxel"]      # the wheel, not the checkout
    assert facts["data"].startswith(str(venv)) and Path(facts["data"]).is_file()
    assert set(facts["drawn"]) == set(names)
    for name, drawn in facts["drawn"].items():
        assert drawn > 0.05, f"{name}: hardly anything drawn"

    # The installed command line, too: `luxel render` and `luxel info` on a shipped model.
    luxel = venv / "bin" / "luxel"
    _run([str(luxel), "render", "textured_cow.yaml", "--width", "32", "--height", "24",
          "-o", "cow.png"], cwd=work, env=env)
    assert (work / "cow.png").stat().st_size > 0
    info = _run([str(luxel), "info", "teapot.yaml"], cwd=work, env=env)
    assert "luxel:teapot.obj" in info.stdout
