"""Mesh import (luxel.geometry.io / Mesh.load) and Mesh.source.

The small real models ship with luxel (luxel.data); the others are read where they
live, in shared/data beside the repository, and their tests skip when it is absent. The
synthetic files are written into tmp_path.
"""

from __future__ import annotations

import base64
import json
import os
import re
import time
from pathlib import Path

import numpy as np
import pytest

import luxel as lx
from luxel.errors import LuxelError
from luxel.geometry import io as mesh_io
from luxel.geometry import primitives

import trimesh  # a hard dependency (pyproject): fail loudly if missing
from helpers.data import DATA, needs_data




# ------------------------------------------------------------------ helpers
def assert_unit_normals(mesh):
    length = np.linalg.norm(mesh.normals, axis=1)
    np.testing.assert_allclose(length, 1.0, atol=1e-12)


def signed_volume(mesh) -> float:
    p = mesh.positions[mesh.faces]
    return float(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0)


def assert_outward(mesh, min_agreement=1.0):
    """Closed mesh: faces wind outward (positive volume) and vertex normals
    point the same way as the faces they belong to."""
    assert signed_volume(mesh) > 0.0
    corner_mean = mesh.normals[mesh.faces].mean(axis=1)
    agree = np.einsum("ij,ij->i", mesh.face_normals, corner_mean) > 0.0
    assert agree.mean() >= min_agreement


def one_line_error(excinfo) -> str:
    msg = str(excinfo.value)
    assert "\n" not in msg and msg.strip() == msg and msg
    assert excinfo.value.__cause__ is None            # no chained trimesh/numpy traceback
    assert excinfo.value.__suppress_context__ or excinfo.value.__context__ is None
    return msg


def parse_obj_corners(path: Path):
    """Independent reading of an all-triangle OBJ: v, vt, vn arrays and the
    per-corner (v, vt, vn) indices, 0-based (-1 where absent)."""
    v, vt, vn, corners = [], [], [], []
    for line in path.read_text().splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            v.append([float(x) for x in parts[1:4]])
        elif parts[0] == "vt":
            vt.append([float(x) for x in parts[1:3]])
        elif parts[0] == "vn":
            vn.append([float(x) for x in parts[1:4]])
        elif parts[0] == "f":
            assert len(parts) == 4
            face = []
            for c in parts[1:]:
                idx = (c.split("/") + ["", ""])[:3]
                face.append([int(i) - 1 if i else -1 for i in idx])
            corners.append(face)
    return np.array(v), np.array(vt), np.array(vn), np.array(corners)


def sorted_rows(a: np.ndarray) -> np.ndarray:
    return a[np.lexsort(a.T[::-1])]


# ---------------------------------------------------------------- real files
def test_bunny_res4_ply():
    path = lx.data.path("bun_zipper_res4.ply")                  # ships with luxel
    m = lx.Mesh.load(path)
    assert m.triangle_count == 948
    assert m.vertex_count == 453
    assert m.uvs is None
    assert m.name == "bun_zipper_res4"
    assert m.source == {"file": str(path)}
    assert_unit_normals(m)
    np.testing.assert_allclose(m.bounds, [[-0.0931466, 0.0336204, -0.056644],
                                          [0.0581591, 0.181897, 0.0578008]], atol=1e-6)
    # Stanford's crude decimation: 40 duplicate triangles, 70 non-manifold
    # edges; the loader keeps them all (process=False).
    assert signed_volume(m) > 0.0


def test_teapot_obj():
    m = lx.Mesh.load(str(lx.data.path("teapot.obj")))
    assert (m.triangle_count, m.vertex_count) == (6320, 3644)
    assert m.uvs is None
    assert_unit_normals(m)
    np.testing.assert_allclose(m.bounds, [[-3, 0, -2], [3.434, 3.15, 2]], atol=1e-12)


@needs_data
def test_suzanne_quads_triangulated_and_file_normals_used():
    path = DATA / "suzanne" / "suzanne.obj"
    m = lx.Mesh.load(path)
    assert m.triangle_count == 968                      # 468 quads x 2 + 32 triangles
    assert m.vertex_count == 507
    assert_unit_normals(m)
    # Every vertex carries the file's vn for its position (f v//vn), not a
    # computed normal.
    text = path.read_text().splitlines()
    v = np.array([[float(x) for x in ln.split()[1:4]] for ln in text if ln.startswith("v ")])
    vn = np.array([[float(x) for x in ln.split()[1:4]] for ln in text if ln.startswith("vn ")])
    vn /= np.linalg.norm(vn, axis=1, keepdims=True)
    by_position = {}
    for p, n in zip(map(tuple, v), vn):
        by_position.setdefault(p, []).append(n)
    for p, n in zip(map(tuple, m.positions), m.normals):
        assert any(np.allclose(n, c, atol=1e-12) for c in by_position[p])
    computed = lx.Mesh(m.positions, m.faces).normals
    assert np.abs(computed - m.normals).max() > 1e-3   # so they are not ours
    # Not closed (42 boundary edges), but the file's normals agree with the
    # winding on nearly every face.
    assert_outward(m, min_agreement=0.99)


