"""Tests for luxel.geometry.Mesh: storage, computed normals, transforms, validation."""

import numpy as np
import pytest

from luxel.errors import LuxelError
from luxel.geometry import Mesh
from luxel.geometry.mesh import FALLBACK_NORMAL


# ----------------------------------------------------------------- fixtures
def octahedron():
    """Unit octahedron, faces CCW seen from outside."""
    p = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]
    f = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
         [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]]
    return p, f


def cube8():
    """Cube [-1, 1]^3 with 8 shared corners and 12 CCW triangles."""
    p = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    idx = {tuple(v): i for i, v in enumerate(p.astype(int))}

    def quad(a, b, c, d):
        a, b, c, d = (idx[t] for t in (a, b, c, d))
        return [[a, b, c], [a, c, d]]

    f = (quad((1, -1, -1), (1, 1, -1), (1, 1, 1), (1, -1, 1))
         + quad((-1, -1, -1), (-1, -1, 1), (-1, 1, 1), (-1, 1, -1))
         + quad((-1, 1, -1), (-1, 1, 1), (1, 1, 1), (1, 1, -1))
         + quad((-1, -1, -1), (1, -1, -1), (1, -1, 1), (-1, -1, 1))
         + quad((-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1))
         + quad((-1, -1, -1), (-1, 1, -1), (1, 1, -1), (1, -1, -1)))
    return p, np.array(f)


def random_convex_hull(seed=0, n=60):
    """Points on an ellipsoid and their convex hull with faces oriented outward."""
    from scipy.spatial import ConvexHull
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    p = d / np.linalg.norm(d, axis=1, keepdims=True) * [2.0, 1.0, 0.5] + [3.0, -1.0, 2.0]
    hull = ConvexHull(p)
    f = hull.simplices.copy()
    a, b, c = p[f[:, 0]], p[f[:, 1]], p[f[:, 2]]
    inward = np.einsum("ij,ij->i", np.cross(b - a, c - a), hull.equations[:, :3]) < 0
    f[inward] = f[inward][:, [0, 2, 1]]
    return p, f


# ------------------------------------------------------------------ storage
def test_arrays_are_contiguous_copies_with_fixed_dtypes():
    p, f = octahedron()
    pa, fa = np.array(p, dtype=np.float32), np.array(f, dtype=np.int64)
    uv = np.zeros((6, 2))
    m = Mesh(pa, fa, uvs=uv, name="octa")
    assert m.positions.dtype == np.float64 and m.positions.shape == (6, 3)
    assert m.faces.dtype == np.int32 and m.faces.shape == (8, 3)
    assert m.normals.dtype == np.float64 and m.normals.shape == (6, 3)
    assert m.uvs.dtype == np.float64 and m.uvs.shape == (6, 2)
    for arr in (m.positions, m.faces, m.normals, m.uvs):
        assert arr.flags.c_contiguous
    pa[0] = 99.0
    fa[0] = 0
    uv[0] = 5.0
    assert m.positions[0, 0] == 1.0 and m.faces[0].tolist() == [0, 2, 4] and m.uvs[0, 0] == 0.0
    assert m.name == "octa" and m.vertex_count == 6 and m.triangle_count == 8


def test_accepts_lists_and_non_contiguous_arrays():
    p, f = octahedron()
    m = Mesh(p, f)
    big = np.zeros((6, 6))
    big[:, ::2] = p
    m2 = Mesh(big[:, ::2], np.asarray(f, dtype=np.uint16))
    np.testing.assert_array_equal(m.positions, m2.positions)
    np.testing.assert_array_equal(m.faces, m2.faces)
    assert m.uvs is None


def test_bounds():
    m = Mesh([[0, 1, 2], [-3, 5, 1], [2, -1, 0]], [[0, 1, 2]])
    np.testing.assert_array_equal(m.bounds, [[-3, -1, 0], [2, 5, 2]])
    assert m.bounds.shape == (2, 3)


def test_empty_faces_allowed():
    m = Mesh([[0, 0, 0]], [])
    assert m.faces.shape == (0, 3) and m.triangle_count == 0
    np.testing.assert_array_equal(m.normals, [FALLBACK_NORMAL])
    assert m.face_normals.shape == (0, 3)


