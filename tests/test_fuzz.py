"""Fuzzing: mutated scene files and mesh files end in success or in ONE LuxelError line of
reasonable length, never in another exception, a crash or a hang.

A bounded number of cases runs with the suite (1,800 in all: `cases`); the long mode runs
many more: ``LUXEL_FUZZ=100 python -m pytest tests/test_fuzz.py`` multiplies every count
by 100 (and draws new random cases each run, where the default run is the same every
time). Hypothesis shrinks a failing input to a small one and
prints it; each case has a deadline of a few seconds.
"""

import os
from datetime import timedelta

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

import luxel as lx  # noqa: E402
from luxel.scene import files  # noqa: E402

SCALE = int(os.environ.get("LUXEL_FUZZ", "1"))
MAX_MESSAGE = 600          # characters: a located message with shortened values fits


def cases(n):
    """Hypothesis settings for n cases (times LUXEL_FUZZ), each with a deadline."""
    return settings(max_examples=n * SCALE, deadline=timedelta(seconds=5),
                    derandomize="LUXEL_FUZZ" not in os.environ, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def warm(tmp_path_factory):
    """Load each kind of file once first: the first load imports trimesh and builds the
    schema, seconds that are no case's own time."""
    folder = tmp_path_factory.mktemp("warm")
    for i, (ext, data) in enumerate(MESH_SEEDS):
        (folder / f"m{i}{ext}").write_bytes(data)
        lx.Mesh.load(folder / f"m{i}{ext}")
    (folder / "s.yaml").write_text(SEED_NO_FILE)
    lx.Scene.from_file(folder / "s.yaml")

SEED = """\
camera: {eye: [0, 2, 8], target: [0, 0, 0], up: [0, 1, 0], fovy_degrees: 45, near: 0.1, far: 100}
ambient: [0.2, 0.2, 0.2]
background: 0
lights:
  - {type: point, position: [4, 5, 6], intensity: [1, 1, 1], d0: 1}
  - {type: directional, direction: [0, -1, -1], intensity: 0.5}
  - {type: spot, position: [0, 4, 0], direction: [0, -1, 0], cutoff_degrees: 25, exponent: 8}
textures:
  board: {checker: {squares: 4, texels_per_square: 2}}
  dots: {pixels: [[[1, 0, 0], [0, 1, 0]], [0.5, [0, 0, 1]]]}
materials:
  red: &red {diffuse: [0.8, 0.1, 0.1], specular: 1, shininess: 64}
  floor: {diffuse: 1, texture: board, texture_wrap: [repeat, clamp], uv_scale: 4}
  glass: {<<: *red, transparency: 0.9, ior: 1.5}
meshes:
  ball: {primitive: sphere, radius: 1, slices: 12, stacks: 6}
  ring: {primitive: torus, major_segments: 8, minor_segments: 4}
  floor: {primitive: plane, width: 20, depth: 20, segments: 2}
  tri: {positions: [[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces: [[0, 1, 2]], uvs: [[0, 0], [1, 0], [0, 1]]}
  missing: {file: no/such/mesh.obj}
nodes:
  - {name: floor, mesh: floor, material: floor, transforms: [translate: [0, -1, 0]]}
  - name: pair
    material: red
    transforms:
      - rotate: {axis: y, degrees: 30, about: [0, 1, 0]}
      - scale: {factors: [1, 2, 1]}
    children:
      - {mesh: ball, transforms: [translate: [-2, 0, 0]]}
      - {name: big, mesh: ring, transforms: [matrix: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]]}
  - instance: big
  - {name: big2, instance: big, mesh: tri, material: glass}
"""
SEED_NO_FILE = SEED.replace("  missing: {file: no/such/mesh.obj}\n", "")

#: What mutations insert: YAML syntax, odd numbers, huge counts, odd names and tags.
TOKENS = ["[", "]", "{", "}", ",", ":", ": ", "- ", "? ", "\n", "\n  ", "\t", "#", "&a ", "*a",
          "<<: ", "!!str ", "!!python/object:os.system ", "!foo ", "'", '"', "|\n", "~", "null",
          "true", "0", "-1", "1e400", "-0.0", ".nan", ".inf", "0x10", "010", "4294967297",
          str(2**70), "9" * 400, "1" * 25, "slices: 100000000", "segments: 4294967297",
          "stacks: -5", "faces: [[0, 1, " + str(2**64) + "]]", "positions: []", "a" * 300,
          "\u2028", "é", "\x00", "\ufeff", "\u0085", "camera", "meshes", "nodes", "children",
          "instance: pair", "mesh: ball", "file: " + "x" * 5000, "file: /dev/null", "type: ",
          "\"key\nwith newline\": 1", "primitive: sphere", "[" * 50, "]" * 50]
LINES = SEED.splitlines(keepends=True)


@st.composite
def mutated_scene(draw):
    text = draw(st.sampled_from([SEED, SEED_NO_FILE]))
    for _ in range(draw(st.integers(1, 6))):
        kind = draw(st.integers(0, 5))
        at = draw(st.integers(0, len(text)))
        if kind == 0:                                   # insert a token
            text = text[:at] + draw(st.sampled_from(TOKENS)) + text[at:]
        elif kind == 1:                                 # delete a span
            text = text[:at] + text[at + draw(st.integers(1, 40)):]
        elif kind == 2:                                 # replace a character
            text = text[:at] + draw(st.characters()) + text[at + 1:]
        elif kind == 3:                                 # repeat a line, or nest it
            line = draw(st.sampled_from(LINES))
            text = text[:at] + line * draw(st.integers(1, 30)) + text[at:]
        elif kind == 4:                                 # random text
            text = text[:at] + draw(st.text(max_size=20)) + text[at:]
        else:                                           # a number replaced by another
            digits = [i for i, c in enumerate(text) if c.isdigit()]
            if digits:
                i = draw(st.sampled_from(digits))
                text = text[:i] + draw(st.sampled_from(TOKENS[26:40])) + text[i + 1:]
    return text


def deep_value(depth):
    return ("[" * depth + "]" * depth) if depth % 2 else ("{a: " * depth + "1" + "}" * depth)


def ends_well(call):
    """Run ``call``: success, or one LuxelError line of reasonable length; anything else
    (another exception) propagates to Hypothesis."""
    try:
        call()
    except lx.LuxelError as e:
        message = str(e)
        assert "\n" not in message and "\r" not in message, message
        assert len(message) <= MAX_MESSAGE, (len(message), message[:300])
        assert message.strip(), "an empty message"


@cases(800)
@given(text=mutated_scene())
def test_mutated_scene_files(warm, tmp_path_factory, text):
    folder = tmp_path_factory.mktemp("scene", numbered=True)
    (folder / "s.yaml").write_text(text, encoding="utf-8", errors="surrogatepass")
    ends_well(lambda: lx.Scene.from_file(folder / "s.yaml"))


JSON_LIKE = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=30),
    lambda children: st.lists(children, max_size=5)
    | st.dictionaries(st.sampled_from(["camera", "cameras", "lights", "meshes", "nodes",
                                       "materials", "textures", "type", "eye", "target",
                                       "primitive", "slices", "positions", "faces", "mesh",
                                       "children", "instance", "name", "diffuse", "file",
                                       "pixels", "checker", "transforms", "translate"])
                      | st.text(max_size=12), children, max_size=6),
    max_leaves=40)


