"""Every scene file in examples/ loads, renders in each shading mode and ray traced, and
passes `luxel info`; docs/gallery.md is up to date with them.

The tests are parametrized over examples/*.yaml, so a new example is tested as soon as it
is added. The rule for data (README, "Data"): small meshes and textures ship in luxel.data
and examples name them `file: luxel:NAME`, so they render from a clone anywhere and from
an installed wheel; a large model is read from ../shared/data by a path relative to the
scene file, and an example that needs it is skipped, saying so, when it is absent.
"""

import importlib.util
import json
import re
import shlex
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

import luxel as lx
from helpers.data import DATA
from luxel import cli
from luxel.shading import illumination as il

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
W, H = 64, 48


def test_there_are_examples():
    names = {p.stem for p in EXAMPLES}
    assert {"shading_modes", "scene_graph", "bunny", "teapot", "transforms", "textured_cow",
            "texture_filters", "glass_sphere", "mirror_sphere", "bunny_shadows"} <= names


SHARED = DATA            # ../shared/data
BIG = 1_000_000          # bytes: a file this large is read from ../shared/data, not shipped


def _entries(path, section):
    """The `file:` values of a scene file's `section` (meshes or textures)."""
    data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    return [m["file"] for m in (data.get(section) or {}).values()
            if isinstance(m, dict) and "file" in m]


def _data_files(path, section="meshes"):
    """The files a scene file reads in `section` (meshes or textures): `luxel:NAME` from
    luxel.data, any other name resolved against the scene file's folder."""
    return [lx.data.resolve(name) or (path.parent / name).resolve()
            for name in _entries(path, section)]


def _mesh_files(path):
    return _data_files(path, "meshes")


def _needs_data(path):
    missing = [f for f in _mesh_files(path) + _data_files(path, "textures") if not f.exists()]
    if missing:
        pytest.skip(f"{path.name} reads {missing[0]}, which is not present "
                    f"(the large models are read from ../shared/data beside the repository)")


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


def test_example_ray_traces_a_real_picture(example):
    """A tiny ray-traced render of every example (SPEC §6): it sees what the rasterizer
    sees (the same camera, rays through the pixel centres), is lit, and is neither one
    colour nor blown out."""
    scene = _scene(example)
    camera = _camera(scene)
    frame = lx.render(scene, camera, 32, 24, renderer="raytrace", max_depth=2)
    pixels = frame.to_uint8()
    assert pixels.shape == (24, 32, 3)
    drawn = frame.face_id != -1                 # analytic spheres are -2
    assert drawn.mean() > 0.05, "the ray tracer hardly sees any object"
    raster = lx.render(scene, camera, 32, 24, cull_backfaces=False)
    assert (drawn == (raster.face_id >= 0)).mean() > 0.95, "it does not see what the rasterizer sees"
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 10, "nearly one colour"
    obj = pixels[drawn]
    assert np.percentile(obj.max(-1), 90) > 60, "the objects are barely lit"
    assert (obj.min(-1) >= 255).mean() < 0.1, "the picture is blown out to white"


