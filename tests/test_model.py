"""Scene.load_model and `luxel render/info MODEL`: a mesh file as a scene with its own
materials (OBJ's MTL with Kd, Ks, Ns, map_Kd; glTF's base colour factor and texture),
a key and a fill light and the automatic camera. The files are written here: an OBJ with
its MTL and PNG by hand, a glTF/GLB by trimesh's exporter (an independent writer)."""

import json

import numpy as np
import pytest
import trimesh
from click.testing import CliRunner
from PIL import Image

import luxel as lx
from luxel import cli
from luxel.scene.model import KEY_AND_FILL
from luxel.shading import illumination as il

QUAD = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"


def _obj_with_mtl(tmp_path):
    """Two materials: 'painted' (Kd, Ks, Ns, map_Kd: a 16x16 image, its top half red) on a
    quad facing +z, and 'plain' (Kd only) on a triangle behind it."""
    paint = np.zeros((16, 16, 3), np.uint8)
    paint[:8, :, 0] = paint[8:, :, 2] = 255                   # the top half red, then blue
    Image.fromarray(paint).save(tmp_path / "paint.png")
    (tmp_path / "model.mtl").write_text(
        "newmtl painted\nKd 0.9 0.8 0.7\nKs 0.25 0.25 0.25\nNs 42\nmap_Kd paint.png\n\n"
        "newmtl plain\nKd 0.1 0.6 0.2\n")
    (tmp_path / "model.obj").write_text(
        "mtllib model.mtl\n" + QUAD + "v 0 0 -3\nv 1 0 -3\nv 0 1 -3\n"
        "usemtl painted\nf 1/1 2/2 3/3 4/4\nusemtl plain\nf 5 6 7\n")
    return tmp_path / "model.obj"


def _materials(scene):
    return {node.name: material for node, _, material in scene.nodes() if node.mesh is not None}


def test_obj_mtl_becomes_luxel_materials_and_texture(tmp_path):
    path = _obj_with_mtl(tmp_path)
    scene = lx.Scene.load_model(path)
    meshes = {node.name: node.mesh for node, _, _ in scene.nodes() if node.mesh is not None}
    assert sum(m.triangle_count for m in meshes.values()) == 3
    mats = list(_materials(scene).values())
    painted = next(m for m in mats if m.texture is not None)
    plain = next(m for m in mats if m.texture is None)
    np.testing.assert_allclose(painted.diffuse, [0.9, 0.8, 0.7])        # Kd, exactly
    np.testing.assert_allclose(painted.ambient, painted.diffuse)
    np.testing.assert_allclose(painted.specular, [0.25, 0.25, 0.25])     # Ks
    assert painted.shininess == 42                                       # Ns
    assert painted.texture.source == {"file": str(tmp_path / "paint.png")}    # map_Kd
    np.testing.assert_allclose(plain.diffuse, [0.1, 0.6, 0.2])
    np.testing.assert_allclose(plain.specular, 0)                        # no Ks: the default
    # The textured quad keeps its UVs, and the lights are the key-and-fill pair.
    quad = next(m for m in meshes.values() if m.triangle_count == 2)
    assert quad.uvs is not None and sorted(map(tuple, quad.uvs.tolist())) == \
        [(0, 0), (0, 1), (1, 0), (1, 1)]
    assert len(scene.lights) == 2 and not scene.cameras
    for light, (direction, intensity) in zip(scene.lights, KEY_AND_FILL):
        np.testing.assert_allclose(light.direction, np.array(direction) / np.linalg.norm(direction))
    # Mesh.load stays as it was: one Mesh, no materials.
    mesh = lx.Mesh.load(path)
    assert mesh.triangle_count == 3 and isinstance(mesh, lx.Mesh)


