"""Every scene file in examples/ loads, renders in each shading mode and passes `luxel info`.

The tests are parametrized over examples/*.yaml, so a new example is tested as soon as it
is added. Examples whose meshes come from ../shared/data (the bunny, the teapot) are
skipped, saying so, when that folder is not there.
"""

import json
import re
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

import luxel as lx
from luxel import cli

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
W, H = 64, 48


def test_there_are_examples():
    names = {p.stem for p in EXAMPLES}
    assert {"shading_modes", "scene_graph", "bunny", "teapot", "transforms"} <= names


def _mesh_files(path):
    """The mesh files a scene file reads, resolved against its folder."""
    data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    meshes = data.get("meshes") or {}
    return [(path.parent / m["file"]).resolve() for m in meshes.values()
            if isinstance(m, dict) and "file" in m]


def _needs_data(path):
    missing = [f for f in _mesh_files(path) if not f.exists()]
    if missing:
        pytest.skip(f"{path.name} reads {missing[0]}, which is not present "
                    f"(the shared data folder ../shared/data is missing)")


@lru_cache(maxsize=None)
def _scene(path):
    return lx.Scene.from_file(path)


@pytest.fixture(params=EXAMPLES, ids=[p.stem for p in EXAMPLES])
def example(request):
    path = request.param
    _needs_data(path)
    return path


def _camera(scene):
    return cli.pick_camera(scene, "example")[1]


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_example_renders_a_real_picture(example, shading):
    scene = _scene(example)
    frame = lx.render(scene, _camera(scene), W, H, shading=shading)
    pixels = frame.to_uint8()
    assert pixels.shape == (H, W, 3)
    drawn = frame.face_id >= 0
    assert drawn.mean() > 0.05, "hardly any object pixels"
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 20, "nearly one colour"
    obj = pixels[drawn]
    assert np.percentile(obj.max(-1), 90) > 60, "the objects are barely lit"
    assert (obj.min(-1) >= 255).mean() < 0.1, "the picture is blown out to white"


def test_every_camera_of_an_example_sees_something(example):
    scene = _scene(example)
    for name, camera in scene.cameras.items() or [("auto", _camera(scene))]:
        frame = lx.render(scene, camera, 32, 24, shading="phong")
        assert (frame.face_id >= 0).mean() > 0.05, f"camera {name!r} sees (almost) nothing"


def test_luxel_info_works_on_the_example(example):
    runner = CliRunner()
    result = runner.invoke(cli.main, ["info", str(example)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert "a valid luxel scene" in result.output and "bounding box (world)" in result.output
    result = runner.invoke(cli.main, ["info", "--json", str(example)], catch_exceptions=False)
    info = json.loads(result.output)
    assert info["totals"]["triangles"] > 0 and info["lights"]
    assert all(n["material"] != "(unnamed)" for n in info["nodes"])


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_has_a_header_saying_what_it_teaches(path):
    lines = path.read_text(encoding="utf-8").splitlines()
    assert re.match(rf"# {re.escape(path.name)} — \S", lines[0]), lines[0]
    header = []
    for line in lines:
        if not line.startswith("#"):
            break
        header.append(line)
    text = "\n".join(header)
    assert len(header) >= 5 and "teaches" in text
    assert f"luxel render examples/{path.name}" in text       # how to render it


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_data_is_referenced_not_copied(path):
    for f in _mesh_files(path):
        assert ROOT not in f.parents, f"{path.name} reads {f} inside the repository"
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    for m in (data.get("meshes") or {}).values():
        if "file" in m:
            assert not Path(m["file"]).is_absolute(), "use a path relative to the scene file"
    copies = [p for p in (ROOT / "examples").iterdir() if p.suffix.lower() in
              (".ply", ".obj", ".stl", ".off", ".gltf", ".glb")]
    assert copies == []


def test_shading_modes_has_a_coarse_and_a_fine_sphere():
    scene = _scene(ROOT / "examples" / "shading_modes.yaml")
    counts = sorted(node.mesh.triangle_count for node, _, _ in scene.nodes())
    assert len(counts) == 2 and counts[1] >= 10 * counts[0]


def test_scene_graph_nests_transforms_and_inherits_materials():
    info = cli.describe_scene(_scene(ROOT / "examples" / "scene_graph.yaml"),
                              str(ROOT / "examples" / "scene_graph.yaml"))
    nested = [n for n in info["nodes"] if n["path"].count("/") >= 3]
    assert nested, "a node at least three levels deep"
    assert any(n["material_inherited"] for n in info["nodes"])
    assert any(not n["material_inherited"] and "/" in n["path"] for n in info["nodes"])


def test_gallery_is_up_to_date():
    """docs/gallery.md embeds each example's current text and shows its picture; after
    changing an example, run `python scripts/gallery.py`."""
    page = (ROOT / "docs" / "gallery.md").read_text(encoding="utf-8")
    assert "scripts/gallery.py" in page.split("\n## ")[0]
    for path in EXAMPLES:
        text = path.read_text(encoding="utf-8").rstrip("\n")
        assert f"```yaml\n{text}\n```" in page, \
            f"docs/gallery.md is stale for {path.name}: run python scripts/gallery.py"
        assert f"(images/gallery/{path.stem}.png)" in page
        assert (ROOT / "docs" / "images" / "gallery" / f"{path.stem}.png").is_file()