def test_example_ray_traced_agrees_with_the_rasterizer_where_both_apply(example):
    """SPEC §6: with no secondary rays (max_depth 0), no shadows and spheres traced as
    their triangles, the ray tracer's picture is the rasterizer's Phong picture — on
    every untextured surface (textures differ: the ray tracer has no mipmaps)."""
    scene = _scene(example)
    camera = _camera(scene)
    traced = lx.render(scene, camera, 32, 24, renderer="raytrace", max_depth=0,
                       shadows=False, analytic=False)
    raster = lx.render(scene, camera, 32, 24, shading="phong")
    draw = scene.flatten()
    both = (traced.face_id >= 0) & (raster.face_id >= 0)
    untextured = np.zeros_like(both)
    untextured[both] = draw.materials[draw.face_material[traced.face_id[both]],
                                      il.MAT_TEXTURE] < 0
    if untextured.sum() < 20:
        pytest.skip(f"{example.name}: (almost) every visible surface is textured")
    diff = np.abs(traced.color - raster.color).max(-1)[untextured]
    assert (diff < 0.02).mean() > 0.95, f"median difference {np.median(diff):.3f}"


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
    """Small assets ship in luxel.data (`luxel:NAME`); only a large model is read from
    outside the repository (../shared/data), by a path relative to the scene file."""
    for section in ("meshes", "textures"):
        for name in _entries(path, section):
            if name.startswith(lx.data.SCHEME):
                assert lx.data.resolve(name).is_file(), name
                continue
            assert not Path(name).is_absolute(), "use a path relative to the scene file"
            f = (path.parent / name).resolve()
            assert ROOT not in f.parents, f"{path.name} reads {f} inside the repository"
            if f.exists():
                assert f.stat().st_size > BIG, \
                    f"{path.name} reads the small file {f}: ship it in luxel.data (luxel:NAME)"
    copies = [p for p in (ROOT / "examples").iterdir() if p.suffix.lower() in
              (".ply", ".obj", ".stl", ".off", ".gltf", ".glb", ".png", ".jpg")]
    assert copies == []


def test_the_shipped_data_is_small_and_each_file_has_its_origin():
    """luxel.data: a few MB in all; each asset is byte for byte the file its README names
    (sha256), and those of ../shared/data when it is there."""
    import hashlib

    folder = lx.data.FOLDER
    total = sum(p.stat().st_size for p in folder.iterdir() if p.is_file())
    assert total < 4_000_000
    readme = (folder / "README.md").read_text(encoding="utf-8")
    shared = (SHARED / "README.md").read_text(encoding="utf-8") if SHARED.is_dir() else ""
    names = lx.data.names()
    assert {"teapot.obj", "spot_triangulated.obj", "spot_texture.png", "bun_zipper_res2.ply",
            "chessboard_RGB.png", "astronaut.png"} <= set(names)
    for name in names + ["spot_README.txt", "bunny_README.stanford.txt"]:
        digest = hashlib.sha256((folder / name).read_bytes()).hexdigest()
        row = [line for line in readme.splitlines() if line.startswith(f"| `{name}` |")]
        assert len(row) == 1 and f"`{digest}`" in row[0], name
        if shared:
            assert f"`{digest}`" in shared, f"{name} is not byte for byte a file of ../shared/data"


def test_an_unknown_shipped_name_is_one_error_naming_what_there_is(tmp_path):
    with pytest.raises(lx.LuxelError, match=r"no file 'tepot.obj'.*did you mean 'teapot.obj'.*"
                       r"available: .*spot_texture.png"):
        lx.data.path("tepot.obj")
    with pytest.raises(lx.LuxelError, match="available"):
        lx.data.path("../errors.py")                       # a bare name only
    with pytest.raises(lx.LuxelError) as e:
        lx.data.path("x" * 100_000)
    assert len(str(e.value)) < 400
    scene = tmp_path / "s.yaml"
    scene.write_text("meshes:\n  t: {file: luxel:tepot.obj}\nnodes:\n  - {mesh: t}\n")
    with pytest.raises(lx.LuxelError) as e:
        lx.Scene.from_file(scene)
    assert str(e.value).startswith(f"{scene}:2:") and "meshes.t.file" in str(e.value)
    assert "did you mean 'teapot.obj'" in str(e.value) and "\n" not in str(e.value)


def test_shipped_names_survive_a_round_trip(tmp_path):
    scene = lx.Scene.from_file(ROOT / "examples" / "textured_cow.yaml")
    (tmp_path / "deep").mkdir()
    scene.to_file(tmp_path / "deep" / "cow.yaml")
    text = (tmp_path / "deep" / "cow.yaml").read_text()
    assert "file: luxel:spot_triangulated.obj" in text and "file: luxel:spot_texture.png" in text
    again = lx.Scene.from_file(tmp_path / "deep" / "cow.yaml")
    np.testing.assert_array_equal(again.flatten().positions, scene.flatten().positions)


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


def _materials(name):
    """{node name: its material} of examples/<name>.yaml."""
    scene = _scene(ROOT / "examples" / f"{name}.yaml")
    return {node.name: material for node, _, material in scene.nodes()}


