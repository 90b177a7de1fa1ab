"""Large scene files: long arrays of numbers are read without a YAML node per number
(files._Arrays), with the same result and the same errors, at the same line and column, as
YAML itself gives; a size limit; nesting limits checked before libyaml could crash."""

import time

import numpy as np
import pytest

import luxel as lx
from luxel.scene import files


def slow(monkeypatch):
    """Read every file through YAML alone (no array is long enough to be cut out)."""
    monkeypatch.setattr(files._Arrays, "MIN_CHARS", 10**12)
    monkeypatch.setattr(files._Arrays, "MIN_ROWS", 10**12)


def mesh_text(n, style, faces_style=None, bad=None):
    rng = np.random.default_rng(5)
    pos = rng.random((n, 3)).round(4)
    faces = rng.integers(0, n, (n, 3))
    rows = [f"[{a:g}, {b:g}, {c:g}]" for a, b, c in pos]
    frows = [f"[{a}, {b}, {c}]" for a, b, c in faces]
    if bad is not None:
        field, i, j, value = bad
        target = rows if field == "positions" else frows
        parts = target[i][1:-1].split(", ")
        parts[j] = value
        target[i] = "[" + ", ".join(parts) + "]"

    def block(key, items, style):
        if style == "flow":
            return f"    {key}: [\n      " + ",\n      ".join(items) + "]\n"
        return f"    {key}:\n" + "".join(f"    - {r}\n" for r in items)

    return ("camera: {eye: [0, 0, 5], target: [0, 0, 0]}\nmeshes:\n  m:\n"
            + block("positions", rows, style) + block("faces", frows, faces_style or style)
            + "nodes: [{mesh: m}]\n")


def load(tmp_path, text, name="s.yaml"):
    (tmp_path / name).write_text(text)
    return lx.Scene.from_file(tmp_path / name)


def error(tmp_path, text):
    (tmp_path / "s.yaml").write_text(text)
    with pytest.raises(lx.LuxelError) as err:
        lx.Scene.from_file(tmp_path / "s.yaml")
    return str(err.value).split("s.yaml:", 1)[1]


@pytest.mark.parametrize("style, faces_style", [("flow", None), ("block", None),
                                                ("flow", "block")])
def test_long_arrays_load_as_yaml_reads_them(tmp_path, monkeypatch, style, faces_style):
    text = mesh_text(500, style, faces_style)
    assert len(files._Arrays(text).cut()) < 400            # both arrays were cut out
    fast = load(tmp_path, text).nodes()[0][0].mesh
    slow(monkeypatch)
    reference = load(tmp_path, text).nodes()[0][0].mesh
    assert np.array_equal(fast.positions, reference.positions)
    assert np.array_equal(fast.faces, reference.faces)
    assert np.array_equal(fast.normals, reference.normals)


BAD = [("positions", 123, 1, "x"), ("positions", 7, 2, "1e999"), ("faces", 300, 0, "-1"),
       ("faces", 41, 2, "2.5"), ("faces", 250, 1, "99999999999999999999999"),
       ("positions", 0, 0, "010"), ("positions", 499, 2, "-.5")]


def outcome(tmp_path, text):
    """("ok", positions, faces) or ("error", message) of loading ``text``."""
    (tmp_path / "s.yaml").write_text(text)
    try:
        mesh = lx.Scene.from_file(tmp_path / "s.yaml").nodes()[0][0].mesh
    except lx.LuxelError as e:
        return ("error", str(e))
    return ("ok", mesh.positions.tolist(), mesh.faces.tolist())


@pytest.mark.parametrize("style", ["flow", "block"])
@pytest.mark.parametrize("bad", BAD, ids=[f"{b[0]}-{b[3]}" for b in BAD])
def test_odd_numbers_in_long_arrays_read_as_yaml_reads_them(tmp_path, monkeypatch, style, bad):
    """The same mesh, or the same message at the same line and column, as when YAML reads
    every number (YAML 1.1 reads 010 as 8 and -.5 as a string)."""
    text = mesh_text(500, style, bad=bad)
    fast = outcome(tmp_path, text)
    slow(monkeypatch)
    assert fast == outcome(tmp_path, text)
    if bad[3] != "010":
        assert fast[0] == "error" and f"meshes.m.{bad[0]}[{bad[1]}]" in fast[1]