def test_the_obj_renders_with_its_texture_through_the_cli(tmp_path):
    """`luxel render model.obj`: the automatic camera sees the quad; its top half is red
    (the texture's top row), its bottom half blue, both times Kd."""
    path = _obj_with_mtl(tmp_path)
    out = tmp_path / "out.png"
    result = CliRunner().invoke(cli.main, ["render", str(path), "-o", str(out), "--width", "48",
                                           "--height", "48"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert "camera 'auto'" in result.output
    image = np.asarray(Image.open(out)).astype(float)
    scene = lx.Scene.load_model(path)
    frame = lx.render(scene, cli.auto_camera(scene), 48, 48)
    np.testing.assert_array_equal(frame.to_uint8(), image.astype(np.uint8))
    draw = scene.flatten()                  # the textured quad's pixels (not the triangle's)
    quad = np.zeros(frame.face_id.shape, bool)
    hit = frame.face_id >= 0
    quad[hit] = draw.materials[draw.face_material[frame.face_id[hit]], il.MAT_TEXTURE] >= 0
    rows = np.nonzero(quad.any(axis=1))[0]
    top, bottom = image[rows[0] + 2], image[rows[-1] - 2]
    top, bottom = top[quad[rows[0] + 2]], bottom[quad[rows[-1] - 2]]
    assert top[:, 0].mean() > 1.5 * top[:, 2].mean() + 20          # red on top
    assert bottom[:, 2].mean() > 1.5 * bottom[:, 0].mean() + 20    # blue below


def _gltf(tmp_path, suffix):
    """A unit box exported by trimesh with a PBR material: base colour factor (green-ish)
    and a 2x2 base colour texture."""
    box = trimesh.creation.box(extents=(1, 1, 1))
    uv = np.column_stack([box.vertices[:, 0] + 0.5, box.vertices[:, 1] + 0.5])
    texture = Image.fromarray(np.full((2, 2, 3), (255, 200, 40), np.uint8))
    material = trimesh.visual.material.PBRMaterial(
        name="green", baseColorFactor=[0.2, 0.8, 0.4, 1.0], baseColorTexture=texture)
    box.visual = trimesh.visual.TextureVisuals(uv=uv, material=material)
    path = tmp_path / f"box{suffix}"
    trimesh.Scene(box).export(path)
    return path


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_gltf_base_colour_and_texture(tmp_path, suffix):
    path = _gltf(tmp_path, suffix)
    scene = lx.Scene.load_model(path)
    (material,) = {id(m): m for m in _materials(scene).values()}.values()
    np.testing.assert_allclose(material.diffuse, [0.2, 0.8, 0.4], atol=0.5 / 255)
    assert material.texture is not None and (material.texture.width, material.texture.height) == (2, 2)
    texel = np.asarray(material.texture.levels[0])[0, 0, :3]
    np.testing.assert_allclose(texel, np.array([255, 200, 40]) / 255, atol=1e-6)
    assert sum(node.mesh.triangle_count for node, _, _ in scene.nodes() if node.mesh) == 12


def test_luxel_info_and_render_take_a_mesh_file(tmp_path):
    path = _gltf(tmp_path, ".glb")
    runner = CliRunner()
    result = runner.invoke(cli.main, ["info", "--json", str(path)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    info = json.loads(result.output)
    assert info["totals"]["triangles"] == 12 and len(info["lights"]) == 2
    assert info["auto_camera"] is not None
    text = runner.invoke(cli.main, ["info", str(path)], catch_exceptions=False).output
    assert "a valid luxel scene" in text
    for name in ("model.stl", "model.ply", "model.off"):           # no materials: the default
        trimesh.creation.icosphere(subdivisions=1).export(tmp_path / name)
        result = runner.invoke(cli.main, ["info", str(tmp_path / name)], catch_exceptions=False)
        assert result.exit_code == 0 and "80" in result.output, (name, result.output)
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n")
    result = runner.invoke(cli.main, ["render", str(bad), "-o", str(tmp_path / "x.png")])
    assert result.exit_code == 2
    assert result.output.strip().splitlines()[-1] == \
        f"luxel: error: {bad}:4: face 'f 0 1 2' has index 0 (OBJ indices start at 1)"


def test_a_latin1_material_name_finds_its_material(tmp_path):
    """An older exporter's OBJ and MTL in Latin-1 (a material named 'béton'): the name
    in the OBJ and in the MTL decode alike, so the part gets its Kd."""
    path = tmp_path / "old.obj"
    path.write_bytes("# export\xe9 par Caf\xe9 3D\nmtllib old.mtl\nusemtl b\xe9ton\n"
                     "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".encode("latin-1"))
    (tmp_path / "old.mtl").write_bytes("newmtl b\xe9ton\nKd 0.25 0.5 0.75\n".encode("latin-1"))
    (material,) = _materials(lx.Scene.load_model(path)).values()
    np.testing.assert_allclose(material.diffuse, [0.25, 0.5, 0.75])