@cases(200)
@given(doc=st.dictionaries(st.sampled_from(list(files._SceneSpec.model_fields)), JSON_LIKE,
                           max_size=5))
def test_generated_documents(warm, tmp_path_factory, doc):
    """Documents of the right top-level keys with arbitrary values, written as JSON."""
    import json

    folder = tmp_path_factory.mktemp("doc", numbered=True)
    (folder / "s.json").write_text(json.dumps(doc))
    ends_well(lambda: lx.Scene.from_file(folder / "s.json"))


@pytest.mark.parametrize("depth", [150, 199, 250, 1000, 50_000])
def test_deep_nesting(tmp_path, depth):
    (tmp_path / "s.yaml").write_text("nodes: " + deep_value(depth) + "\n")
    ends_well(lambda: lx.Scene.from_file(tmp_path / "s.yaml"))
    chain = "nodes:\n" + "".join("  " * i + "  - children:\n" for i in range(min(depth, 900)))
    (tmp_path / "c.yaml").write_text(chain)
    ends_well(lambda: lx.Scene.from_file(tmp_path / "c.yaml"))


@pytest.mark.parametrize("entry", [
    "{primitive: sphere, slices: 4294967297}", "{primitive: sphere, stacks: 100000}",
    "{primitive: plane, segments: 4294967297}", "{primitive: torus, minor_segments: 10000000}",
    "{primitive: cylinder, slices: " + str(2**80) + "}",
    "{positions: [[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces: [[0, 1, " + str(2**70) + "]]}",
    "{file: " + "n" * 5000 + ".obj}", "{file: " + "d/" * 3000 + "m.obj}",
])
def test_the_issues_cases(tmp_path, entry):
    text = f"meshes:\n  m: {entry}\nnodes: [{{mesh: m}}]\n"
    (tmp_path / "s.yaml").write_text(text)
    with pytest.raises(lx.LuxelError) as err:
        lx.Scene.from_file(tmp_path / "s.yaml")
    assert "\n" not in str(err.value) and len(str(err.value)) <= MAX_MESSAGE