@pytest.mark.parametrize("wrap", ['note: "{}"', "note: |\n  {}", "# {}", "? {}\n: 1"])
def test_an_array_that_is_not_a_value_is_left_to_yaml(tmp_path, monkeypatch, wrap):
    """In a quoted or block scalar, a comment or a key, the numbers are text, not an array."""
    numbers = "[" + ", ".join(str(i) for i in range(1000)) + "]"
    text = wrap.format(numbers) + "\n"
    (tmp_path / "s.yaml").write_text(text)
    try:
        fast = ("ok", lx.Scene.from_file(tmp_path / "s.yaml"))
    except lx.LuxelError as e:
        fast = ("error", str(e))
    slow(monkeypatch)
    try:
        reference = ("ok", lx.Scene.from_file(tmp_path / "s.yaml"))
    except lx.LuxelError as e:
        reference = ("error", str(e))
    assert fast[0] == reference[0]
    if fast[0] == "error":
        assert fast[1] == reference[1]


def test_a_large_inline_mesh_loads_quickly(tmp_path):
    """The issue's 7.4 MB mesh took 12.5 s; it asks for 7 MB in under 2 s. This 7.1 MB one
    loads in 1.3-1.7 s on 2 cores at load 9-10; the bound is twice the issue's, for a
    busier CI machine."""
    text = mesh_text(117_000, "flow")
    assert len(text) > 7_000_000
    start = time.perf_counter()
    scene = load(tmp_path, text)
    seconds = time.perf_counter() - start
    assert scene.nodes()[0][0].mesh.triangle_count == 117_000
    assert seconds < 4, seconds


def test_a_large_file_with_an_unknown_key_is_refused_quickly(tmp_path):
    """The issue: a 10 MB file is rejected in under 5 s (here 1.3-1.5 s at load 9-10)."""
    rows = "".join(f"  - [{i}.5, 0.25, 0.125]\n" for i in range(362_000))
    assert len(rows) > 10_000_000
    start = time.perf_counter()
    assert error(tmp_path, "bogus:\n" + rows).startswith("1:1: bogus: unknown key 'bogus'")
    assert time.perf_counter() - start < 5


def test_size_limit(tmp_path, monkeypatch):
    (tmp_path / "s.yaml").write_text("ambient: 0.5\n" + "# padding\n" * 100)
    with pytest.raises(lx.LuxelError, match=r"1,013 bytes, more than the limit of 1,000"):
        files.load_scene(tmp_path / "s.yaml", max_bytes=1000)
    monkeypatch.setenv("LUXEL_MAX_SCENE_BYTES", "1000")
    with pytest.raises(lx.LuxelError, match="LUXEL_MAX_SCENE_BYTES"):
        lx.Scene.from_file(tmp_path / "s.yaml")
    monkeypatch.setenv("LUXEL_MAX_SCENE_BYTES", "2000")
    assert lx.Scene.from_file(tmp_path / "s.yaml").ambient[0] == 0.5


@pytest.mark.parametrize("text, where, what", [
    ("a: " + "[" * 300 + "]" * 300 + "\n", "1:204", "nested more than 200 levels"),
    ("- " * 300 + "1\n", "1:1", "nested '-' or '?' entries"),
    ("a:\n" + " " * 2500 + "b: 1\n", "2:1", "indented more than 2000"),
    ("".join(" " * i + "-\n" for i in range(150)) + " " * 150 + "[" * 100 + "]" * 100 + "\n",
     None, "nested more than 200 levels deep"),          # found while converting
])
def test_deep_nesting_is_refused_before_parsing(tmp_path, text, where, what):
    message = error(tmp_path, text)
    assert what in message and "\n" not in message
    if where:
        assert message.startswith(where + ":")


def test_a_syntax_error_is_at_the_opening_bracket(tmp_path):
    assert error(tmp_path, "camera: [1, 2\n").startswith(
        "1:9: (document): not valid YAML: this flow sequence is never closed")
    assert error(tmp_path, "ambient: 'abc\n").startswith("1:10: (document): not valid YAML:")