def test_spot_uvs_and_faces_consistent():
    path = lx.data.path("spot_triangulated.obj")
    m = lx.Mesh.load(path)
    assert m.triangle_count == 5856
    assert m.vertex_count == 3225                       # split at UV seams (2,930 positions)
    assert m.uvs is not None and m.uvs.shape == (3225, 2)
    # The file's UVs are the unit square except four vt rows that stray just
    # outside it (u down to -0.0522, v up to 1.00065); they are kept as stored.
    inside = ((m.uvs >= 0.0) & (m.uvs <= 1.0)).all(axis=1)
    assert (~inside).sum() == 4
    assert m.uvs.min() > -0.06 and m.uvs.max() < 1.001
    # Faces stay consistent after the split: every triangle has exactly the
    # file's positions and UVs at its corners, in the file's corner order.
    v, vt, _, corners = parse_obj_corners(path)
    file_rows = np.hstack([v[corners[:, :, 0]].reshape(-1, 9), vt[corners[:, :, 1]].reshape(-1, 6)])
    ours = np.hstack([m.positions[m.faces].reshape(-1, 9), m.uvs[m.faces].reshape(-1, 6)])
    np.testing.assert_array_equal(sorted_rows(ours), sorted_rows(file_rows))
    # Closed genus-0 mesh with computed normals: outward.
    assert_unit_normals(m)
    assert_outward(m)


@needs_data
def test_cube_obj_v_vt_vn():
    path = DATA / "cube" / "cube.obj"
    m = lx.Mesh.load(path)
    assert (m.triangle_count, m.vertex_count) == (48, 54)
    v, vt, vn, corners = parse_obj_corners(path)
    assert (corners >= 0).all()
    vn = vn / np.linalg.norm(vn, axis=1, keepdims=True)
    file_rows = np.hstack([v[corners[:, :, 0]].reshape(-1, 9), vt[corners[:, :, 1]].reshape(-1, 6),
                           vn[corners[:, :, 2]].reshape(-1, 9)])
    ours = np.hstack([m.positions[m.faces].reshape(-1, 9), m.uvs[m.faces].reshape(-1, 6),
                      m.normals[m.faces].reshape(-1, 9)])
    np.testing.assert_allclose(sorted_rows(ours), sorted_rows(file_rows), atol=1e-15)
    assert ((m.uvs >= 0) & (m.uvs <= 1)).all()
    # Flat file normals: axis-aligned, outward.
    assert_unit_normals(m)
    assert (np.abs(m.normals).max(axis=1) == 1.0).all()
    assert (np.einsum("ij,ij->i", m.normals, m.positions) > 0).all()
    assert_outward(m)


@needs_data
def test_dragon_loads_fast_with_computed_normals():
    path = DATA / "dragon" / "dragon_vrip.ply"
    start = time.perf_counter()
    m = lx.Mesh.load(path)
    elapsed = time.perf_counter() - start
    print(f"dragon: {m.triangle_count} triangles loaded in {elapsed:.2f} s")
    assert m.triangle_count == 871_414
    assert m.vertex_count == 437_645
    assert elapsed < 30.0
    assert_unit_normals(m)
    np.testing.assert_allclose(m.bounds, [[-0.108324, 0.0527295, -0.0504143],
                                          [0.0965662, 0.197173, 0.0412075]], atol=1e-6)
    # 4,270 boundary edges and 108 zero-area faces, but the winding is outward.
    assert signed_volume(m) > 0.0
    assert_outward(m, min_agreement=0.999)


# ------------------------------------------------------- files written here
def _box():
    return trimesh.creation.box(extents=(2.0, 2.0, 2.0))


def test_stl_binary_and_ascii(tmp_path):
    box = _box()
    for kind in ("stl", "stl_ascii"):
        path = tmp_path / f"box_{kind}.stl"
        box.export(path, file_type=kind)
        m = lx.Mesh.load(path)
        assert m.triangle_count == 12
        assert m.vertex_count == 36                    # STL is a triangle soup
        assert m.name == f"box_{kind}"
        assert_unit_normals(m)
        # computed per-vertex normals of an unshared soup = flat face normals
        np.testing.assert_allclose(m.normals[m.faces],
                                   np.broadcast_to(m.face_normals[:, None], (12, 3, 3)),
                                   atol=1e-12)
        assert_outward(m)


