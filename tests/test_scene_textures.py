"""Textures in scene files (luxel.scene.files): the `textures:` section, the materials'
texture keys, their located errors, and the round trip through Scene.to_file."""

import math
import os
import textwrap

import numpy as np
import pytest
import yaml
from PIL import Image

import luxel as lx


# Spot ships with luxel (luxel.data), so these run from a clone anywhere.
SPOT_MESH = str(lx.data.path("spot_triangulated.obj"))
SPOT_TEXTURE = str(lx.data.path("spot_texture.png"))


def write(tmp_path, text, name="scene.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def load(tmp_path, text, name="scene.yaml"):
    return lx.Scene.from_file(write(tmp_path, text, name))


def error(tmp_path, text, name="scene.yaml"):
    """The LuxelError message of loading `text`, without the file name; one line."""
    path = write(tmp_path, text, name)
    with pytest.raises(lx.LuxelError) as info:
        lx.Scene.from_file(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}:")
    return message.removeprefix(f"{path}:")


def wood_image():
    """A 4 x 3 RGB uint8 image (row 0 at the top), every texel different."""
    return (np.arange(4 * 3 * 3, dtype=np.uint8).reshape(3, 4, 3) * 7)


def save_wood(tmp_path, name="img/wood.png"):
    path = tmp_path / name
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(wood_image()).save(path)
    return path


def uv_matrix(scale, offset, theta):
    """T(offset) R(theta) S(scale), written out (SPEC §2, eq. 1-7)."""
    Tm = np.array([[1.0, 0, offset[0]], [0, 1, offset[1]], [0, 0, 1]])
    c, s = math.cos(theta), math.sin(theta)
    R = np.array([[c, -s, 0.0], [s, c, 0], [0, 0, 1]])
    S = np.array([[scale[0], 0, 0], [0, scale[1], 0], [0, 0, 1.0]])
    return Tm @ R @ S


def level0(tex):
    return np.asarray(tex.levels[0])


TEXTURED = """\
    camera: {eye: [0, 0, 3], target: [0, 0, 0]}
    lights:
      - {type: directional, direction: [0, 0, -1]}
    textures:
      wood: {file: img/wood.png}
      board: {checker: {squares: 4, colors: [[1, 0, 0, 1], [0, 0, 1, 0.25]], texels_per_square: 2}}
      plain: {checker: {}}
      dots: {pixels: [[[1, 0, 0], [0, 1, 0]], [0.5, [0, 0, 1]]]}
    materials:
      oak: {diffuse: 1, texture: wood}
      tiles:
        diffuse: 0.9
        texture: board
        texture_wrap: [clamp, mirror]
        texture_filter: nearest
        uv_scale: [4, 2]
        uv_offset: [0.25, -0.5]
        uv_rotation_degrees: 30
      oak2: {texture: wood, texture_wrap: mirror, texture_filter: bilinear, uv_scale: 3}
      spots: {texture: dots, uv_rotation_degrees: 0.1}
      bare: {diffuse: 0.5}
    meshes:
      quad: {primitive: plane}
    nodes:
      - {name: a, mesh: quad, material: oak}
      - {name: b, mesh: quad, material: tiles}
      - {name: c, mesh: quad, material: oak2}
      - {name: d, mesh: quad, material: spots}
      - {name: e, mesh: quad, material: bare}
"""


def materials(scene):
    return {n.name: m for n, _, m in scene.root.walk() if n.name is not None}


# ------------------------------------------------------------------ reading

def test_file_and_checker_textures_build(tmp_path):
    save_wood(tmp_path)
    m = materials(load(tmp_path, TEXTURED))
    oak, tiles, oak2, spots, bare = (m[k] for k in "abcde")

    wood = oak.texture
    assert isinstance(wood, lx.Texture)
    assert (wood.name, wood.width, wood.height, wood.has_alpha) == ("wood", 4, 3, False)
    assert wood.source == {"file": str(tmp_path / "img" / "wood.png")}
    expected = np.ones((3, 4, 4), np.float32)
    expected[:, :, :3] = wood_image()[::-1] / np.float32(255)      # bottom row first
    np.testing.assert_array_equal(level0(wood), expected)
    assert oak.texture_wrap == ("repeat", "repeat") and oak.texture_filter == "trilinear"
    np.testing.assert_array_equal(oak.uv_matrix, np.eye(3))

    board = tiles.texture
    assert board.name == "board" and (board.width, board.height) == (8, 8) and board.has_alpha
    reference = lx.Texture.checker(4, ((1, 0, 0, 1), (0, 0, 1, 0.25)), 2)
    np.testing.assert_array_equal(level0(board), level0(reference))
    assert board.source == reference.source
    assert tiles.texture_wrap == ("clamp", "mirror") and tiles.texture_filter == "nearest"
    np.testing.assert_array_equal(tiles.uv_scale, [4, 2])
    np.testing.assert_array_equal(tiles.uv_offset, [0.25, -0.5])
    assert tiles.uv_rotation == math.radians(30)
    np.testing.assert_allclose(tiles.uv_matrix, uv_matrix((4, 2), (0.25, -0.5), math.pi / 6),
                               rtol=0, atol=1e-15)
    # the matrix sends uv (1, 0) to offset + R(30°) (4, 0)
    p = tiles.uv_matrix @ [1, 0, 1]
    np.testing.assert_allclose(p[:2], [0.25 + 4 * math.cos(math.pi / 6), -0.5 + 4 * 0.5],
                               atol=1e-15)

    assert oak2.texture_wrap == ("mirror", "mirror") and oak2.texture_filter == "bilinear"
    np.testing.assert_array_equal(oak2.uv_scale, [3, 3])
    np.testing.assert_allclose(oak2.uv_matrix, uv_matrix((3, 3), (0, 0), 0), rtol=0, atol=0)

    dots = spots.texture
    assert dots.name == "dots" and (dots.width, dots.height) == (2, 2) and dots.source is None
    top_first = np.array([[[1, 0, 0, 1], [0, 1, 0, 1]], [[0.5, 0.5, 0.5, 1], [0, 0, 1, 1]]],
                         np.float32)
    np.testing.assert_array_equal(level0(dots), top_first[::-1])
    np.testing.assert_allclose(spots.uv_matrix, uv_matrix((1, 1), (0, 0), math.radians(0.1)),
                               rtol=0, atol=1e-15)

    assert bare.texture is None


def test_checker_defaults_are_those_of_texture_checker(tmp_path):
    s = load(tmp_path, """\
        textures:
          a: {checker: {}}
          b: {checker: }
          c: {checker: {squares: 3, colors: [1, [0.5, 0.5, 0.5]]}}
        materials:
          a: {texture: a}
          b: {texture: b}
          c: {texture: c}
        meshes: {q: {primitive: plane}}
        nodes: [{mesh: q, material: a, name: a}, {mesh: q, material: b, name: b},
                {mesh: q, material: c, name: c}]
        """)
    m = materials(s)
    default = lx.Texture.checker()
    for k in "ab":
        assert m[k].texture.source == default.source
        np.testing.assert_array_equal(level0(m[k].texture), level0(default))
    np.testing.assert_array_equal(level0(m["c"].texture),
                                  level0(lx.Texture.checker(3, ((1, 1, 1), (0.5, 0.5, 0.5)))))


def test_textures_are_shared_by_name(tmp_path):
    save_wood(tmp_path)
    s = load(tmp_path, TEXTURED)
    m = materials(s)
    assert m["a"].texture is m["c"].texture                 # oak and oak2 name one texture
    assert m["a"] is not m["c"]
    draw = s.flatten()
    assert len(draw.textures) == 3                          # wood, board, dots; plain unused
    assert draw.textures[0] is m["a"].texture


def test_an_absolute_texture_path(tmp_path):
    wood = save_wood(tmp_path, "elsewhere/w.png")
    (tmp_path / "scenes").mkdir()
    s = load(tmp_path / "scenes", f"textures: {{w: {{file: {wood}}}}}\n"
             "materials: {m: {texture: w}}\nnodes: [{name: n, material: m}]\n")
    assert materials(s)["n"].texture.source == {"file": str(wood)}


# ------------------------------------------------------------------ errors

ERRORS = [
    # textures: files
    ("textures:\n  wood: {file: img/wood.png}\n",
     "2:16: textures.wood.file: no such file 'img/wood.png'"),
    ("textures:\n  wood:\n    file: img/wood.png\n",
     "3:11: textures.wood.file: no such file 'img/wood.png'"),
    ("textures:\n  wood: {file: .}\n",
     "2:16: textures.wood.file: cannot load '.': is a folder, not an image file"),
    ("textures:\n  wood: {file: ''}\n",
     "2:16: textures.wood.file: expected a non-empty string, got ''"),
    # textures: the kind of entry
    ("textures:\n  wood: {fiel: wood.png}\n",
     "2:10: textures.wood.fiel: unknown key 'fiel'; did you mean 'file'?"),
    ("textures:\n  wood: {file: w.png, checker: {}}\n",
     "2:23: textures.wood.checker: a texture has one of 'file', 'checker' or 'pixels', "
     "not both 'file' and 'checker'"),
    ("textures:\n  wood: {}\n",
     "2:9: textures.wood: a texture needs one of the keys 'file', 'checker' or 'pixels'"),
    ("textures:\n  wood: 3\n", "2:9: textures.wood: expected a mapping (a texture), got 3"),
    ("textures: [a, b]\n", "1:11: textures: expected a mapping, got a list of 2"),
    ("texture:\n  wood: {}\n", "1:1: texture: unknown key 'texture'; did you mean 'textures'?"),
    ("textures:\n  wood: {file: w.png, wrap: clamp}\n",
     "2:23: textures.wood.wrap: unknown key 'wrap' (expected one of: file)"),
    # textures: checker
    ("textures:\n  c: {checker: {sqares: 3}}\n",
     "2:17: textures.c.checker.sqares: unknown key 'sqares'; did you mean 'squares'?"),
    ("textures:\n  c: {checker: {squares: 0}}\n",
     "2:26: textures.c.checker.squares: must be >= 1, got 0"),
    ("textures:\n  c: {checker: {texels_per_square: 2.5}}\n",
     "2:36: textures.c.checker.texels_per_square: expected an integer, got 2.5"),
    ("textures:\n  c: {checker: {colors: [[1, 1, 1]]}}\n",
     "2:25: textures.c.checker.colors: expected 2 colours, got 1"),
    ("textures:\n  c: {checker: {colors: [[1, 1, 1], [2, 0, 0]]}}\n",
     "2:38: textures.c.checker.colors[1][0]: must be <= 1, got 2"),
    ("textures:\n  c: {checker: {colors: [[1, 1], [0, 0, 0]]}}\n",
     "2:26: textures.c.checker.colors[0]: expected 3 (RGB) or 4 (RGBA) numbers, got 2"),
    ("textures:\n  c: {checker: {squares: 1000, texels_per_square: 1000}}\n",
     "2:16: textures.c.checker: Texture.checker: 1000 squares x 1000 texels = 1000000 texels "
     "per side, more than 16384"),
    ("textures:\n  c: {checker: 3}\n", "2:16: textures.c.checker: expected a mapping, got 3"),
    ("textures:\n  c: {checker: {colors: [1, [0, 0, 0, 0]]}}\n",
     "2:25: textures.c.checker.colors: Texture.checker: colors must be two RGB or two RGBA "
     "tuples, got ((1.0, 1.0, 1.0), (0.0, 0.0, 0.0, 0.0))"),
    # textures: pixels
    ("textures:\n  p: {pixels: [[1, 0], [1]]}\n",
     "2:24: textures.p.pixels[1]: expected 2 texels (as in the first row), got 1"),
    ("textures:\n  p: {pixels: [[[1, 0, 0], 1], [1, [0, 0, 0, 1]]]}\n",
     "2:36: textures.p.pixels[1][1]: expected 3 numbers (as in the first texel), got 4"),
    ("textures:\n  p: {pixels: []}\n",
     "2:15: textures.p.pixels: expected rows of texels, got an empty list"),
    ("textures:\n  p: {pixels: [[]]}\n",
     "2:16: textures.p.pixels[0]: expected a row of texels, got an empty list"),
    ("textures:\n  p: {pixels: [[1.5]]}\n", "2:17: textures.p.pixels[0][0]: must be <= 1, got 1.5"),
    ("textures:\n  p: {pixels: [[[0, 0]]]}\n",
     "2:17: textures.p.pixels[0][0]: expected 3 (RGB) or 4 (RGBA) numbers, got 2"),
    # materials: the texture reference
    ("textures:\n  checker: {checker: {}}\nmaterials:\n  m: {texture: chekcer}\n",
     "4:16: materials.m.texture: unknown texture 'chekcer'; did you mean 'checker'?"),
    ("textures:\n  a: {checker: {}}\n  b: {checker: {}}\nmaterials:\n  m:\n    texture: zzz\n",
     "6:14: materials.m.texture: unknown texture 'zzz' (expected one of: a, b)"),
    ("materials:\n  m: {texture: wood}\n",
     "2:16: materials.m.texture: unknown texture 'wood' (no textures are defined)"),
    ("materials:\n  m: {texture: [wood]}\n",
     "2:16: materials.m.texture: expected a string, got a list of 1"),
    # materials: wrap, filter, uv
    ("materials:\n  m: {texture_wrap: clmap}\n",
     "2:21: materials.m.texture_wrap: unknown wrap mode 'clmap'; did you mean 'clamp'?"),
    ("materials:\n  m: {texture_wrap: [repeat, mirorr]}\n",
     "2:30: materials.m.texture_wrap[1]: unknown wrap mode 'mirorr'; did you mean 'mirror'?"),
    ("materials:\n  m: {texture_wrap: [repeat]}\n",
     "2:21: materials.m.texture_wrap: expected 2 wrap modes (s, t), got 1"),
    ("materials:\n  m: {texture_wrap: 3}\n",
     "2:21: materials.m.texture_wrap: expected a wrap mode (repeat, clamp, mirror) or a list "
     "of 2 (s, t), got 3"),
    ("materials:\n  m: {texture_wrap: [repeat, 3]}\n",
     "2:30: materials.m.texture_wrap[1]: expected a wrap mode (repeat, clamp, mirror), got 3"),
    ("materials:\n  m: {texture_filter: linear}\n",
     "2:23: materials.m.texture_filter: unknown texture filter 'linear'; did you mean "
     "'bilinear'?"),
    ("materials:\n  m: {texture_filter: xyz}\n",
     "2:23: materials.m.texture_filter: unknown texture filter 'xyz' (expected one of: "
     "nearest, bilinear, trilinear)"),
    ("materials:\n  m: {texure: wood}\n",
     "2:7: materials.m.texure: unknown key 'texure'; did you mean 'texture'?"),
    ("materials:\n  m: {uv_scale: [1, 2, 3]}\n",
     "2:17: materials.m.uv_scale: expected 2 numbers, got 3"),
    ("materials:\n  m: {uv_offset: 1}\n",
     "2:18: materials.m.uv_offset: expected a list of 2 numbers, got 1"),
    ("materials:\n  m: {uv_offset: [0, x]}\n",
     "2:22: materials.m.uv_offset[1]: expected a number, got 'x'"),
    ("materials:\n  m: {uv_rotation: 1}\n",
     "2:7: materials.m.uv_rotation: unknown key 'uv_rotation'; did you mean "
     "'uv_rotation_degrees'?"),
    ("materials:\n  m: {uv_rotation_degrees: .inf}\n",
     "2:28: materials.m.uv_rotation_degrees: expected a finite number, got inf"),
]


@pytest.mark.parametrize("text, expected", ERRORS, ids=[e[1].split(": ")[1][:40] for e in ERRORS])
def test_errors_are_located(tmp_path, text, expected):
    assert error(tmp_path, text) == expected


def test_unreadable_images_are_located(tmp_path):
    (tmp_path / "img").mkdir()
    (tmp_path / "img" / "bad.png").write_text("not a PNG\n")
    message = error(tmp_path, "textures:\n  wood: {file: img/bad.png}\n")
    assert message.startswith("2:16: textures.wood.file: cannot load 'img/bad.png': not an "
                              "image Pillow can read (")


def test_the_first_texture_error_wins_and_precedes_material_errors(tmp_path):
    text = ("textures:\n  a: {file: nope.png}\n  b: {file: nope2.png}\n"
            "materials:\n  m: {texture: zzz}\n")
    assert error(tmp_path, text) == "2:13: textures.a.file: no such file 'nope.png'"


# ------------------------------------------------------------------ round trip

def assert_same_textured_scene(a, b):
    """Same flatten() arrays (materials' pack() included), same texel arrays, same sharing."""
    fa, fb = a.flatten(), b.flatten()
    for field in ("positions", "normals", "uvs", "faces", "face_material", "materials",
                  "lights", "ambient"):
        np.testing.assert_array_equal(getattr(fa, field), getattr(fb, field), err_msg=field)
    assert len(fa.textures) == len(fb.textures)
    for ta, tb in zip(fa.textures, fb.textures):
        assert ta.name in (tb.name, None)           # a texture with no name gets one
        assert (ta.width, ta.height, ta.has_alpha) == (tb.width, tb.height, tb.has_alpha)
        np.testing.assert_array_equal(level0(ta), level0(tb))
    ma = [m for _, _, m in a.root.walk()]
    mb = [m for _, _, m in b.root.walk()]
    assert len(ma) == len(mb)
    for x, y in zip(ma, mb):
        np.testing.assert_array_equal(x.pack(), y.pack())
        assert x.texture_wrap == y.texture_wrap and x.texture_filter == y.texture_filter
        assert x.uv_rotation == y.uv_rotation
    # sharing: materials i, j share a texture in a exactly when they do in b
    for i in range(len(ma)):
        for j in range(len(ma)):
            same_a = ma[i].texture is not None and ma[i].texture is ma[j].texture
            same_b = mb[i].texture is not None and mb[i].texture is mb[j].texture
            assert same_a == same_b


@pytest.mark.parametrize("name", ["copy.yaml", "copy.json"])
def test_round_trip_load_save_load(tmp_path, name):
    save_wood(tmp_path)
    a = load(tmp_path, TEXTURED)
    out = tmp_path / "out"
    out.mkdir()
    a.to_file(out / name)
    b = lx.Scene.from_file(out / name)
    assert_same_textured_scene(a, b)
    m = materials(b)
    assert m["a"].texture is m["c"].texture
    assert m["a"].texture.source == {"file": str(out / "../img/wood.png")}
    text = (out / name).read_text()
    assert "../img/wood.png" in text
    assert "plain" not in text                                  # unused textures are not written
    assert sorted(p.name for p in out.iterdir()) == [name]      # no PNG: all have a source
    b.to_file(out / ("again" + name))
    assert (out / name).read_text() == (out / ("again" + name)).read_text()


def test_only_non_default_texture_keys_are_written(tmp_path):
    save_wood(tmp_path)
    load(tmp_path, TEXTURED).to_file(tmp_path / "copy.yaml")
    doc = yaml.safe_load((tmp_path / "copy.yaml").read_text())
    mats = list(doc["materials"].values())
    keys = ("texture", "texture_wrap", "texture_filter", "uv_scale", "uv_offset",
            "uv_rotation_degrees")
    written = [{k: m[k] for k in keys if k in m} for m in mats]
    assert written == [
        {"texture": "wood"},
        {"texture": "board", "texture_wrap": ["clamp", "mirror"], "texture_filter": "nearest",
         "uv_scale": [4.0, 2.0], "uv_offset": [0.25, -0.5], "uv_rotation_degrees": 30.0},
        {"texture": "wood", "texture_wrap": "mirror", "texture_filter": "bilinear",
         "uv_scale": 3.0},
        {"texture": "dots", "uv_rotation_degrees": 0.1},
        {},
    ]
    assert doc["textures"]["board"] == {"checker": {
        "squares": 4, "colors": [[1.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 0.25]],
        "texels_per_square": 2}}
    assert doc["textures"]["wood"] == {"file": "img/wood.png"}


def test_rotations_in_radians_come_back_exactly(tmp_path):
    rng = np.random.default_rng(3)
    s = lx.Scene()
    tex = lx.Texture.checker(2, texels_per_square=1)
    # angles made from degrees (any double d), and common ones that some degrees reach
    angles = [math.radians(d) for d in rng.uniform(-720, 720, 40)] + [
        math.pi, 1e-300, -math.pi / 3, 0.1, 2 * math.pi, math.pi / 7, math.radians(30)]
    for k, theta in enumerate(angles):
        s.add(lx.primitives.plane(), lx.Material(texture=tex, uv_rotation=theta,
                                                 uv_scale=(rng.normal(), rng.normal()),
                                                 uv_offset=rng.normal(size=2)), name=f"n{k}")
    s.to_file(tmp_path / "r.yaml")
    t = lx.Scene.from_file(tmp_path / "r.yaml")
    got = [m.uv_rotation for _, _, m in t.nodes()]
    assert got == angles
    assert_same_textured_scene(s, t)
    assert len(t.flatten().textures) == 1
    text = (tmp_path / "r.yaml").read_text()
    assert "uv_rotation_degrees: 30.0\n" in text            # the shortest exact degrees
    assert "uv_rotation_degrees: 180.0\n" in text


def test_an_angle_no_degrees_reach_comes_back_within_one_ulp(tmp_path):
    theta = 7 * math.pi / 3          # no double d has math.radians(d) == theta
    assert all(math.radians(math.nextafter(math.degrees(theta), 0) + k * 2 ** -44) != theta
               for k in range(-8, 9))
    s = lx.Scene()
    s.add(lx.primitives.plane(), lx.Material(uv_rotation=theta), name="n")
    s.to_file(tmp_path / "r.yaml")
    back = lx.Scene.from_file(tmp_path / "r.yaml").root.children[0].material.uv_rotation
    assert abs(back - theta) == math.ulp(theta)


def test_textures_without_a_source(tmp_path):
    rng = np.random.default_rng(5)
    small = lx.Texture(rng.random((4, 8, 4)), name="noise")          # 32 texels, float, alpha
    grey = lx.Texture(rng.integers(0, 256, (16, 16), dtype=np.uint8))  # 256: still inline
    big8 = lx.Texture(rng.integers(0, 256, (20, 30, 4), dtype=np.uint8), name="big/one")
    big8rgb = lx.Texture(rng.integers(0, 256, (17, 17, 3), dtype=np.uint8), name="big_one")
    s = lx.Scene()
    for k, tex in enumerate((small, grey, big8, big8rgb, small)):
        s.add(lx.primitives.plane(), lx.Material(texture=tex), name=f"n{k}")
    path = tmp_path / "src.yaml"
    s.to_file(path)
    # the two big ones as PNGs named after the scene and the texture (made safe, unique)
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "src.big_one.png", "src.big_one_2.png", "src.yaml"]
    text = path.read_text()
    assert "file: src.big_one.png" in text and "file: src.big_one_2.png" in text
    assert text.count("pixels:") == 2
    doc = yaml.safe_load(text)
    assert doc["textures"]["texture"]["pixels"][0][0] == grey.levels[0][15, 0, 0]   # one number
    assert len(doc["textures"]["noise"]["pixels"][0][0]) == 4                     # RGBA
    t = lx.Scene.from_file(path)
    assert_same_textured_scene(s, t)                     # exact: inline floats, 8-bit PNGs
    names = [m.texture.name for _, _, m in t.nodes()]
    assert names == ["noise", "texture", "big/one", "big_one", "noise"]   # None -> "texture"
    m = [m for _, _, m in t.nodes()]
    assert m[0].texture is m[4].texture
    with Image.open(tmp_path / "src.big_one.png") as img:
        assert (img.mode, img.size) == ("RGBA", (30, 20))
    with Image.open(tmp_path / "src.big_one_2.png") as img:
        assert (img.mode, img.size) == ("RGB", (17, 17))
    # saving the reloaded scene references the PNGs instead of writing new ones
    t.to_file(tmp_path / "again.yaml")
    assert "file: src.big_one.png" in (tmp_path / "again.yaml").read_text()
    assert not list(tmp_path.glob("again.*.png"))