# ---------------------------------------------------------- computed normals
def test_octahedron_normals_are_exact_and_outward():
    p, f = octahedron()
    m = Mesh(p, f)
    np.testing.assert_allclose(m.normals, p, atol=1e-15)
    s = 1 / np.sqrt(3)
    np.testing.assert_allclose(m.face_normals[0], [s, s, s], atol=1e-15)


@pytest.mark.parametrize("make", [cube8, random_convex_hull])
def test_computed_normals_point_outward_on_convex_mesh(make):
    p, f = make()
    m = Mesh(p, f)
    centre = p.mean(axis=0)
    assert (np.einsum("ij,ij->i", m.normals, m.positions - centre) > 0).all()
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0, atol=1e-14)
    # Face normals of the convex mesh point away from the centre too.
    cen = m.positions[m.faces].mean(axis=1)
    assert (np.einsum("ij,ij->i", m.face_normals, cen - centre) > 0).all()


def test_normals_are_area_weighted():
    # Vertex 0 is shared by a big face in the xy plane (cross (0, 0, 4))
    # and a small face in the xz plane (cross (0, 1, 0)): sum (0, 1, 4).
    p = [[0, 0, 0], [2, 0, 0], [0, 2, 0], [0, 0, 1], [1, 0, 0]]
    f = [[0, 1, 2], [0, 3, 4]]
    m = Mesh(p, f)
    np.testing.assert_allclose(m.normals[0], np.array([0, 1, 4]) / np.sqrt(17), atol=1e-15)
    # An unweighted average would give (0, 1, 1)/sqrt(2); the big face wins.
    assert m.normals[0, 2] > m.normals[0, 1] * 3.9
    np.testing.assert_allclose(m.normals[1], [0, 0, 1])
    np.testing.assert_allclose(m.normals[3], [0, 1, 0])
    np.testing.assert_allclose(m.face_normals, [[0, 0, 1], [0, 1, 0]])


def test_normals_sum_over_many_incident_faces():
    # A fan of 4 triangles around vertex 0 on a pyramid: the normal is +z by symmetry,
    # and bincount must add all four contributions (not keep the last).
    p = [[0, 0, 1], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]]
    f = [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]]
    m = Mesh(p, f)
    np.testing.assert_allclose(m.normals[0], [0, 0, 1], atol=1e-15)
    # Vertex 1 is in faces 0 and 3: crosses (1, 1, 1) and (1, -1, 1).
    np.testing.assert_allclose(m.normals[1], np.array([2, 0, 2]) / np.sqrt(8), atol=1e-15)


def test_fallback_normals_for_unreferenced_and_degenerate():
    p = [[0, 0, 0], [1, 0, 0], [0, 1, 0],       # a real triangle
         [5, 5, 5],                              # unreferenced
         [0, 0, 0.3], [1, 1, 0.3], [2, 2, 0.3],  # collinear (degenerate) face
         [0.1, 0.2, 0.3]]                        # in a face with repeated index
    f = [[0, 1, 2], [4, 5, 6], [7, 7, 1]]
    m = Mesh(p, f)
    np.testing.assert_allclose(m.normals[:3], [[0, 0, 1]] * 3)
    for i in (3, 4, 5, 6):
        np.testing.assert_array_equal(m.normals[i], FALLBACK_NORMAL)
    np.testing.assert_array_equal(m.face_normals[1], FALLBACK_NORMAL)
    np.testing.assert_array_equal(m.face_normals[2], FALLBACK_NORMAL)
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0)


def test_round_off_degenerate_face_gets_fallback_not_noise():
    # 0.1, 0.2, 0.3 are not exactly collinear in binary: the cross is ~1e-17, not 0.
    p = [[0.1, 0.1, 0.1], [0.2, 0.2, 0.2], [0.3, 0.3, 0.3]]
    m = Mesh(p, [[0, 1, 2]])
    np.testing.assert_array_equal(m.face_normals[0], FALLBACK_NORMAL)
    np.testing.assert_array_equal(m.normals, [FALLBACK_NORMAL] * 3)


def test_cancelling_normals_fall_back():
    # The same triangle twice, once each way round: the vertex sums cancel.
    m = Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 1]])
    np.testing.assert_array_equal(m.normals, [FALLBACK_NORMAL] * 3)