def test_off_with_quads(tmp_path):
    corners = [(x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    text = "OFF\n8 6 0\n" + "".join(f"{x} {y} {z}\n" for x, y, z in corners)
    text += "".join("4 " + " ".join(map(str, q)) + "\n" for q in quads)
    path = tmp_path / "cube.off"
    path.write_text(text)
    m = lx.Mesh.load(path)
    assert (m.triangle_count, m.vertex_count) == (12, 8)
    np.testing.assert_array_equal(m.positions, corners)
    assert_unit_normals(m)
    # shared corners: each area-weighted normal points into its corner's octant
    # (not exactly along the diagonal: a face counts twice at the corners its
    # split diagonal joins)
    assert (np.sign(m.normals) == np.sign(m.positions)).all()
    assert_outward(m)


def test_ply_file_normals_used_and_bad_ones_replaced(tmp_path):
    header = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
              "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
              "element face 2\nproperty list uchar int vertex_indices\nend_header\n")
    verts = ("0 0 0 0 0 2\n1 0 0 0 1 1\n1 1 0 0 0 0\n0 1 0 1 0 1\n")
    path = tmp_path / "quad.ply"
    path.write_text(header + verts + "3 0 1 2\n3 0 2 3\n")
    m = lx.Mesh.load(path)
    s = np.sqrt(0.5)
    np.testing.assert_allclose(m.normals, [[0, 0, 1], [0, s, s], [0, 0, 1], [s, 0, s]],
                               atol=1e-7)                # vertex 2's zero normal: computed (+z)


def test_multi_object_obj_concatenated(tmp_path):
    path = tmp_path / "two.obj"
    path.write_text(
        "o first\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n"
        "o second\nv 5 0 0\nv 6 0 0\nv 6 1 0\nv 5 1 0\nusemtl blue\nf 4 5 6 7\n"
    )
    m = lx.Mesh.load(path)
    assert m.triangle_count == 3
    assert m.vertex_count == 7
    tris = sorted_rows(m.positions[m.faces].reshape(-1, 9))
    expected = np.array([[0, 0, 0, 1, 0, 0, 0, 1, 0], [5, 0, 0, 6, 0, 0, 6, 1, 0],
                         [6, 1, 0, 5, 1, 0, 5, 0, 0]], dtype=float)
    # corner order within a triangle may start anywhere; compare as sets of corners
    assert {frozenset(map(tuple, t.reshape(3, 3))) for t in tris} == \
        {frozenset(map(tuple, t.reshape(3, 3))) for t in expected}
    np.testing.assert_allclose(m.normals, np.tile([0.0, 0.0, 1.0], (7, 1)))


def test_obj_vn_renormalised_and_uppercase_extension(tmp_path):
    path = tmp_path / "TRI.OBJ"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 3\nvn 0 0 0.5\nvn 0 4 3\n"
                    "f 1//1 2//2 3//3\n")
    m = lx.Mesh.load(path)
    np.testing.assert_allclose(m.normals[np.argsort(m.positions[:, 0] + 2 * m.positions[:, 1])],
                               [[0, 0, 1], [0, 0, 1], [0, 0.8, 0.6]], atol=1e-12)
    assert m.name == "TRI"


def _gltf_quad(buffer_uri: str | None = None):
    """A hand-written glTF 2.0 document: one quad mesh (with normals, UVs in
    glTF's top-left convention and a material) used by four nodes."""
    pos = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    nrm = np.tile(np.array([0, 0, 1], np.float32), (4, 1))
    uv_gltf = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32)   # v down from the top
    idx = np.array([0, 1, 2, 0, 2, 3], np.uint16)
    blob = pos.tobytes() + nrm.tobytes() + uv_gltf.tobytes() + idx.tobytes()
    views = [(0, 48), (48, 48), (96, 32), (128, 12)]
    c = np.sqrt(0.5)
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 3]}],
        "nodes": [
            {"mesh": 0, "translation": [10, 0, 0]},
            {"children": [2], "scale": [2, 2, 2]},
            {"mesh": 0, "rotation": [0, c, 0, c]},           # 90 degrees about +y
            {"mesh": 0, "scale": [-1, 1, 1], "translation": [0, 0, 5]},  # a mirror
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                                    "indices": 3, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1]}}],
        "buffers": [{"byteLength": len(blob),
                     "uri": buffer_uri or "data:application/octet-stream;base64,"
                     + base64.b64encode(blob).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": o, "byteLength": n} for o, n in views],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
        ],
    }
    return doc, blob


def test_gltf_scene_graph_normals_and_uv_convention(tmp_path):
    doc, _ = _gltf_quad()
    path = tmp_path / "quads.gltf"
    path.write_text(json.dumps(doc))
    m = lx.Mesh.load(path)
    assert m.triangle_count == 6 and m.vertex_count == 12
    assert m.source == {"file": str(path)} and m.name == "quads"
    # glTF's v (from the top) becomes luxel's v = 1 - v (from the bottom row),
    # so here each vertex has uv == its unit-quad (x, y).
    q = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    expected = {
        "translated": (q + [10, 0, 0], [0, 0, 1]),
        "scaled, rotated": (2 * np.stack([q[:, 2], q[:, 1], -q[:, 0]], 1), [1, 0, 0]),
        "mirrored": (q * [-1, 1, 1] + [0, 0, 5], [0, 0, 1]),
    }
    uv = q[:, :2]
    for label, (positions, normal) in expected.items():
        hit = [k for k in range(0, 12, 4) if np.allclose(m.positions[k:k + 4], positions, atol=1e-6)]
        assert len(hit) == 1, label
        k = hit[0]
        np.testing.assert_allclose(m.normals[k:k + 4], np.tile(normal, (4, 1)), atol=1e-6)
        np.testing.assert_allclose(m.uvs[k:k + 4], uv, atol=1e-7)
    # every face still winds the way its normals point (the mirror reversed it)
    agree = np.einsum("ij,ij->i", m.face_normals, m.normals[m.faces].mean(axis=1))
    assert (agree > 0.99).all()


