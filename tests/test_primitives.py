"""Tests for luxel.geometry.primitives: orientation, normals, UVs, topology, measures."""


import numpy as np
import pytest

from luxel.errors import LuxelError
from luxel.geometry import Mesh, primitives as P


# ----------------------------------------------------------------- helpers
def cross(m):
    p = m.positions[m.faces]
    return np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])


def area(m):
    return 0.5 * np.linalg.norm(cross(m), axis=1).sum()


def volume(m):
    """Divergence theorem: sum of signed tetrahedra (origin, a, b, c)."""
    p = m.positions[m.faces]
    return np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0


def weld(m, decimals=9):
    """(unique positions, faces re-indexed into them) after merging coincident points."""
    key = np.round(m.positions, decimals) + 0.0          # + 0.0 merges -0.0 with 0.0
    uniq, inverse = np.unique(key, axis=0, return_inverse=True)
    return uniq, inverse.reshape(-1)[m.faces]


def edges(faces):
    """Directed edges (3F, 2)."""
    return np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])


def assert_watertight(m):
    """Every welded edge is shared by exactly two faces, used once in each direction
    (a closed, consistently oriented surface)."""
    _, f = weld(m)
    assert (f[:, 0] != f[:, 1]).all() and (f[:, 1] != f[:, 2]).all() and (f[:, 2] != f[:, 0]).all()
    e = edges(f)
    _, counts = np.unique(np.sort(e, axis=1), axis=0, return_counts=True)
    assert (counts == 2).all(), f"edge face counts {np.unique(counts)}"
    _, dcounts = np.unique(e, axis=0, return_counts=True)
    assert (dcounts == 1).all(), "inconsistent orientation"


def euler_characteristic(m):
    v, f = weld(m)
    n_edges = len(np.unique(np.sort(edges(f), axis=1), axis=0))
    return len(v) - n_edges + len(f)


def uv_signed_area(m):
    t = m.uvs[m.faces]
    d1, d2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    return 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])


ALL = {
    "sphere": lambda: P.sphere(1.5, 24, 12),
    "sphere_min": lambda: P.sphere(1.0, 3, 2),
    "cube": lambda: P.cube(3.0),
    "plane": lambda: P.plane(4.0, 2.0, 5),
    "cylinder": lambda: P.cylinder(0.7, 3.0, 20),
    "cylinder_open": lambda: P.cylinder(0.7, 3.0, 20, caps=False),
    "cone": lambda: P.cone(0.8, 2.5, 20),
    "cone_open": lambda: P.cone(0.8, 2.5, 20, caps=False),
    "torus": lambda: P.torus(2.0, 0.5, 24, 12),
}


@pytest.fixture(params=sorted(ALL), ids=sorted(ALL))
def named_mesh(request):
    return request.param, ALL[request.param]()


@pytest.fixture
def mesh(named_mesh):
    return named_mesh[1]


# --------------------------------------------------------- generic properties
def test_generic_mesh_properties(named_mesh):
    name, mesh = named_mesh
    assert isinstance(mesh, Mesh)
    assert mesh.faces.dtype == np.int32
    assert mesh.faces.min() >= 0 and mesh.faces.max() < mesh.vertex_count
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-14)
    assert mesh.uvs is not None and mesh.uvs.shape == (mesh.vertex_count, 2)
    assert mesh.uvs.min() >= 0.0 and mesh.uvs.max() <= 1.0
    # No zero-area faces (relative to the mesh's size).
    size = np.ptp(mesh.positions, axis=0).max()
    assert np.linalg.norm(cross(mesh), axis=1).min() > 1e-6 * size**2
    # Every vertex is used.
    assert len(np.unique(mesh.faces)) == mesh.vertex_count
    # Centred at the origin (around y only when there are 3 slices, which is not
    # symmetric in z).
    centre = mesh.bounds.mean(axis=0)
    assert abs(centre[1]) < 1e-12
    if name != "sphere_min":
        np.testing.assert_allclose(centre, 0.0, atol=1e-12)