def test_supplied_normals_are_renormalised():
    m = Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]],
             normals=[[0, 0, 2], [3, 4, 0], [0, 0.5, 0]])
    np.testing.assert_allclose(m.normals, [[0, 0, 1], [0.6, 0.8, 0], [0, 1, 0]])


# ------------------------------------------------------------------ transformed
def _sphere_mesh(n=12):
    from luxel.geometry import primitives
    return primitives.sphere(1.0, 2 * n, n)


def test_transformed_translation_rotation():
    p, f = octahedron()
    m = Mesh(p, f, uvs=np.zeros((6, 2)), name="o")
    c, s = np.cos(0.3), np.sin(0.3)
    M = np.array([[c, 0, s, 1], [0, 1, 0, 2], [-s, 0, c, 3], [0, 0, 0, 1]])
    t = m.transformed(M)
    np.testing.assert_allclose(t.positions, np.asarray(p) @ M[:3, :3].T + [1, 2, 3])
    np.testing.assert_allclose(t.normals, np.asarray(p) @ M[:3, :3].T, atol=1e-15)
    np.testing.assert_array_equal(t.faces, m.faces)
    assert t.uvs is not m.uvs and np.array_equal(t.uvs, m.uvs) and t.name == "o"
    np.testing.assert_allclose(m.positions, p)  # original untouched


def test_transformed_nonuniform_scale_keeps_normals_perpendicular():
    # Flat-faced cube with per-face vertices: every vertex normal must stay
    # perpendicular to the edges of its face under scale + shear.
    from luxel.geometry import primitives
    m = primitives.cube()
    M = np.array([[3.0, 0.7, 0, 0.5], [0, 0.5, 0, 0], [0.2, 0, 1.5, -1], [0, 0, 0, 1]])
    t = m.transformed(M)
    p = t.positions[t.faces]
    n = t.normals[t.faces]                                   # (F, 3, 3)
    for i, j in [(0, 1), (1, 2), (2, 0)]:
        edge = p[:, j] - p[:, i]
        for k in range(3):
            assert np.abs(np.einsum("ij,ij->i", n[:, k], edge)).max() < 1e-12
    np.testing.assert_allclose(np.linalg.norm(t.normals, axis=1), 1.0)
    # ... and agree with the transformed faces' own normals (still outward).
    np.testing.assert_allclose(t.normals[t.faces[:, 0]], t.face_normals, atol=1e-12)


def test_transformed_sphere_gives_ellipsoid_normals():
    a, b, c = 3.0, 1.0, 0.5
    t = _sphere_mesh().transformed(np.diag([a, b, c, 1.0]))
    x, y, z = t.positions.T
    expected = np.stack([x / a**2, y / b**2, z / c**2], axis=1)
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    np.testing.assert_allclose(t.normals, expected, atol=1e-12)
    # A naive M @ n would be wrong:
    naive = _sphere_mesh().normals * [a, b, c]
    naive /= np.linalg.norm(naive, axis=1, keepdims=True)
    assert np.abs(naive - expected).max() > 0.1


def test_transformed_mirror_flips_winding_to_stay_outward():
    m = _sphere_mesh()
    t = m.transformed(np.diag([-1.0, 2.0, 1.0, 1.0]))
    np.testing.assert_array_equal(t.faces, m.faces[:, [0, 2, 1]])
    cen = t.positions[t.faces].mean(axis=1)
    assert (np.einsum("ij,ij->i", t.face_normals, cen) > 0).all()
    assert (np.einsum("ij,ij->i", t.normals, t.positions) > 0).all()


@pytest.mark.parametrize("M, match", [
    (np.eye(3), r"Mesh\.transformed: M must have shape \(4, 4\), got \(3, 3\)"),
    (np.diag([1.0, 0.0, 1.0, 1.0]), r"Mesh\.transformed: M's upper 3x3 is singular"),
    (np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, -1, 0]], float),
     r"Mesh\.transformed: M must be affine"),
    (np.full((4, 4), np.nan), r"Mesh\.transformed: M contains NaN or inf"),
])
def test_transformed_rejects_bad_matrices(M, match):
    p, f = octahedron()
    with pytest.raises(LuxelError, match=match) as info:
        Mesh(p, f).transformed(M)
    assert "\n" not in str(info.value)