def test_a_big_float_texture_is_saved_as_8_bit(tmp_path):
    rng = np.random.default_rng(9)
    image = rng.random((20, 20, 4))
    image[0, 0, 3], image[0, 1, 3] = 0.4990, 0.5
    s = lx.Scene()
    s.add(lx.primitives.plane(), lx.Material(texture=lx.Texture(image, name="f")), name="n")
    s.to_file(tmp_path / "f.yaml")
    tex = lx.Scene.from_file(tmp_path / "f.yaml").root.children[0].material.texture
    quantised = np.round(image * 255).astype(np.float32) / np.float32(255)
    np.testing.assert_array_equal(level0(tex), quantised[::-1])
    got = level0(tex)[::-1]
    assert got[0, 0, 3] < 0.5 <= got[0, 1, 3]                 # the alpha test is unchanged


def test_to_file_refuses_a_texture_that_is_not_one(tmp_path):
    s = lx.Scene()
    m = lx.Material()
    m.texture = "wood.png"
    s.add(lx.primitives.plane(), m)
    with pytest.raises(lx.LuxelError, match="is a str, not a luxel Texture"):
        s.to_file(tmp_path / "x.yaml")
    assert not list(tmp_path.iterdir())


# ------------------------------------------------------------------ Spot

def test_spot_with_its_texture_renders(tmp_path):
    text = f"""\
        camera: {{eye: [0, 0.4, 2.6], target: [0, 0.1, 0], fovy_degrees: 40}}
        ambient: 0.3
        lights:
          - {{type: directional, direction: [-1, -1, -1]}}
        textures:
          spot: {{file: {os.path.relpath(SPOT_TEXTURE, tmp_path)}}}
        materials:
          cow: {{diffuse: 1, texture: spot}}
        meshes:
          spot: {{file: {os.path.relpath(SPOT_MESH, tmp_path)}}}
        nodes:
          - name: spot
            mesh: spot
            material: cow
            transforms: [rotate: {{axis: y, degrees: 150}}]
        """
    s = load(tmp_path, text)
    tex = materials(s)["spot"].texture
    assert (tex.name, tex.width, tex.height) == ("spot", 1024, 1024)
    assert os.path.samefile(tex.source["file"], SPOT_TEXTURE)
    frame = lx.render(s, s.cameras["default"], width=48, height=48)
    color = np.asarray(frame.color)
    assert color.shape[:2] == (48, 48) and np.isfinite(color).all()
    covered = np.asarray(frame.face_id) >= 0
    assert covered.sum() > 200                                 # the cow fills part of the view
    assert color[covered].std(axis=0).max() > 0.02
    plain = lx.Scene.from_file(write(tmp_path, text.replace(", texture: spot", ""),
                                     "plain.yaml"))
    untextured = np.asarray(lx.render(plain, plain.cameras["default"], 48, 48).color)
    assert np.abs(color - untextured)[covered].max() > 0.2     # the texture shows
    # and the round trip keeps the relative path working from another folder
    other = tmp_path / "elsewhere"
    other.mkdir()
    s.to_file(other / "spot.yaml")
    assert f"file: {os.path.relpath(SPOT_TEXTURE, other)}" in (other / "spot.yaml").read_text()
    again = lx.Scene.from_file(other / "spot.yaml")
    assert_same_textured_scene(s, again)