def test_vertex_normals_agree_with_winding(mesh):
    """Each corner's vertex normal is on the front side of its (CCW) face."""
    fn = mesh.face_normals
    for k in range(3):
        assert (np.einsum("ij,ij->i", mesh.normals[mesh.faces[:, k]], fn) > 0).all()


def test_uv_winding_is_not_mirrored(mesh):
    """Faces are CCW in UV space too: textures read correctly from outside."""
    assert (uv_signed_area(mesh) > 0).all()


@pytest.mark.parametrize("name", ["sphere", "sphere_min", "cube", "cylinder", "cone",
                                  "cylinder_open", "cone_open"])
def test_convex_faces_and_normals_point_away_from_centre(name):
    m = ALL[name]()
    cen = m.positions[m.faces].mean(axis=1)
    assert (np.einsum("ij,ij->i", m.face_normals, cen) > 0).all()
    assert (np.einsum("ij,ij->i", m.normals, m.positions) > 0).all()


# ------------------------------------------------------------------- sphere
def test_sphere_geometry_and_uvs():
    r, ns, nt = 1.5, 24, 12
    m = P.sphere(r, ns, nt)
    assert m.vertex_count == 2 * ns + (nt - 1) * (ns + 1)
    assert m.triangle_count == 2 * ns * (nt - 1)
    np.testing.assert_allclose(np.linalg.norm(m.positions, axis=1), r, rtol=1e-15)
    np.testing.assert_allclose(m.normals, m.positions / r, atol=1e-15)
    # v = 0 at the south pole, 1 at the north pole, linear in latitude.
    lat = np.arcsin(np.clip(m.positions[:, 1] / r, -1, 1))
    np.testing.assert_allclose(m.uvs[:, 1], lat / np.pi + 0.5, atol=1e-12)
    south = m.uvs[:, 1] == 0.0
    north = m.uvs[:, 1] == 1.0
    assert south.sum() == ns and north.sum() == ns
    np.testing.assert_array_equal(m.positions[south], [[0, -r, 0]] * ns)
    np.testing.assert_array_equal(m.positions[north], [[0, r, 0]] * ns)
    # u = 0.5 faces +z; u increases towards +x there (to the right seen from +z).
    eq = np.abs(m.positions[:, 1]) < 1e-12
    front = eq & (np.abs(m.uvs[:, 0] - 0.5) < 1e-12)
    np.testing.assert_allclose(m.positions[front], [[0, 0, r]], atol=1e-12)
    right = eq & (np.abs(m.uvs[:, 0] - 0.5 - 1 / ns) < 1e-12)
    assert m.positions[right][0, 0] > 0
    # The seam is duplicated: u = 0 and u = 1 at the same positions.
    seam0, seam1 = m.uvs[:, 0] == 0.0, m.uvs[:, 0] == 1.0
    np.testing.assert_array_equal(m.positions[seam0], m.positions[seam1])


def test_sphere_pole_triangles_one_per_slice():
    ns = 7
    m = P.sphere(1.0, ns, 5)
    pole = np.flatnonzero(np.abs(m.positions[:, 1]) == 1.0)
    uses = np.isin(m.faces, pole).sum(axis=1)
    assert (uses <= 1).all() and uses.sum() == 2 * ns


def test_sphere_area_volume_converge():
    r = 2.0
    errs = []
    for ns, nt in [(8, 4), (32, 16), (128, 64), (512, 256)]:
        m = P.sphere(r, ns, nt)
        errs.append((abs(area(m) / (4 * np.pi * r**2) - 1),
                     abs(volume(m) / (4 / 3 * np.pi * r**3) - 1)))
    errs = np.array(errs)
    assert (np.diff(errs, axis=0) < 0).all()
    assert errs[-1].max() < 1e-4
    # Inscribed polyhedron: never larger than the sphere.
    m = P.sphere(r, 32, 16)
    assert area(m) < 4 * np.pi * r**2 and volume(m) < 4 / 3 * np.pi * r**3


