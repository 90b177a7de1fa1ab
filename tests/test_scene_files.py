"""Scene files (luxel.scene.files): YAML/JSON in, the same Scene out, one-line located errors."""

import math
import os
import stat
import textwrap

import numpy as np
import pytest
from PIL import Image

import luxel as lx
from luxel import transforms as T

from pathlib import Path

# A small model that ships with luxel (luxel.data), so these run from a clone anywhere.
BUNNY = str(lx.data.path("bun_zipper_res4.ply"))


def write(tmp_path, text, name="scene.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def load(tmp_path, text, name="scene.yaml"):
    return lx.Scene.from_file(write(tmp_path, text, name))


def error(tmp_path, text, name="scene.yaml"):
    """The LuxelError message of loading `text`; checks it is a single line."""
    path = write(tmp_path, text, name)
    with pytest.raises(lx.LuxelError) as info:
        lx.Scene.from_file(path)
    message = str(info.value)
    assert "\n" not in message
    return message.removeprefix(f"{path}:")


def world(scene):
    """{node name: world matrix} for the named nodes."""
    return {n.name: M for n, M, _ in scene.root.walk() if n.name is not None}


def point(M, p):
    return T.apply(M, np.asarray(p, float))


# ----------------------------------------------------------------- building

FULL = """\
    cameras:
      main: {eye: [0, 2, 8], target: [0, 0, 0], fovy_degrees: 60, near: 0.5, far: 50}
      top: {type: orthographic, eye: [0, 10, 0], target: [0, 0, 0], up: [0, 0, -1], height: 6}
    ambient: 0.1
    background: [0.1, 0.2, 0.3]
    lights:
      - {type: point, position: [4, 5, 6], intensity: [1, 0.5, 0.25], d0: 2}
      - {type: point, position: [0, 3, 0], attenuation: [1, 0.1, 0.01]}
      - {type: directional, direction: [0, -2, 0], intensity: 0.5}
      - {type: spot, position: [0, 4, 0], direction: [0, -1, 0], cutoff_degrees: 25, exponent: 8}
    materials:
      red: {diffuse: [0.8, 0.1, 0.1], specular: 1, shininess: 64}
      white: {ambient: 0.05, diffuse: 0.9, emission: [0.1, 0, 0]}
    meshes:
      ball: {primitive: sphere, radius: 0.5, slices: 12, stacks: 6}
      floor: {primitive: plane, width: 20, depth: 20}
      tri: {positions: [[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces: [[0, 1, 2]]}
    nodes:
      - {name: floor, mesh: floor, material: white, transforms: [translate: [0, -1, 0]]}
      - name: group
        material: red
        transforms:
          - rotate: {axis: y, degrees: 90}
          - translate: [0, 0, -3]
        children:
          - name: left
            mesh: ball
            transforms: [translate: [-2, 0, 0]]
          - name: right
            mesh: ball
            material: white
            transforms:
              - scale: 2
              - rotate: {axis: [0, 0, 1], degrees: 30, about: [1, 0, 0]}
              - translate: [2, 0, 0]
          - {name: plain, mesh: tri, transforms: [matrix: [[1, 0, 0, 5], [0, 1, 0, 6], [0, 0, 1, 7], [0, 0, 0, 1]]]}
"""


def test_full_file_builds_the_scene(tmp_path):
    s = load(tmp_path, FULL)
    assert list(s.cameras) == ["main", "top"]
    main, top = s.cameras["main"], s.cameras["top"]
    assert type(main) is lx.Camera and type(top) is lx.OrthographicCamera
    assert main.fovy == math.radians(60) and (main.near, main.far) == (0.5, 50.0)
    np.testing.assert_array_equal(main.view_matrix(), T.look_at((0, 2, 8), (0, 0, 0), (0, 1, 0)))
    np.testing.assert_array_equal(top.up, [0, 0, -1])
    assert top.height == 6.0
    np.testing.assert_array_equal(s.ambient, [0.1, 0.1, 0.1])
    np.testing.assert_array_equal(s.background, [0.1, 0.2, 0.3])

    expected = [lx.PointLight((4, 5, 6), (1, 0.5, 0.25), d0=2),
                lx.PointLight((0, 3, 0), attenuation=(1, 0.1, 0.01)),
                lx.DirectionalLight((0, -2, 0), 0.5),
                lx.SpotLight((0, 4, 0), (0, -1, 0), cutoff=math.radians(25), exponent=8)]
    assert [type(x) for x in s.lights] == [type(x) for x in expected]
    for got, want in zip(s.lights, expected):
        np.testing.assert_array_equal(got.pack(), want.pack())

    nodes = {n.name: (n, m) for n, _, m in s.root.walk()}
    red = lx.Material(diffuse=(0.8, 0.1, 0.1), specular=1, shininess=64)
    white = lx.Material(ambient=0.05, diffuse=0.9, emission=(0.1, 0, 0))
    assert nodes["floor"][1] == white and nodes["group"][1] == red
    assert nodes["left"][1] == red                       # inherited from the group
    assert nodes["right"][1] == white
    assert nodes["left"][0].mesh is nodes["right"][0].mesh   # one mesh, shared
    assert nodes["floor"][0].material is nodes["right"][0].material
    ball = nodes["left"][0].mesh
    assert ball.name == "ball"
    np.testing.assert_array_equal(ball.positions, lx.primitives.sphere(0.5, 12, 6).positions)
    np.testing.assert_array_equal(nodes["plain"][0].mesh.faces, [[0, 1, 2]])

    W = world(s)
    G = T.translate(0, 0, -3) @ T.rotate(math.radians(90), (0, 1, 0))
    np.testing.assert_array_equal(W["floor"], T.translate(0, -1, 0))
    np.testing.assert_array_equal(W["group"], G)
    np.testing.assert_array_equal(W["left"], G @ T.translate(-2, 0, 0))
    right = (T.translate(2, 0, 0) @ T.rotate(math.radians(30), (0, 0, 1), about=(1, 0, 0))
             @ T.scale(2))
    np.testing.assert_array_equal(W["right"], G @ right)
    np.testing.assert_array_equal(W["plain"], G @ T.translate(5, 6, 7))   # matrix rows
    assert len(s.nodes()) == 4


def test_transform_order_is_the_order_of_application(tmp_path):
    s = load(tmp_path, """\
        nodes:
          - {name: st, transforms: [scale: 2, translate: [1, 0, 0]]}
          - {name: ts, transforms: [translate: [1, 0, 0], scale: 2]}
    """)
    W = world(s)
    np.testing.assert_array_equal(W["st"], T.translate(1, 0, 0) @ T.scale(2))
    np.testing.assert_array_equal(point(W["st"], (0, 0, 0)), (1, 0, 0))
    np.testing.assert_array_equal(point(W["st"], (1, 0, 0)), (3, 0, 0))
    np.testing.assert_array_equal(point(W["ts"], (0, 0, 0)), (2, 0, 0))
    np.testing.assert_array_equal(point(W["ts"], (1, 0, 0)), (4, 0, 0))


def test_scale_forms_and_rotate_about(tmp_path):
    s = load(tmp_path, """\
        nodes:
          - {name: a, transforms: [scale: [1, 2, 3]]}
          - {name: b, transforms: [scale: {factors: 2, about: [1, 1, 1]}]}
          - {name: c, transforms: [rotate: {axis: z, degrees: 90, about: [1, 0, 0]}]}
          - {name: d, transforms: [rotate: {axis: x, degrees: -45}]}
    """)
    W = world(s)
    np.testing.assert_array_equal(W["a"], T.scale(1, 2, 3))
    np.testing.assert_array_equal(W["b"], T.scale(2, about=(1, 1, 1)))
    np.testing.assert_array_equal(point(W["b"], (1, 1, 1)), (1, 1, 1))   # the fixed point
    np.testing.assert_allclose(point(W["c"], (2, 0, 0)), (1, 1, 0), atol=1e-15)
    np.testing.assert_array_equal(W["d"], T.rotate(math.radians(-45), (1, 0, 0)))


def test_nested_children_compose_parent_at_child(tmp_path):
    s = load(tmp_path, """\
        nodes:
          - name: sun
            transforms: [rotate: {axis: y, degrees: 30}]
            children:
              - name: earth
                transforms: [translate: [5, 0, 0]]
                children:
                  - {name: moon, transforms: [scale: 0.5, translate: [1, 0, 0]]}
    """)
    W = world(s)
    sun = T.rotate(math.radians(30), (0, 1, 0))
    earth = sun @ T.translate(5, 0, 0)
    np.testing.assert_array_equal(W["earth"], earth)
    np.testing.assert_array_equal(W["moon"], earth @ T.translate(1, 0, 0) @ T.scale(0.5))


def test_material_inheritance(tmp_path):
    s = load(tmp_path, """\
        materials:
          red: {diffuse: [1, 0, 0]}
          blue: {diffuse: [0, 0, 1], ambient: 0.1}
        meshes:
          m: {primitive: cube}
        nodes:
          - name: top
            mesh: m
            children:
              - {name: top_child, mesh: m}
          - name: red
            material: red
            children:
              - name: red_child
                mesh: m
                children:
                  - {name: blue, mesh: m, material: blue, children: [{name: blue_child, mesh: m}]}
    """)
    mats = {n.name: m for n, _, m in s.root.walk()}
    assert mats["top"] == lx.Material() and mats["top_child"] == lx.Material()
    assert mats["red_child"] is mats["red"]
    np.testing.assert_array_equal(mats["red"].ambient, [1, 0, 0])   # ambient defaults to diffuse
    assert mats["blue_child"] is mats["blue"]
    np.testing.assert_array_equal(mats["blue"].ambient, [0.1, 0.1, 0.1])
    assert s.flatten().materials.shape[0] == 3


def test_json_is_accepted(tmp_path):
    path = tmp_path / "scene.json"
    path.write_text('{\n\t"camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "fovy_degrees": 4.5E1},'
                    '\n\t"ambient": 1e-1,\n\t"meshes": {"b": {"primitive": "sphere"}},'
                    '\n\t"nodes": [{"name": "b", "mesh": "b", "transforms": [{"translate": [1, 2, 3]}]}]\n}\n')
    s = lx.Scene.from_file(path)
    assert s.cameras["default"].fovy == math.radians(45)
    np.testing.assert_array_equal(s.ambient, [0.1] * 3)
    np.testing.assert_array_equal(world(s)["b"], T.translate(1, 2, 3))


def test_cameras_single_several_and_none(tmp_path):
    s = load(tmp_path, "camera: {eye: [1, 2, 3], target: [0, 0, 0]}\n")
    assert list(s.cameras) == ["default"]
    cam = s.cameras["default"]
    default = lx.Camera(eye=(1, 2, 3))
    assert (cam.fovy, cam.near, cam.far) == (default.fovy, default.near, default.far)
    np.testing.assert_array_equal(cam.up, [0, 1, 0])

    s = load(tmp_path, """\
        cameras:
          side: {eye: [5, 0, 0], target: [0, 0, 0]}
          front: {type: perspective, eye: [0, 0, 5], target: [0, 0, 0]}
          ortho: {type: orthographic, eye: [0, 0, 5], target: [0, 0, 0], height: 3}
    """)
    assert list(s.cameras) == ["side", "front", "ortho"]
    assert next(iter(s.cameras.values())) is s.cameras["side"]        # the default
    assert s.cameras["ortho"].orthographic

    assert lx.Scene.from_file(write(tmp_path, "nodes: []\n")).cameras == {}
    assert lx.Scene().cameras == {}


def test_empty_sections_mean_none(tmp_path):
    s = load(tmp_path, "lights:\nmaterials:\nmeshes:\nnodes:\n")
    assert s.lights == [] and s.root.children == [] and s.cameras == {}


def test_yaml_anchors_and_merge_keys(tmp_path):
    s = load(tmp_path, """\
        materials:
          base: &base {diffuse: [0.5, 0.5, 0.5], specular: 1, shininess: 10}
          shiny: {<<: *base, shininess: 100}
        nodes:
          - {name: a, material: shiny}
    """)
    m = {n.name: m for n, _, m in s.root.walk()}["a"]
    assert m.shininess == 100 and m == lx.Material(diffuse=0.5, specular=1, shininess=100)


def test_file_mesh_relative_to_the_scene_file(tmp_path):
    folder = tmp_path / "scenes"
    folder.mkdir()
    rel = os.path.relpath(BUNNY, folder)
    s = load(folder, f"""\
        meshes:
          bunny: {{file: {rel}}}
        nodes:
          - {{name: b, mesh: bunny}}
    """)
    mesh = s.root.children[0].mesh
    ref = lx.Mesh.load(BUNNY)
    np.testing.assert_array_equal(mesh.positions, ref.positions)
    np.testing.assert_array_equal(mesh.faces, ref.faces)
    assert os.path.samefile(mesh.source["file"], BUNNY)

    # Written from elsewhere, the path is relative to the new file's folder.
    other = tmp_path / "out" / "deeper"
    other.mkdir(parents=True)
    s.to_file(other / "copy.yaml")
    assert f"file: {os.path.relpath(BUNNY, other)}" in (other / "copy.yaml").read_text()
    again = lx.Scene.from_file(other / "copy.yaml")
    np.testing.assert_array_equal(again.flatten().positions, s.flatten().positions)


def test_the_documented_example_loads(tmp_path):
    from luxel.scene import files
    example = textwrap.dedent(files.__doc__.split("::\n\n", 1)[1].split("\nTransform order")[0])
    example = example.replace("models/bunny.ply", os.path.relpath(BUNNY, tmp_path))
    (tmp_path / "img").mkdir()
    Image.fromarray(np.full((4, 4, 3), 200, np.uint8)).save(tmp_path / "img" / "wood.png")
    s = load(tmp_path, example)
    floor = s.root.children[0].material
    assert floor.texture.name == "board" and floor.texture.source["checker"]["squares"] == 8
    np.testing.assert_array_equal(floor.uv_scale, [4, 4])
    assert len(s.lights) == 4 and list(s.cameras) == ["default"]
    assert [n.name for n in s.root.children] == ["floor", "pair", "big", "big2"]
    big = T.translate(2, 0, 0) @ T.scale(1, 2, 1, about=(0, 1, 0)) @ T.scale(2)
    worlds = [M for n, M, _ in s.root.walk() if n.name == "big"]
    assert len(worlds) == 3                       # in `pair`, again at the top, under big2
    np.testing.assert_array_equal(worlds[0], T.rotate(math.radians(30), (0, 1, 0)) @ big)
    np.testing.assert_array_equal(worlds[1], big)
    np.testing.assert_array_equal(worlds[2], T.translate(0, 3, 0) @ big)


# ------------------------------------------------------------------ instances

def test_instance_shares_a_node_and_wrapping_places_it(tmp_path):
    s = load(tmp_path, """\
        meshes:
          ball: {primitive: sphere}
        nodes:
          - {name: earth, mesh: ball, transforms: [translate: [5, 0, 0]]}
          - {instance: earth}
          - {name: far, instance: earth, transforms: [translate: [0, 10, 0]]}
    """)
    top = s.root.children
    assert top[1] is top[0]                                  # the same node again
    assert top[2].name == "far" and top[2].children == [top[0]]
    worlds = [M for n, M, _ in s.root.walk() if n.name == "earth"]
    np.testing.assert_array_equal(worlds[0], T.translate(5, 0, 0))
    np.testing.assert_array_equal(worlds[2], T.translate(5, 10, 0))
    assert len(s.nodes()) == 3


# ----------------------------------------------------------------- errors

ERRORS = [
    # wrong type, deep inside
    ("""\
        meshes:
          m: {primitive: sphere}
        nodes:
          - mesh: m
            transforms:
              - rotate: {axis: y, degrees: ninety}
     """, "6:36: nodes[0].transforms[0].rotate.degrees: expected a number, got 'ninety'"),
    # unknown keys, with did-you-mean (at the key)
    ("materials:\n  red:\n    difuse: [1, 0, 0]\n",
     "3:5: materials.red.difuse: unknown key 'difuse'; did you mean 'diffuse'?"),
    ("nodse: []\n", "1:1: nodse: unknown key 'nodse'; did you mean 'nodes'?"),
    ("nodes:\n  - {name: x, colour: 1}\n",
     "2:15: nodes[0].colour: unknown key 'colour' (expected one of: name, mesh, material, "
     "instance, transforms, children)"),
    ("meshes:\n  a: {primitive: sphere, radus: 2}\n",
     "2:26: meshes.a.radus: unknown key 'radus'; did you mean 'radius'?"),
    ("meshes:\n  a: {primitve: sphere}\n",
     "2:7: meshes.a.primitve: unknown key 'primitve'; did you mean 'primitive'?"),
    ("nodes:\n  - transforms:\n      - rotat: {axis: x, degrees: 3}\n",
     "3:9: nodes[0].transforms[0].rotat: unknown transform 'rotat'; did you mean 'rotate'?"),
    # missing required keys (at the mapping that lacks them)
    ("lights:\n  - type: point\n    intensity: 1\n",
     "2:5: lights[0]: missing required key 'position'"),
    ("lights:\n  - {position: [0, 0, 0]}\n",
     "2:5: lights[0]: missing required key 'type' (point, directional, spot, area)"),
    ("camera:\n  eye: [0, 0, 5]\n", "2:3: camera: missing required key 'target'"),
    # unknown choices
    ("lights:\n  - {type: pont, position: [0, 0, 0]}\n",
     "2:12: lights[0].type: unknown light type 'pont'; did you mean 'point'?"),
    ("camera: {type: persp, eye: [0, 0, 1], target: [0, 0, 0]}\n",
     "1:16: camera.type: unknown camera type 'persp'; did you mean 'perspective'?"),
    ("meshes:\n  a: {primitive: sphear}\n",
     "2:18: meshes.a.primitive: unknown primitive 'sphear'; did you mean 'sphere'?"),
    # wrong shapes and values
    ("camera: {eye: [0, 0], target: [0, 0, 0]}\n", "1:15: camera.eye: expected 3 numbers, got 2"),
    ("camera: {eye: [0, 0, a], target: [0, 0, 0]}\n",
     "1:22: camera.eye[2]: expected a number, got 'a'"),
    ("camera: {eye: 5, target: [0, 0, 0]}\n",
     "1:15: camera.eye: expected a list of 3 numbers, got 5"),
    ("camera: {eye: [0, 0, 5], target: [0, 0, 0], fovy_degrees: 200}\n",
     "1:59: camera.fovy_degrees: must be < 180, got 200"),
    ("camera: {eye: [0, 0, 5], target: [0, 0, 0], near: 5, far: 1}\n",
     "1:59: camera.far: Camera: far (1.0) must be greater than near (5.0)"),
    ("camera: {eye: [0, 0, 0], target: [0, 0, 0]}\n",
     "1:15: camera.eye: look_at: eye and target must differ, both are (0, 0, 0)"),
    ("ambient: [0.1, -0.2, 0.3]\n", "1:16: ambient[1]: must be >= 0, got -0.2"),
    ("ambient: true\n", "1:10: ambient: expected a number or a list of 3 numbers, got true"),
    ("ambient: .inf\n", "1:10: ambient: expected a finite number, got inf"),
    ("meshes:\n  a: {primitive: sphere, slices: 3.5}\n",
     "2:34: meshes.a.slices: expected an integer, got 3.5"),
    ("meshes:\n  a: {primitive: sphere, radius: -2}\n",
     "2:34: meshes.a.radius: sphere: radius must be a finite number > 0, got -2.0"),
    ("meshes:\n  t: {positions: [[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces: [[0, 1, 3]]}\n",
     "2:61: meshes.t.faces[0]: Mesh: faces[0] refers to vertex 3, but there are only 3 vertices"),
    ("meshes:\n  a: {primitive: sphere, file: x.obj}\n",
     "2:26: meshes.a.file: a mesh has one of 'primitive', 'file' or 'positions', "
     "not both 'primitive' and 'file'"),
    ("nodes: {a: 1}\n", "1:8: nodes: expected a list, got a mapping"),
    ("nodes:\n  - ball\n", "2:5: nodes[0]: expected a mapping, got 'ball'"),
    ("nodes:\n  - transforms:\n      - {translate: [1, 2, 3], scale: 2}\n",
     "3:32: nodes[0].transforms[0].scale: one transform per list entry: this entry has both "
     "'translate' and 'scale'"),
    ("nodes:\n  - transforms:\n      - scale: [1, 0, 1]\n",
     "3:16: nodes[0].transforms[0].scale: scale factors must be non-zero, got [1.0, 0.0, 1.0]"),
    ("nodes:\n  - transforms:\n      - rotate: {axis: w, degrees: 3}\n",
     "3:24: nodes[0].transforms[0].rotate.axis: expected x, y, z or a list of 3 numbers, got 'w'"),
    ("nodes:\n  - transforms:\n      - matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n",
     "3:17: nodes[0].transforms[0].matrix: expected 4 rows of 4 numbers, got 3"),
    ("lights:\n  - {type: point, position: [0, 0, 0], d0: 1, attenuation: [1, 0, 0]}\n",
     "2:47: lights[0].attenuation: give d0 or attenuation, not both"),
    ("camera: {eye: [0, 0, 1], target: [0, 0, 0]}\ncameras: {}\n",
     "2:1: cameras: give 'camera' or 'cameras', not both"),
    # references
    ("meshes:\n  ball: {primitive: sphere}\nnodes:\n  - mesh: bal\n",
     "4:11: nodes[0].mesh: unknown mesh 'bal'; did you mean 'ball'?"),
    ("materials:\n  red: {}\nnodes:\n  - {name: a, children: [{material: rde}]}\n",
     "4:37: nodes[0].children[0].material: unknown material 'rde'; did you mean 'red'?"),
    ("nodes:\n  - material: red\n",
     "2:15: nodes[0].material: unknown material 'red' (no materials are defined)"),
    ("meshes:\n  bunny: {file: models/bunny.ply}\n",
     "2:17: meshes.bunny.file: no such file 'models/bunny.ply'"),
    ("nodes:\n  - {name: sun}\n  - {instance: snu}\n",
     "3:16: nodes[1].instance: unknown node 'snu'; did you mean 'sun'?"),
    ("nodes:\n  - {name: sun}\n  - {name: sun}\n  - {instance: sun}\n",
     "4:16: nodes[2].instance: node name 'sun' is ambiguous: 2 nodes have it (lines 2, 3)"),
    # cycles (only instances can make them)
    ("nodes:\n  - name: a\n    children:\n      - name: b\n        children:\n"
     "          - instance: a\n",
     "6:23: nodes[0].children[0].children[0].instance: cycle: node 'a' would contain itself "
     "(a -> b -> a)"),
    ("nodes:\n  - {name: a, instance: a}\n",
     "2:25: nodes[0].instance: cycle: node 'a' would contain itself (a -> a)"),
    # the YAML itself
    ("nodes: []\n---\nlights: []\n",
     "2:1: (document): not valid YAML: found another document (expected a single document "
     "in the stream, at line 1, column 1)"),
    ("- 1\n- 2\n", "1:1: (document): expected a mapping at the top level (camera, lights, "
     "materials, meshes, nodes), got a list of 2"),
    ("just text\n", "1:1: (document): expected a mapping at the top level (camera, lights, "
     "materials, meshes, nodes), got 'just text'"),
    ("", "1:1: (document): the file is empty (expected a mapping with keys such as camera, "
     "lights, materials, meshes, nodes)"),
    ("# only a comment\n", "1:1: (document): the file is empty (expected a mapping with keys "
     "such as camera, lights, materials, meshes, nodes)"),
    ("materials:\n  red: {}\n  red: {}\n",
     "3:3: materials.red: duplicate key 'red' (first given at line 2)"),
    ("materials:\n  1: {}\n", "2:3: materials: mapping keys must be names, got 1 "
     "(quote it to make it a name)"),
    ("a: &x [*x]\n", "1:4: a[0]: recursive YAML alias (an anchor used inside itself)"),
    ("nodes: []\n# \x01\n",
     "2:3: (document): not valid YAML: the control character U+0001 is not allowed"),
    # safe loading: no tag builds a Python object
    ("materials: !!python/object:os.system {}\n",
     "1:12: materials: unsupported YAML tag '!!python/object:os.system'"),
    ("ambient: !!python/name:os.system\n",
     "1:10: ambient: unsupported YAML tag '!!python/name:os.system'"),
]


@pytest.mark.parametrize("text, expected", ERRORS, ids=[e[1].split(": ")[1][:40] for e in ERRORS])
def test_errors_are_located(tmp_path, text, expected):
    assert error(tmp_path, text) == expected


@pytest.mark.parametrize("text, where, context", [
    ("nodes:\n  - mesh: a\n   material: b\n", "3:4",
     "(while parsing a block collection, at line 2, column 3)"),
    # issue 19: an unclosed bracket is reported where it opens, not where YAML noticed
    ("a: [1, 2\nb: 3\n", "1:4", "is never closed (did not find expected ',' or ']' at line 2, "
                                "column 2)"),
    ("nodes:\n\t- a\n", "2:1", ""),
])
def test_yaml_syntax_errors(tmp_path, text, where, context):
    # The middle of the message is PyYAML's (libyaml's or the pure-Python parser's).
    message = error(tmp_path, text)
    assert message.startswith(f"{where}: (document): not valid YAML: ")
    assert message.endswith(context)


def test_first_error_in_document_order(tmp_path):
    text = "lights:\n  - {type: point, position: [0, 0, x]}\nmaterials:\n  red: {difuse: 1}\n"
    assert error(tmp_path, text).startswith("2:36: lights[0].position[2]: expected a number")


def test_json_errors_are_located_too(tmp_path):
    text = '{\n  "nodes": [\n    {"name": "x", "foo": 1}\n  ]\n}\n'
    assert error(tmp_path, text, "scene.json").startswith("3:19: nodes[0].foo: unknown key 'foo'")


def test_alias_bombs_are_refused(tmp_path):
    lines = ['a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for prev, name in zip("abcdefgh", "bcdefghi"):
        lines.append(f"{name}: &{name} [" + ", ".join([f"*{prev}"] * 9) + "]")
    message = error(tmp_path, "\n".join(lines) + "\n")
    assert message == "8:4: h: the document expands to more than 20,000,000 values (through aliases)"


def test_path_must_be_a_path():
    with pytest.raises(lx.LuxelError, match="path must be a str or os.PathLike, got int"):
        lx.Scene.from_file(3)


def test_not_utf8(tmp_path):
    path = tmp_path / "bytes.yaml"
    path.write_bytes(b"nodes:\n  - name: caf\xe9\n")
    with pytest.raises(lx.LuxelError) as info:
        lx.Scene.from_file(path)
    assert str(info.value) == f"{path}:2:14: (document): not UTF-8 text (byte 0xe9)"


def test_missing_and_unreadable_scene_files(tmp_path):
    with pytest.raises(lx.LuxelError) as info:
        lx.Scene.from_file(tmp_path / "nope.yaml")
    assert str(info.value) == f"{tmp_path / 'nope.yaml'}: no such scene file"
    with pytest.raises(lx.LuxelError) as info:
        lx.Scene.from_file(tmp_path)
    assert str(info.value) == f"{tmp_path}: is a directory, not a scene file"


def test_a_bad_mesh_file_is_located(tmp_path):
    (tmp_path / "broken.obj").write_text("this is not an obj\n")
    message = error(tmp_path, "meshes:\n  m: {file: broken.obj}\n")
    assert message.startswith("2:13: meshes.m.file: cannot load 'broken.obj': ")


# ------------------------------------------------------------------ round trip

def assert_same_scene(a, b):
    fa, fb = a.flatten(), b.flatten()
    for field in ("positions", "normals", "uvs", "faces", "face_material", "materials",
                  "lights", "ambient"):
        np.testing.assert_array_equal(getattr(fa, field), getattr(fb, field), err_msg=field)
    np.testing.assert_array_equal(a.background, b.background)
    assert [type(x) for x in a.lights] == [type(x) for x in b.lights]
    for x, y in zip(a.lights, b.lights):
        np.testing.assert_array_equal(x.pack(), y.pack())
    assert list(a.cameras) == list(b.cameras)
    for name in a.cameras:
        ca, cb = a.cameras[name], b.cameras[name]
        assert type(ca) is type(cb)
        np.testing.assert_array_equal(ca.view_matrix(), cb.view_matrix())
        np.testing.assert_array_equal(ca.projection_matrix(1.5), cb.projection_matrix(1.5))
    walk_a, walk_b = list(a.root.walk()), list(b.root.walk())
    assert [n.name for n, _, _ in walk_a] == [n.name for n, _, _ in walk_b]
    for (na, Ma, ma), (nb, Mb, mb) in zip(walk_a, walk_b):
        np.testing.assert_array_equal(Ma, Mb)
        assert ma == mb
        assert (na.mesh is None) == (nb.mesh is None)


@pytest.mark.parametrize("name", ["copy.yaml", "copy.json"])
def test_round_trip_load_save_load(tmp_path, name):
    a = load(tmp_path, FULL)
    a.to_file(tmp_path / name)
    b = lx.Scene.from_file(tmp_path / name)
    assert_same_scene(a, b)
    b.to_file(tmp_path / ("again" + name))
    assert (tmp_path / name).read_text() == (tmp_path / ("again" + name)).read_text()


def test_round_trip_of_a_scene_built_in_python(tmp_path):
    rng = np.random.default_rng(7)
    s = lx.Scene(ambient=(0.3, 0.2, 0.1), background=0.5)
    s.cameras["persp"] = lx.Camera(eye=(1, 2, 3), target=(0, 0.5, 0), fovy=0.8, near=0.2, far=30)
    s.cameras["ortho"] = lx.OrthographicCamera(eye=(0, 5, 0), up=(0, 0, 1), height=4)
    for _ in range(5):
        s.add_light(lx.DirectionalLight(direction=rng.normal(size=3), intensity=rng.random(3)))
        s.add_light(lx.SpotLight(rng.normal(size=3), rng.normal(size=3), cutoff=0.3, exponent=2,
                                 attenuation=(1, 0.2, 0.03)))
    shared = lx.Material(diffuse=(0.2, 0.4, 0.6), specular=0.5, shininess=12)
    arrays = lx.Mesh(rng.normal(size=(40, 3)), rng.integers(0, 40, size=(30, 3)),
                     rng.normal(size=(40, 3)), rng.random((40, 2)), name="blob")
    assert arrays.source is None
    a = s.add(arrays, shared, T.rotate(0.3, (1, 2, 3)) @ T.scale(1, -2, 3), name="a")
    b = a.add(lx.primitives.torus(2, 0.5, 10, 6), shared, T.translate(0.1, 0.2, 0.3), name="b")
    affine = np.eye(4)
    affine[:3] = rng.normal(size=(3, 4))
    a.add(lx.primitives.cone(caps=False), None, affine, name=None)
    s.add(arrays, lx.Material(), name="a2")          # the same mesh again; a new material
    s.root.children.append(b)                          # a shared node (a DAG)
    path = tmp_path / "built.yaml"
    s.to_file(path)
    text = path.read_text()
    assert text.count("material_") == 2 + 3           # two materials, three references
    assert "- instance: b" in text
    t = lx.Scene.from_file(path)
    assert_same_scene(s, t)
    assert t.root.children[-1] is t.root.children[0].children[0]
    nodes = t.nodes()
    assert nodes[0][0].mesh is nodes[3][0].mesh       # one mesh written once, shared again
    assert nodes[0][0].material is nodes[1][0].material


def test_a_mesh_whose_source_does_not_fit_is_written_inline(tmp_path):
    s = lx.Scene()
    good = lx.primitives.cube(3)
    odd = lx.primitives.cube(1)
    odd.source = {"primitive": "cube", "size": 1.0, "bevel": 0.1}   # not cube's parameters
    s.add(good, name="good")
    s.add(odd, name="odd")
    s.to_file(tmp_path / "m.yaml")
    t = lx.Scene.from_file(tmp_path / "m.yaml")
    assert t.root.children[0].mesh.source == {"primitive": "cube", "size": 3.0}
    assert t.root.children[1].mesh.source is None
    assert_same_scene(s, t)


def test_to_file_is_atomic_and_has_the_usual_mode(tmp_path):
    s = load(tmp_path, FULL)
    out = tmp_path / "out.yaml"
    s.to_file(out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.yaml", "scene.yaml"]
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~umask
    with pytest.raises(lx.LuxelError, match="does not exist"):
        s.to_file(tmp_path / "no" / "such" / "out.yaml")


def test_to_file_refuses_what_it_cannot_write(tmp_path):
    s = lx.Scene()
    node = s.add(name="loop")
    node.children.append(node)
    with pytest.raises(lx.LuxelError, match="cycle"):
        s.to_file(tmp_path / "x.yaml")
    assert not list(tmp_path.iterdir())

    class Odd(lx.Camera):
        pass

    s = lx.Scene()
    s.cameras["odd"] = Odd()
    with pytest.raises(lx.LuxelError, match=r"cameras\['odd'\] is a Odd"):
        s.to_file(tmp_path / "x.yaml")


# --------------------------------------------- the ray tracer's material keys (SPEC §6)

RAY = """\
    materials:
      glass: {diffuse: 0, specular: 0.5, shininess: 120, transparency: 0.9, ior: 1.5}
      mirror: {diffuse: 0.05, reflectivity: [0.9, 0.8, 0.7]}
      both: {reflectivity: 0.25, transparency: [0.5, 0.25, 0], ior: 2}
      plain: {diffuse: 0.5}
    meshes:
      ball: {primitive: sphere, slices: 8, stacks: 4}
    nodes:
      - {name: glass, mesh: ball, material: glass}
      - {name: mirror, mesh: ball, material: mirror}
      - {name: both, mesh: ball, material: both}
      - {name: plain, mesh: ball, material: plain}
"""


def test_reflectivity_transparency_and_ior_are_read(tmp_path):
    s = load(tmp_path, RAY)
    m = {n.name: n.material for n in s.root.children}
    np.testing.assert_array_equal(m["glass"].transparency, [0.9, 0.9, 0.9])   # one grey level
    np.testing.assert_array_equal(m["glass"].reflectivity, [0, 0, 0])
    assert m["glass"].ior == 1.5
    np.testing.assert_array_equal(m["mirror"].reflectivity, [0.9, 0.8, 0.7])
    assert m["mirror"].ior == 1.0
    np.testing.assert_array_equal(m["both"].reflectivity, [0.25, 0.25, 0.25])
    np.testing.assert_array_equal(m["both"].transparency, [0.5, 0.25, 0])
    assert m["both"].ior == 2.0
    np.testing.assert_array_equal(m["plain"].reflectivity, [0, 0, 0])   # the defaults
    np.testing.assert_array_equal(m["plain"].transparency, [0, 0, 0])
    assert m["plain"].ior == 1.0


@pytest.mark.parametrize("name", ["ray.yaml", "ray.json"])
def test_ray_tracing_keys_round_trip_and_are_written_only_when_set(tmp_path, name):
    import json

    import yaml
    a = load(tmp_path, RAY)
    a.to_file(tmp_path / name)
    text = (tmp_path / name).read_text()
    b = lx.Scene.from_file(tmp_path / name)
    assert_same_scene(a, b)                    # Material equality compares kr, kt and ior
    for x, y in zip(a.root.children, b.root.children):
        for key in ("reflectivity", "transparency"):
            np.testing.assert_array_equal(getattr(x.material, key), getattr(y.material, key))
        assert x.material.ior == y.material.ior
    data = (json.loads if name.endswith(".json") else yaml.safe_load)(text)
    by_node = {n["name"]: data["materials"][n["material"]] for n in data["nodes"]}
    assert by_node["glass"]["transparency"] == 0.9 and by_node["glass"]["ior"] == 1.5
    assert "reflectivity" not in by_node["glass"]
    assert by_node["mirror"]["reflectivity"] == [0.9, 0.8, 0.7]
    assert "transparency" not in by_node["mirror"] and "ior" not in by_node["mirror"]
    assert by_node["both"]["transparency"] == [0.5, 0.25, 0.0] and by_node["both"]["ior"] == 2.0
    assert not {"reflectivity", "transparency", "ior"} & set(by_node["plain"])
    b.to_file(tmp_path / ("again" + name))
    assert (tmp_path / ("again" + name)).read_text() == text


def test_ray_tracing_keys_of_a_material_built_in_python_round_trip(tmp_path):
    s = lx.Scene()
    s.add(lx.primitives.cube(), lx.Material(reflectivity=(0.1, 0.2, 0.3), transparency=0.6,
                                            ior=1.33), name="cube")
    s.to_file(tmp_path / "m.yaml")
    m = lx.Scene.from_file(tmp_path / "m.yaml").root.children[0].material
    np.testing.assert_array_equal(m.reflectivity, (0.1, 0.2, 0.3))
    np.testing.assert_array_equal(m.transparency, (0.6, 0.6, 0.6))
    assert m.ior == 1.33


@pytest.mark.parametrize("text, expected", [
    ("materials:\n  glass: {transparency: 0.9, ior: -1}\n",
     "2:35: materials.glass.ior: must be > 0, got -1"),
    ("materials:\n  glass:\n    ior: 0\n", "3:10: materials.glass.ior: must be > 0, got 0"),
    ("materials:\n  glass: {ior: [1.5]}\n",
     "2:16: materials.glass.ior: expected a number, got a list of 1"),
    ("materials:\n  m: {reflectivity: [1, -0.5, 0]}\n",
     "2:25: materials.m.reflectivity[1]: must be >= 0, got -0.5"),
    ("materials:\n  m: {transparency: [0.5, 0.5]}\n",
     "2:21: materials.m.transparency: expected 3 numbers, got 2"),
    ("materials:\n  m: {transparency: clear}\n",
     "2:21: materials.m.transparency: expected a number or a list of 3 numbers, got 'clear'"),
    ("materials:\n  m: {reflectivty: 1}\n",
     "2:7: materials.m.reflectivty: unknown key 'reflectivty'; did you mean 'reflectivity'?"),
])
def test_ray_tracing_key_errors_are_located(tmp_path, text, expected):
    assert error(tmp_path, text) == expected


def test_a_cycle_built_in_python_is_one_line_not_a_recursion_error():
    """Files cannot make a cycle (the reader refuses it, above); a program can, by appending
    a node to its own descendant. Walking the graph says so; a node shared by two parents
    (a DAG) is still placed once under each."""
    scene = lx.Scene()
    ball = lx.primitives.sphere(slices=8, stacks=4)
    shared = lx.Node(ball, name="shared")
    for x in (-1, 1):
        scene.add(transform=T.translate(x, 0, 0)).children.append(shared)
    assert [M[0, 3] for node, M, _ in scene.nodes() if node is shared] == [-1, 1]
    group = scene.add(name="group")
    group.add(name="inner").children.append(group)
    with pytest.raises(lx.LuxelError) as err:
        lx.render(scene, lx.Camera((0, 0, 5), (0, 0, 0)), 16, 12)
    assert str(err.value) == "Scene: the scene graph has a cycle: node 'group' contains itself"