def test_a_key_with_a_newline_and_a_huge_value_give_one_short_line(tmp_path):
    (tmp_path / "s.yaml").write_text('"bad\nkey": 1\nmaterials: {m: {diffuse: "'
                                     + "r" * 100_000 + '"}}\n')
    with pytest.raises(lx.LuxelError) as err:
        lx.Scene.from_file(tmp_path / "s.yaml")
    assert "\n" not in str(err.value) and len(str(err.value)) < 300


# ------------------------------------------------------------ mesh files

OBJ = b"""# a cube corner
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
vt 0 0
vt 1 0
vn 0 0 1
f 1/1/1 2/2/1 3/1/1
f 1 3 4
f 1 2 5 4
"""
OFF = b"OFF\n5 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 2 3\n4 0 1 4 3\n"
PLY = (b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
       b"property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
       b"end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n")
STL = (b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
       b"endloop\nendfacet\nendsolid t\n")


def binary_stl():
    import struct
    header = b"\0" * 80 + struct.pack("<I", 2)
    tri = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0)
    return header + tri * 2


def binary_ply():
    body = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "<f4").tobytes()
    face = bytes([3]) + np.array([0, 1, 2], "<i4").tobytes()
    return (b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
            b"property float y\nproperty float z\nelement face 1\n"
            b"property list uchar int vertex_indices\nend_header\n" + body + face)


MESH_SEEDS = [(".obj", OBJ), (".off", OFF), (".ply", PLY), (".stl", STL),
              (".stl", binary_stl()), (".ply", binary_ply())]
MESH_TOKENS = [b"-1", b"0", b"4294967297", str(2**70).encode(), b"1e400", b"nan", b"\xff",
               b"\xe9", b"\x00", b"\n", b" ", b"/", b"//", b"f ", b"v ", b"1000000",
               b"\xd9\xa3", b"element face 1000000000\n", b"3 0 1 2\n", b"#", b"9" * 40]


@st.composite
def mutated_mesh(draw):
    ext, data = draw(st.sampled_from(MESH_SEEDS))
    for _ in range(draw(st.integers(1, 5))):
        kind = draw(st.integers(0, 3))
        at = draw(st.integers(0, len(data)))
        if kind == 0:
            data = data[:at] + draw(st.sampled_from(MESH_TOKENS)) + data[at:]
        elif kind == 1:
            data = data[:at] + data[at + draw(st.integers(1, 12)):]
        elif kind == 2:
            data = data[:at] + bytes([draw(st.integers(0, 255))]) + data[at + 1:]
        else:
            data = data[:at] + draw(st.binary(max_size=12)) + data[at:]
    return ext, data


@cases(800)
@given(case=mutated_mesh(), through_a_scene=st.booleans())
def test_mutated_mesh_files(warm, tmp_path_factory, case, through_a_scene):
    """Mesh.load, or a scene file naming the mesh file (its errors located in the scene)."""
    ext, data = case
    folder = tmp_path_factory.mktemp("mesh", numbered=True)
    (folder / ("m" + ext)).write_bytes(data)
    if through_a_scene:
        (folder / "s.yaml").write_text(f"meshes: {{m: {{file: m{ext}}}}}\nnodes: [{{mesh: m}}]\n")
        ends_well(lambda: lx.Scene.from_file(folder / "s.yaml"))
    else:
        ends_well(lambda: lx.Mesh.load(folder / ("m" + ext)))