# --------------------------------------------------------------------- cube
def test_cube():
    s = 3.0
    m = P.cube(s)
    assert m.vertex_count == 24 and m.triangle_count == 12
    np.testing.assert_allclose(np.abs(m.positions), s / 2)
    # Flat normals: every vertex normal equals its face's normal, an axis.
    for k in range(3):
        np.testing.assert_allclose(m.normals[m.faces[:, k]], m.face_normals, atol=1e-15)
    assert (np.abs(m.normals).sum(axis=1) == 1).all()
    # Six different normals, each on 4 vertices with UVs covering [0, 1]^2.
    dirs, inv = np.unique(m.normals, axis=0, return_inverse=True)
    assert len(dirs) == 6
    for d in range(6):
        uv = m.uvs[inv.reshape(-1) == d]
        assert sorted(map(tuple, uv)) == [(0, 0), (0, 1), (1, 0), (1, 1)]
    # Positions lie on the face their normal names.
    np.testing.assert_allclose(np.einsum("ij,ij->i", m.positions, m.normals), s / 2)
    assert area(m) == pytest.approx(6 * s**2) and volume(m) == pytest.approx(s**3)


def test_cube_side_textures_upright():
    m = P.cube()
    side = np.abs(m.normals[:, 1]) == 0
    # v follows +y on the four sides.
    np.testing.assert_allclose(m.uvs[side, 1], (m.positions[side, 1] + 1) / 2)
    top = m.normals[:, 1] == 1
    np.testing.assert_allclose(m.uvs[top], np.stack([(m.positions[top, 0] + 1) / 2,
                                                     (1 - m.positions[top, 2]) / 2], 1))


# -------------------------------------------------------------------- plane
def test_plane():
    w, d, n = 4.0, 2.0, 5
    m = P.plane(w, d, n)
    assert m.vertex_count == (n + 1) ** 2 and m.triangle_count == 2 * n * n
    assert (m.positions[:, 1] == 0).all()
    np.testing.assert_array_equal(m.normals, [[0, 1, 0]] * m.vertex_count)
    np.testing.assert_allclose(m.face_normals, [[0, 1, 0]] * m.triangle_count)
    np.testing.assert_allclose(m.bounds, [[-w / 2, 0, -d / 2], [w / 2, 0, d / 2]])
    # u along +x, v along -z.
    np.testing.assert_allclose(m.uvs[:, 0], m.positions[:, 0] / w + 0.5)
    np.testing.assert_allclose(m.uvs[:, 1], 0.5 - m.positions[:, 2] / d)
    assert area(m) == pytest.approx(w * d)
    assert P.plane().triangle_count == 2


# ------------------------------------------------------------ cylinder, cone
def test_cylinder():
    r, h, ns = 0.7, 3.0, 20
    m = P.cylinder(r, h, ns)
    side = m.normals[:, 1] == 0
    np.testing.assert_allclose(np.hypot(m.positions[side, 0], m.positions[side, 2]), r)
    np.testing.assert_allclose(m.normals[side], m.positions[side] * [1, 0, 1] / r, atol=1e-15)
    np.testing.assert_allclose(m.uvs[side, 1], m.positions[side, 1] / h + 0.5)
    for sign in (1, -1):
        cap = m.normals[:, 1] == sign
        assert cap.sum() == ns + 1                                 # centre + own ring
        np.testing.assert_allclose(m.positions[cap, 1], sign * h / 2)
        faces = np.isin(m.faces, np.flatnonzero(cap)).all(axis=1)
        assert faces.sum() == ns
        np.testing.assert_allclose(m.face_normals[faces], [[0, sign, 0]] * ns, atol=1e-15)
    assert m.triangle_count == 4 * ns
    assert_watertight(m)
    assert euler_characteristic(m) == 2