def test_gltf_external_buffer_and_missing_buffer(tmp_path):
    doc, blob = _gltf_quad(buffer_uri="quad.bin")
    path = tmp_path / "ext.gltf"
    path.write_text(json.dumps(doc))
    (tmp_path / "quad.bin").write_bytes(blob)
    assert lx.Mesh.load(path).triangle_count == 6
    (tmp_path / "quad.bin").unlink()
    with pytest.raises(LuxelError, match=r"ext\.gltf: not a valid glTF file \(.*quad\.bin"):
        lx.Mesh.load(path)


def test_glb_exported_by_trimesh(tmp_path):
    ico = trimesh.creation.icosphere(subdivisions=2, radius=1.5)
    path = tmp_path / "ball.glb"
    path.write_bytes(ico.export(file_type="glb"))
    m = lx.Mesh.load(path)
    assert m.triangle_count == 320
    np.testing.assert_allclose(np.linalg.norm(m.positions, axis=1), 1.5, atol=1e-6)
    assert_unit_normals(m)
    assert_outward(m)
    np.testing.assert_allclose(np.einsum("ij,ij->i", m.normals, m.positions / 1.5), 1.0,
                               atol=0.02)


def test_glb_uv_round_trip(tmp_path):
    from PIL import Image

    box = trimesh.creation.box()
    box = trimesh.Trimesh(box.vertices, box.faces, process=False)
    uv = np.column_stack([np.linspace(0, 1, len(box.vertices)),
                          np.linspace(0.1, 0.3, len(box.vertices))])
    box.visual = trimesh.visual.TextureVisuals(uv=uv, image=Image.new("RGB", (4, 4)))
    path = tmp_path / "tex.glb"
    path.write_bytes(box.export(file_type="glb"))
    m = lx.Mesh.load(path)
    order = np.lexsort(m.positions.T[::-1])
    expected = np.lexsort(box.vertices.T[::-1])
    np.testing.assert_allclose(m.uvs[order], uv[expected], atol=1e-6)


def test_path_as_given_and_reload(tmp_path, monkeypatch):
    path = tmp_path / "tri.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    monkeypatch.chdir(tmp_path)
    m = lx.Mesh.load("tri.obj")
    assert m.source == {"file": "tri.obj"}
    assert mesh_io.load_mesh(Path("tri.obj")).source == {"file": "tri.obj"}
    again = lx.Mesh.load(m.source["file"])
    np.testing.assert_array_equal(again.positions, m.positions)
    assert m.transformed(np.eye(4)).source is None


# ------------------------------------------------------------------- errors
def test_missing_file(tmp_path):
    path = tmp_path / "nope.obj"
    with pytest.raises(LuxelError, match=r"nope\.obj: no such file$") as e:
        lx.Mesh.load(path)
    assert one_line_error(e) == f"{path}: no such file"


def test_directory(tmp_path):
    d = tmp_path / "models.obj"
    d.mkdir()
    with pytest.raises(LuxelError, match="is a directory") as e:
        lx.Mesh.load(d)
    one_line_error(e)


def test_unknown_extension(tmp_path):
    path = tmp_path / "cloud.xyz"
    path.write_text("0 0 0\n")
    with pytest.raises(LuxelError) as e:
        lx.Mesh.load(path)
    assert one_line_error(e) == (
        f"{path}: unsupported mesh format '.xyz' "
        "(supported: .obj, .ply, .stl, .off, .gltf, .glb)"
    )
    bare = tmp_path / "mesh"
    bare.write_text("0 0 0\n")
    with pytest.raises(LuxelError, match=r"unsupported mesh format \(no file extension") as e:
        lx.Mesh.load(bare)
    one_line_error(e)


@pytest.mark.parametrize("name, content, fmt", [
    ("junk.ply", b"hello world\nthis is not a mesh\n", "PLY"),
    ("junk.off", b"hello world\nthis is not a mesh\n", "OFF"),
    ("junk.glb", bytes(range(256)) * 2, "GLB"),
    ("junk.gltf", b"{ not json", "glTF"),
    ("junk2.gltf", b"\xff\xfe\x00garbage", "glTF"),
    ("trunc.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 100\n"
                  b"property float x\nproperty float y\nproperty float z\nend_header\n\x00\x01", "PLY"),
])
def test_garbage_content(tmp_path, name, content, fmt):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(LuxelError, match=rf"^{re.escape(str(path))}: not a valid {fmt} file \(.+\)$") as e:
        lx.Mesh.load(path)
    one_line_error(e)