# ------------------------------------------------------------------- validation
TRI = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]


def _raises(match, *args, **kwargs):
    with pytest.raises(LuxelError, match=match) as info:
        Mesh(*args, **kwargs)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith("Mesh: ")
    return msg


def test_positions_wrong_shape():
    _raises(r"^Mesh: positions must have shape \(V, 3\), got \(10, 2\)$",
            np.zeros((10, 2)), [[0, 1, 2]])
    _raises(r"positions must have shape \(V, 3\), got \(9,\)", np.zeros(9), [[0, 1, 2]])


def test_positions_not_numeric_or_ragged():
    msg = _raises(r"Mesh: positions must be a numeric array", [[0, 0, 0], [1, 0]], [[0, 1, 1]])
    assert "inhomogeneous" not in msg  # numpy's own message is not leaked
    _raises(r"Mesh: positions must be a numeric array", [["a", "b", "c"]], [])


def test_empty_positions():
    _raises(r"Mesh: positions is empty", np.zeros((0, 3)), [])
    _raises(r"Mesh: positions is empty", [], [])
    _raises(r"Mesh: positions is empty", None, [])


def test_faces_wrong_shape():
    _raises(r"^Mesh: faces must have shape \(F, 3\), got \(2, 4\)$", TRI, np.zeros((2, 4), int))
    _raises(r"faces must have shape \(F, 3\), got \(3,\)", TRI, [0, 1, 2])


def test_faces_non_integer():
    _raises(r"^Mesh: faces must be integers, got dtype float64$", TRI, [[0.0, 1.0, 2.0]])
    _raises(r"faces must be integers, got dtype bool", TRI, np.ones((1, 3), bool))


def test_face_index_out_of_range():
    p = np.zeros((36, 3))
    f = np.zeros((20, 3), dtype=np.int64)
    f[12, 1] = 40
    f[15, 0] = 50
    _raises(r"^Mesh: faces\[12\] refers to vertex 40, but there are only 36 vertices$", p, f)
    _raises(r"faces\[0\] refers to vertex 3, but there are only 3 vertices", TRI, [[0, 1, 3]])


def test_face_negative_index():
    _raises(r"^Mesh: faces\[1\] has negative vertex index -1$", TRI, [[0, 1, 2], [0, -1, 2]])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_positions(bad):
    p = np.zeros((5, 3))
    p[3, 1] = bad
    p[4, 0] = bad
    _raises(r"^Mesh: positions\[3\] is not finite", p, [[0, 1, 2]])


def test_non_finite_normals_and_uvs():
    n = np.ones((3, 3))
    n[2, 2] = np.nan
    _raises(r"^Mesh: normals\[2\] is not finite", TRI, [[0, 1, 2]], normals=n)
    uv = np.zeros((3, 2))
    uv[1, 0] = np.inf
    _raises(r"^Mesh: uvs\[1\] is not finite", TRI, [[0, 1, 2]], uvs=uv)


def test_normals_and_uvs_wrong_rows_or_shape():
    _raises(r"^Mesh: normals has 2 rows, but there are 3 vertices$",
            TRI, [[0, 1, 2]], normals=np.ones((2, 3)))
    _raises(r"^Mesh: uvs has 4 rows, but there are 3 vertices$",
            TRI, [[0, 1, 2]], uvs=np.zeros((4, 2)))
    _raises(r"^Mesh: normals must have shape \(V, 3\), got \(3, 2\)$",
            TRI, [[0, 1, 2]], normals=np.ones((3, 2)))
    _raises(r"^Mesh: uvs must have shape \(V, 2\), got \(3, 3\)$",
            TRI, [[0, 1, 2]], uvs=np.zeros((3, 3)))


def test_zero_length_supplied_normal():
    _raises(r"^Mesh: normals\[1\] has zero length$",
            TRI, [[0, 1, 2]], normals=[[0, 0, 1], [0, 0, 0], [0, 0, 1]])


def test_degenerate_faces_are_allowed():
    m = Mesh(TRI, [[0, 1, 2], [0, 0, 1], [2, 2, 2]])
    assert m.triangle_count == 3