def test_cone():
    r, h, ns = 0.8, 2.5, 20
    m = P.cone(r, h, ns)
    slant = np.hypot(r, h)
    apex = m.positions[:, 1] == h / 2
    assert apex.sum() == ns                                        # one apex per slice
    assert len(np.unique(m.normals[apex], axis=0)) == ns
    cap = np.isclose(m.normals[:, 1], -1.0)
    side = ~cap
    assert side.sum() == 2 * ns + 1
    # True slanted normal: (h r_hat + r y_hat) / slant, r_hat from the vertex's u.
    theta = 2 * np.pi * m.uvs[side, 0]
    expected = np.stack([-h * np.sin(theta), np.full(side.sum(), r), -h * np.cos(theta)], 1) / slant
    np.testing.assert_allclose(m.normals[side], expected, atol=1e-14)
    # ... which is perpendicular to the side's generating lines.
    base = side & ~apex
    line = np.array([0, h / 2, 0]) - m.positions[base]
    np.testing.assert_allclose(np.einsum("ij,ij->i", m.normals[base], line), 0, atol=1e-14)
    assert cap.sum() == ns + 1
    np.testing.assert_allclose(m.positions[cap, 1], -h / 2)
    assert m.triangle_count == 2 * ns
    assert_watertight(m)
    assert euler_characteristic(m) == 2


def test_open_cylinder_and_cone_have_boundaries():
    for m in (P.cylinder(caps=False), P.cone(caps=False)):
        with pytest.raises(AssertionError):
            assert_watertight(m)
        assert not (m.normals[:, 1] == -1).any()


@pytest.mark.parametrize("fn, exact_area, exact_volume", [
    (P.cylinder, lambda r, h: 2 * np.pi * r * h + 2 * np.pi * r**2, lambda r, h: np.pi * r**2 * h),
    (P.cone, lambda r, h: np.pi * r * (r + np.hypot(r, h)), lambda r, h: np.pi * r**2 * h / 3),
])
def test_cylinder_cone_area_volume_converge(fn, exact_area, exact_volume):
    r, h = 0.6, 1.7
    errs = np.array([(abs(area(m) / exact_area(r, h) - 1), abs(volume(m) / exact_volume(r, h) - 1))
                     for m in (fn(r, h, n) for n in (8, 32, 128, 512))])
    assert (np.diff(errs, axis=0) < 0).all()
    assert errs[-1].max() < 1e-4


# -------------------------------------------------------------------- torus
def test_torus():
    R, r, nu, nv = 2.0, 0.5, 24, 12
    m = P.torus(R, r, nu, nv)
    assert m.vertex_count == (nu + 1) * (nv + 1) and m.triangle_count == 2 * nu * nv
    # Every vertex is at distance r from the tube's centre circle; normals exact.
    rho = np.hypot(m.positions[:, 0], m.positions[:, 2])
    tube = m.positions * [1, 0, 1] * (R / rho)[:, None]
    np.testing.assert_allclose(np.linalg.norm(m.positions - tube, axis=1), r, rtol=1e-14)
    np.testing.assert_allclose(m.normals, (m.positions - tube) / r, atol=1e-14)
    # Faces point away from the tube's centre circle.
    cen = m.positions[m.faces].mean(axis=1)
    crho = np.hypot(cen[:, 0], cen[:, 2])
    ctube = cen * [1, 0, 1] * (R / crho)[:, None]
    assert (np.einsum("ij,ij->i", m.face_normals, cen - ctube) > 0).all()
    np.testing.assert_allclose(m.bounds, [[-R - r, -r, -R - r], [R + r, r, R + r]], atol=1e-12)
    # v = 0.5 on the outer equator.
    outer = np.abs(m.uvs[:, 1] - 0.5) < 1e-12
    np.testing.assert_allclose(rho[outer], R + r)
    assert_watertight(m)
    assert euler_characteristic(m) == 0