@pytest.mark.parametrize("name, content", [
    ("empty.obj", b""),
    ("blank.obj", b"# only a comment\n\n"),
    ("junk.obj", b"hello world\nthis is not a mesh\n"),     # OBJ ignores unknown lines
    ("points.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
    ("edge.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n"),
    ("empty.stl", b""),
    ("zero.off", b"OFF\n0 0 0\n"),
])
def test_no_triangles(tmp_path, name, content):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(LuxelError, match=rf"^{re.escape(str(path))}: contains no triangles") as e:
        lx.Mesh.load(path)
    one_line_error(e)


@pytest.mark.parametrize("name, content", [
    ("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n"),
    ("inf.off", "OFF\n3 1 0\n0 0 0\ninf 0 0\n1 1 0\n3 0 1 2\n"),
])
def test_non_finite_vertex(tmp_path, name, content):
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(LuxelError, match=rf"^{re.escape(str(path))}: positions\[\d\] is not finite") as e:
        lx.Mesh.load(path)
    one_line_error(e)


@pytest.mark.parametrize("name, content, pattern", [
    ("oor.ply",
     "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
     "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
     "0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n",
     r"faces\[0\] refers to vertex 5, but there are only 3 vertices"),
    ("oor.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n",
     r"not a valid OBJ file \(a face refers to vertex 7, but there are only 3 vertices\)"),
    ("oor.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n1 1 0\n3 0 1 9\n",
     r"not a valid OFF file \(.*face index outside the range"),
])
def test_out_of_range_index(tmp_path, name, content, pattern):
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(LuxelError, match=rf"^{re.escape(str(path))}: {pattern}") as e:
        lx.Mesh.load(path)
    one_line_error(e)


def test_bad_path_type():
    with pytest.raises(LuxelError, match="path must be a str or os.PathLike") as e:
        lx.Mesh.load(42)
    one_line_error(e)


# ------------------------------------------------------------- Mesh.source
def test_source_of_arrays_and_transformed():
    m = lx.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    assert m.source is None
    src = {"file": "a.obj"}
    m = lx.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], None, None, "tri", src)
    assert m.source == src and m.source is not src
    assert m.transformed(np.eye(4)).source is None
    with pytest.raises(LuxelError, match="source must be a dict or None"):
        lx.Mesh([[0, 0, 0]], [], source="a.obj")


@pytest.mark.parametrize("make, kwargs, expected", [
    (primitives.sphere, {}, {"primitive": "sphere", "radius": 1.0, "slices": 32, "stacks": 16}),
    (primitives.sphere, {"radius": 2, "slices": 8, "stacks": 4},
     {"primitive": "sphere", "radius": 2.0, "slices": 8, "stacks": 4}),
    (primitives.cube, {}, {"primitive": "cube", "size": 2.0}),
    (primitives.cube, {"size": 0.5}, {"primitive": "cube", "size": 0.5}),
    (primitives.plane, {}, {"primitive": "plane", "width": 2.0, "depth": 2.0, "segments": 1}),
    (primitives.cylinder, {"caps": False},
     {"primitive": "cylinder", "radius": 1.0, "height": 2.0, "slices": 32, "caps": False}),
    (primitives.cone, {"radius": 0.5},
     {"primitive": "cone", "radius": 0.5, "height": 2.0, "slices": 32, "caps": True}),
    (primitives.torus, {},
     {"primitive": "torus", "major_radius": 1.0, "minor_radius": 0.25,
      "major_segments": 48, "minor_segments": 24}),
])
def test_primitive_source(make, kwargs, expected):
    m = make(**kwargs)
    assert m.source == expected
    assert all(type(v) in (str, int, float, bool) for v in m.source.values())
    # the source rebuilds the same mesh
    params = {k: v for k, v in m.source.items() if k != "primitive"}
    again = getattr(primitives, m.source["primitive"])(**params)
    np.testing.assert_array_equal(again.positions, m.positions)
    np.testing.assert_array_equal(again.faces, m.faces)


# ------------------------------------------------- files as users have them
def _polygon_area(points):
    """Area of a planar polygon (n, 3) from Newell's normal: |sum p_i x p_i+1| / 2."""
    return float(np.linalg.norm(np.cross(points, np.roll(points, -1, axis=0)).sum(axis=0)) / 2)


def _cross(mesh):
    p = mesh.positions[mesh.faces]
    return np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])


# An arrow-shaped concave heptagon in the plane z = 0 (a fan from corner 0 leaves it),
# and the same one tilted out of the xy plane, so the ear clipping is in its own plane.
ARROW = np.array([[0, 0, 0], [4, 0, 0], [4, 3, 0], [2, 1, 0], [1, 3, 0], [0.5, 1, 0],
                  [0, 3, 0]], dtype=float)