def test_the_texture_examples_use_textures():
    cow = ROOT / "examples" / "textured_cow.yaml"
    _needs_data(cow)
    spot = _materials("textured_cow")["spot"]
    assert spot.texture is not None and spot.texture.source.get("file", "").endswith(
        "spot_texture.png")
    strips = _materials("texture_filters")
    filters = [strips[n].texture_filter for n in ("nearest", "bilinear", "trilinear")]
    assert filters == ["nearest", "bilinear", "trilinear"]
    assert len({id(strips[n].texture) for n in ("nearest", "bilinear", "trilinear")}) == 1
    assert all(strips[n].uv_scale.max() > 1 for n in ("nearest", "bilinear", "trilinear"))


def test_the_ray_tracing_examples_use_the_ray_tracers_materials():
    glass = _materials("glass_sphere")["glass_ball"]
    assert glass.transparency.min() >= 0.8 and glass.ior == 1.5 and glass.diffuse.max() < 0.05
    assert _materials("mirror_sphere")["mirror_ball"].reflectivity.min() >= 0.8
    path = ROOT / "examples" / "bunny_shadows.yaml"
    _needs_data(path)
    lights = _scene(path).lights
    assert len(lights) == 2 and not np.allclose(lights[0].intensity, lights[1].intensity)


def test_the_suns_light_gets_out_of_the_sun_when_ray_traced():
    """scene_graph's light is inside the sun's sphere: the sun is transparent, so the
    ray tracer's shadow rays leave it and the planets are lit (not all in its shadow)."""
    scene = _scene(ROOT / "examples" / "scene_graph.yaml")
    camera = _camera(scene)
    lit = lx.render(scene, camera, 64, 48, renderer="raytrace", max_depth=2)
    free = lx.render(scene, camera, 64, 48, renderer="raytrace", max_depth=2, shadows=False)
    drawn = free.face_id != -1
    assert lit.color[drawn].mean() > 0.9 * free.color[drawn].mean()


def test_the_glass_ball_is_see_through_only_when_ray_traced():
    scene = _scene(ROOT / "examples" / "glass_sphere.yaml")
    camera = _camera(scene)
    raster = lx.render(scene, camera, 64, 48)
    traced = lx.render(scene, camera, 64, 48, renderer="raytrace", max_depth=3)
    ball = traced.face_id == -2                 # the analytic sphere
    assert ball.mean() > 0.05
    assert traced.color[ball].mean() > 3 * raster.color[ball].mean()


def _gallery_script():
    spec = importlib.util.spec_from_file_location("gallery", ROOT / "scripts" / "gallery.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_gallery_commands_are_real_luxel_render_commands():
    """Each gallery entry's command lines are `luxel render` commands whose options are
    those of its panels (VARIANTS), at the panel size."""
    gallery = _gallery_script()
    render = cli.main.commands["render"]
    assert {"glass_sphere", "bunny_shadows"} <= {
        name for name, v in gallery.VARIANTS.items()
        if any(o.get("renderer") == "raytrace" for _, o in v)
        and any(o.get("renderer", "raster") == "raster" for _, o in v)}
    for path in EXAMPLES:
        lines = gallery.command(path).splitlines()
        variants = gallery.variants(path.stem)
        assert len(lines) == len(variants)
        width, height = gallery.panel_size(path.stem)
        outputs = set()
        for line, (_, options) in zip(lines, variants):
            args = shlex.split(line)
            assert args[:2] == ["luxel", "render"]
            ctx = render.make_context("render", args[2:])
            p = ctx.params
            assert p["scene"] == f"examples/{path.name}" and (p["width"], p["height"]) == (width, height)
            for key, value in options.items():
                assert p[key] == value, (line, key)
            for key in ("shading", "renderer", "samples", "max_depth", "fresnel", "shadows"):
                if key not in options:
                    assert p[key] == render.params[[q.name for q in render.params].index(key)].default
            outputs.add(p["output"])
        assert len(outputs) == len(lines), "each panel its own output file"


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