def test_torus_area_volume_converge():
    R, r = 1.0, 0.3
    errs = np.array([(abs(area(m) / (4 * np.pi**2 * R * r) - 1),
                      abs(volume(m) / (2 * np.pi**2 * R * r**2) - 1))
                     for m in (P.torus(R, r, 4 * n, n) for n in (6, 24, 96, 384))])
    assert (np.diff(errs, axis=0) < 0).all()
    assert errs[-1].max() < 1e-4


# ---------------------------------------------------------------- watertight
@pytest.mark.parametrize("make, chi", [
    (lambda: P.sphere(), 2), (lambda: P.sphere(1.0, 3, 2), 2), (lambda: P.cube(), 2),
    (lambda: P.torus(), 0), (lambda: P.cylinder(), 2), (lambda: P.cone(), 2),
])
def test_closed_primitives_are_watertight_when_welded(make, chi):
    m = make()
    assert_watertight(m)
    assert euler_characteristic(m) == chi
    # Welding keeps the volume positive (outward orientation survives).
    v, f = weld(m)
    assert volume(Mesh(v, f)) > 0


# ---------------------------------------------------------------- validation
@pytest.mark.parametrize("call, match", [
    (lambda: P.sphere(radius=0), r"^sphere: radius must be a finite number > 0, got 0$"),
    (lambda: P.sphere(radius=-1.0), r"sphere: radius must be a finite number > 0, got -1\.0"),
    (lambda: P.sphere(radius=float("nan")), r"sphere: radius must be a finite number > 0"),
    (lambda: P.sphere(radius="big"), r"sphere: radius must be a finite number > 0, got 'big'"),
    (lambda: P.sphere(slices=2), r"^sphere: slices must be an integer >= 3, got 2$"),
    (lambda: P.sphere(slices=8.0), r"sphere: slices must be an integer >= 3, got 8\.0"),
    (lambda: P.sphere(slices=True), r"sphere: slices must be an integer >= 3, got True"),
    (lambda: P.sphere(stacks=1), r"sphere: stacks must be an integer >= 2, got 1"),
    (lambda: P.cube(size=0.0), r"cube: size must be a finite number > 0"),
    (lambda: P.plane(width=-2), r"plane: width must be a finite number > 0"),
    (lambda: P.plane(depth=float("inf")), r"plane: depth must be a finite number > 0"),
    (lambda: P.plane(segments=0), r"plane: segments must be an integer >= 1, got 0"),
    (lambda: P.cylinder(radius=0), r"cylinder: radius must be a finite number > 0"),
    (lambda: P.cylinder(height=-1), r"cylinder: height must be a finite number > 0"),
    (lambda: P.cylinder(slices=2), r"cylinder: slices must be an integer >= 3"),
    (lambda: P.cone(radius=-0.1), r"cone: radius must be a finite number > 0"),
    (lambda: P.cone(height=0), r"cone: height must be a finite number > 0"),
    (lambda: P.cone(slices=1), r"cone: slices must be an integer >= 3"),
    (lambda: P.torus(major_radius=0), r"torus: major_radius must be a finite number > 0"),
    (lambda: P.torus(minor_radius=-1), r"torus: minor_radius must be a finite number > 0"),
    (lambda: P.torus(1.0, 1.0), r"torus: minor_radius must be < major_radius, got 1\.0 >= 1\.0"),
    (lambda: P.torus(major_segments=2), r"torus: major_segments must be an integer >= 3"),
    (lambda: P.torus(minor_segments=2), r"torus: minor_segments must be an integer >= 3"),
])
def test_argument_validation(call, match):
    with pytest.raises(LuxelError, match=match) as info:
        call()
    assert "\n" not in str(info.value)


def test_numpy_scalars_accepted():
    m = P.sphere(np.float32(2.0), np.int64(8), np.int32(4))
    assert m.vertex_count == 2 * 8 + 3 * 9