def _tilted(points):
    R = lx.transforms.rotate(0.7, (1, 2, 0.5))[:3, :3]
    return points @ R.T + (1.0, -2.0, 0.5)


def _inside(polygon, points):
    """Even-odd rule: which 2D `points` (m, 2) lie inside `polygon` (n, 2)."""
    a, b = polygon, np.roll(polygon, -1, axis=0)
    x, y = points[:, :1], points[:, 1:]
    crosses = ((a[:, 1] > y) != (b[:, 1] > y)) & (
        x < a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1] + 1e-300))
    return crosses.sum(axis=1) % 2 == 1


def _ngon_files(tmp_path, points):
    """The polygon and a triangle over three more vertices, as OBJ, OFF, ASCII and binary
    PLY; then the polygon alone (a PLY of n-gons only is read by another path)."""
    import struct
    n = len(points)
    points = np.vstack([points, [[10, 10, 10], [11, 10, 10], [10, 11, 10]]])
    poly = " ".join(str(i) for i in range(n))
    coords = "".join(f"{x:.17g} {y:.17g} {z:.17g}\n" for x, y, z in points)
    files = []
    for alone in (False, True):
        tag, faces = ("_alone", 1) if alone else ("", 2)
        tri = "" if alone else f"3 {n} {n + 1} {n + 2}\n"
        obj = tmp_path / f"ngon{tag}.obj"
        obj.write_text("".join("v " + line for line in coords.splitlines(True))
                       + "f " + " ".join(str(i + 1) for i in range(n)) + "\n"
                       + ("" if alone else f"f {n + 1} {n + 2} {n + 3}\n"))
        off = tmp_path / f"ngon{tag}.off"
        off.write_text(f"OFF\n# a comment\n{n + 3} {faces} 0\n" + coords + f"{n} {poly}\n" + tri)
        header = ("ply\nformat {} 1.0\nelement vertex %d\nproperty double x\nproperty double y\n"
                  "property double z\nelement face %d\nproperty list uchar int vertex_indices\n"
                  "end_header\n") % (n + 3, faces)
        ply = tmp_path / f"ngon{tag}.ply"
        ply.write_text(header.format("ascii") + coords + f"{n} {poly}\n" + tri)
        binary = tmp_path / f"ngon{tag}_binary.ply"     # mixed: luxel reads it, not trimesh
        binary.write_bytes(header.format("binary_little_endian").encode()
                           + b"".join(struct.pack("<3d", *p) for p in points)
                           + struct.pack(f"<B{n}i", n, *range(n))
                           + (b"" if alone else struct.pack("<B3i", 3, n, n + 1, n + 2)))
        files += [obj, off, ply, binary]
    return files


@pytest.mark.parametrize("points", [ARROW, _tilted(ARROW)], ids=["flat", "tilted"])
def test_concave_ngons_are_ear_clipped_in_every_format(tmp_path, points):
    """OBJ, OFF and PLY (ASCII and binary) n-gons: the triangles cover the polygon exactly
    (their areas add up to its area; a fan's do not, some fall outside), each lies
    inside it, and they keep its winding; the file's other triangle stays as it is."""
    n = len(points)
    area = _polygon_area(points)
    normal = np.cross(points, np.roll(points, -1, axis=0)).sum(axis=0)
    fan = lx.Mesh(points, [[0, k, k + 1] for k in range(1, n - 1)])
    assert np.linalg.norm(_cross(fan), axis=1).sum() / 2 > area + 0.5   # a fan leaves it
    R = np.linalg.svd(points - points.mean(0))[2][:2]                   # the polygon's plane
    outline = (points - points.mean(0)) @ R.T
    for path in _ngon_files(tmp_path, points):
        m = lx.Mesh.load(path)
        ours = (m.faces < n).all(axis=1)
        assert ours.sum() == n - 2, path.name
        assert (~ours).sum() == (0 if "alone" in path.name else 1), path.name
        cross = _cross(m)[ours]
        np.testing.assert_allclose(np.linalg.norm(cross, axis=1).sum() / 2, area,
                                   rtol=1e-9, err_msg=path.name)
        assert (cross @ normal > 0).all(), f"{path.name}: winding kept"
        centroids = (m.positions[m.faces[ours]].mean(axis=1) - points.mean(0)) @ R.T
        assert _inside(outline, centroids).all(), f"{path.name}: a triangle outside"
    assert not _inside(outline, (fan.positions[fan.faces].mean(axis=1) - points.mean(0)) @ R.T).all()


def test_a_non_planar_quad_keeps_its_own_diagonal(tmp_path):
    """A quad is split from its first corner to its third, as written, even when the
    other diagonal would be shorter or it is bent: (0, 1, 2), (0, 2, 3)."""
    quad = np.array([[0, 0, 0], [1, 0, 0.4], [1.1, 1, 0], [0, 1, 0.4]])
    for name, text in [("q.obj", "".join(f"v {x} {y} {z}\n" for x, y, z in quad) + "f 1 2 3 4\n"),
                       ("q.off", "OFF\n4 1 0\n" + "".join(f"{x} {y} {z}\n" for x, y, z in quad)
                        + "4 0 1 2 3\n")]:
        (tmp_path / name).write_text(text)
        m = lx.Mesh.load(tmp_path / name)
        # each triangle as its corners from the smallest (trimesh writes (2, 3, 0))
        assert sorted(tuple(np.roll(f, -int(np.argmin(f)))) for f in m.faces.tolist()) == \
            [(0, 1, 2), (0, 2, 3)], name
    from luxel.geometry.polygons import ear_clip
    assert ear_clip(quad).tolist() == [[0, 1, 2], [0, 2, 3]]


def test_obj_ngon_keeps_its_uvs_and_negative_indices(tmp_path):
    """The ear-clipped triangles take each corner's own v/vt token, so UVs follow; a
    negative (relative) index counts back from the vertices read so far."""
    v = "".join(f"v {x} {y} {z}\nvt {x / 4} {y / 3}\n" for x, y, z in ARROW)
    path = tmp_path / "uv.obj"
    path.write_text("v 9 9 9\n" + v + "f " + " ".join(f"{k - 7}/{k + 1}" for k in range(7)) + "\n")
    m = lx.Mesh.load(path)
    assert m.triangle_count == 5
    np.testing.assert_allclose(m.uvs, m.positions[:, :2] / (4, 3))
    np.testing.assert_allclose(np.linalg.norm(_cross(m), axis=1).sum() / 2, _polygon_area(ARROW))


def test_obj_in_latin1_loads(tmp_path):
    """An older exporter's Latin-1 comment and material name (not UTF-8) never refuse a
    mesh."""
    path = tmp_path / "old.obj"
    path.write_bytes("# export\xe9 par Caf\xe9 3D\nmtllib old.mtl\nusemtl b\xe9ton\n"
                     "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".encode("latin-1"))
    (tmp_path / "old.mtl").write_bytes("newmtl b\xe9ton\nKd 0.25 0.5 0.75\n".encode("latin-1"))
    with pytest.raises(UnicodeDecodeError):
        path.read_bytes().decode("utf-8")                  # really not UTF-8
    m = lx.Mesh.load(path)
    assert (m.triangle_count, m.vertex_count) == (1, 3)
    np.testing.assert_array_equal(m.positions, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])


@pytest.mark.parametrize("face, line", [("f 0 2 3", 5), ("f 1/1 2/0 3/1", 6)])
def test_obj_index_zero_is_an_error_with_file_and_line(tmp_path, face, line):
    path = tmp_path / "zero.obj"
    extra = "" if line == 5 else "vt 0 0\n"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n" + extra + "# the next face counts from 0\n" + face + "\n")
    with pytest.raises(LuxelError) as e:
        lx.Mesh.load(path)
    msg = one_line_error(e)
    assert msg == f"{path}:{line}: face {face!r} has index 0 (OBJ indices start at 1)"
    path.write_text("".join(f"v {k} 1 0\n" for k in range(10)) + "f 10 2 3\n")
    m = lx.Mesh.load(path)                                                # 10 is not 0
    np.testing.assert_array_equal(m.positions[m.faces[0]], [[9, 1, 0], [1, 1, 0], [2, 1, 0]])


def test_ply_face_count_that_disagrees_with_its_indices_is_refused(tmp_path):
    header = ("ply\nformat ascii 1.0\ncomment a list count of 1,000,000\nelement vertex 3\n"
              "property float x\nproperty float y\nproperty float z\nelement face 2\n"
              "property list uchar int vertex_indices\nend_header\n")
    path = tmp_path / "count.ply"
    path.write_text(header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n1000000 0 1 2\n")
    with pytest.raises(LuxelError) as e:
        lx.Mesh.load(path)
    assert one_line_error(e) == f"{path}:15: face 1 says it has 1000000 corners but lists 3"
    path.write_text(header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 2 1 0\n")
    assert lx.Mesh.load(path).triangle_count == 2


@pytest.mark.parametrize("digit", ["\u0661", "\uff11", "\u00b2", "\u0967"])
def test_stl_with_a_non_ascii_digit_is_one_line_and_no_traceback(tmp_path, capfd, digit):
    path = tmp_path / "digit.stl"
    path.write_text("solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                    f"vertex 0 1{digit} 0\nendloop\nendfacet\nendsolid t\n", encoding="utf-8")
    with pytest.raises(LuxelError) as e:
        lx.Mesh.load(path)
    assert one_line_error(e).startswith(f"{path}: not a valid STL file (")
    out, err = capfd.readouterr()
    assert "Traceback" not in out + err and err == ""


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this system")
def test_a_fifo_is_refused_without_opening_it(tmp_path):
    """A FIFO named as a texture or a mesh is refused as not a regular file; opening it
    would wait for a writer forever."""
    for name in ("pipe.png", "pipe.obj"):
        os.mkfifo(tmp_path / name)
    with pytest.raises(LuxelError, match=r"pipe.png: not a regular file$"):
        lx.Texture.load(tmp_path / "pipe.png")
    with pytest.raises(LuxelError, match=r"pipe.obj: not a regular file$"):
        lx.Mesh.load(tmp_path / "pipe.obj")
    scene = tmp_path / "s.yaml"
    scene.write_text("textures:\n  t: {file: pipe.png}\nmaterials:\n  m: {texture: t}\n")
    with pytest.raises(LuxelError) as e:
        lx.Scene.from_file(scene)
    assert one_line_error(e).startswith(f"{scene}:2:") and "not a regular file" in str(e.value)


def test_weld_makes_the_teapots_seams_smooth(tmp_path):
    """The teapot repeats positions along its patch seams: each copy gets its own normal
    (a visible seam) unless welded, when copies at one position share one normal. That
    normal is the area-weighted one of the welded mesh (trimesh merges the vertices
    independently), and the vertices themselves are left as they are."""
    path = lx.data.path("teapot.obj")
    split, welded = lx.Mesh.load(path), lx.Mesh.load(path, weld=True)
    np.testing.assert_array_equal(welded.positions, split.positions)
    np.testing.assert_array_equal(welded.faces, split.faces)
    assert welded.source == {"file": str(path), "weld": True}
    _, first, inverse = np.unique(split.positions, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    seam = np.bincount(inverse)[inverse] > 1
    assert seam.sum() > 400                                      # vertices along the seams
    gap = np.einsum("ij,ij->i", split.normals, split.normals[first][inverse])
    assert gap[seam].min() < 0.9                                 # the two sides disagree
    agree = np.einsum("ij,ij->i", welded.normals, welded.normals[first][inverse])
    np.testing.assert_allclose(agree, 1.0, atol=1e-12)           # both sides of a seam: one
    merged = trimesh.Trimesh(split.positions, split.faces, process=False)
    merged.merge_vertices(merge_tex=True, merge_norm=True)
    ref = lx.Mesh(merged.vertices, merged.faces).normals           # luxel's weighting
    mapped = ref[merged.kdtree.query(split.positions)[1]]
    np.testing.assert_allclose(welded.normals, mapped, atol=1e-9)
    # Off the seams nothing changes.
    np.testing.assert_allclose(welded.normals[~seam], split.normals[~seam], atol=1e-12)
    # and a scene file asks for it with `weld: true`, written back so
    scene = tmp_path / "t.yaml"
    scene.write_text("meshes:\n  t: {file: luxel:teapot.obj, weld: true}\nnodes:\n  - {mesh: t}\n")
    s = lx.Scene.from_file(scene)
    np.testing.assert_array_equal(s.root.children[0].mesh.normals, welded.normals)
    s.to_file(tmp_path / "again.yaml")
    assert "file: luxel:teapot.obj" in (tmp_path / "again.yaml").read_text()
    assert "weld: true" in (tmp_path / "again.yaml").read_text()


def test_binary_ply_with_mixed_faces_keeps_normals_uvs_and_reports_truncation(tmp_path):
    """Blender writes binary PLY with triangles, quads and n-gons mixed, which trimesh
    5.2 does not read (it assumes one list length): luxel reads the lists itself, with
    the file's normals and UVs; a file shorter than its header says is one error line."""
    import struct
    header = ("ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty float x\n"
              "property float y\nproperty float z\nproperty float nx\nproperty float ny\n"
              "property float nz\nproperty float s\nproperty float t\nelement face 2\n"
              "property list uchar uint vertex_indices\nend_header\n").encode()
    points = [(0, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 0), (1, 3, 0)]
    body = b"".join(struct.pack("<8f", x, y, z, 0, 0, 1, x / 2, y / 3) for x, y, z in points)
    faces = struct.pack("<B4I", 4, 0, 1, 2, 3) + struct.pack("<B5I", 5, 0, 1, 2, 4, 3)
    path = tmp_path / "mixed.ply"
    path.write_bytes(header + body + faces)
    m = lx.Mesh.load(path)
    assert m.triangle_count == 2 + 3
    np.testing.assert_array_equal(m.faces[:2], [[0, 1, 2], [0, 2, 3]])   # the quad's diagonal
    np.testing.assert_allclose(m.normals, [[0, 0, 1]] * 5)
    np.testing.assert_allclose(m.uvs, [(x / 2, y / 3) for x, y, _ in points], rtol=1e-6)
    path.write_bytes(header + body + faces[:-2])
    with pytest.raises(LuxelError) as e:
        lx.Mesh.load(path)
    assert one_line_error(e).startswith(f"{path}: not a valid PLY file (")
