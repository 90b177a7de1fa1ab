"""End-to-end tests of lx.render against SPEC.md, with expected values worked by hand.

Every expected value here is computed independently with plain NumPy: the camera is
inverted by hand, eq. (26) is written out again below, the fill rule is evaluated in
exact integer arithmetic on the 1/256-pixel grid. Nothing calls luxel's internal
helpers to produce an expectation.

Two camera set-ups recur:

- ``pixel_camera(W, H)``: an orthographic camera whose window coordinates equal world
  x, y (SPEC §1: x_w = (x_ndc + 1) W/2, y_w = (y_ndc + 1) H/2, y up), so a triangle can
  be placed in window coordinates directly; pixel (col, row) has its centre at world
  (col + 0.5, H - row - 0.5). Its viewer direction V is the constant -forward = +z.
- a perspective camera, inverted by ``camera_rays``: the ray through each pixel centre.
"""

import math
import textwrap

import numpy as np
import pytest

import luxel as lx
from helpers.cameras import pixel_camera, pixel_centres
from helpers.nojit import with_and_without_jit
from helpers.model import dot as _dot, eq26, lx_material, point, unit as _unit  # noqa: F401

TOL = 1e-5


# ============================================================== reference maths

# ============================================================== cameras, by hand

def camera_rays(eye, target, up, fovy, W, H):
    """Ray through each pixel centre of a gluLookAt + gluPerspective camera.

    Returns (eye (3,), d (H, W, 3)) with d . forward == 1, so the point eye + t d has
    eye-space depth t (distance along the viewing direction).
    """
    eye = np.asarray(eye, float)
    f = _unit(np.asarray(target, float) - eye)
    s = _unit(np.cross(f, up))
    u = np.cross(s, f)
    xw, yw = pixel_centres(W, H)
    xn = 2 * xw / W - 1
    yn = 2 * yw / H - 1
    t = math.tan(fovy / 2)
    d = f + (xn * t * W / H)[..., None] * s + (yn * t)[..., None] * u
    return eye, d


def window_depth(t, near, far):
    """z_w = (z_ndc + 1)/2 of a point at eye-space depth t (z_eye = -t), gluPerspective."""
    ze = -np.asarray(t, float)
    zc = (far + near) / (near - far) * ze + 2 * far * near / (near - far)
    return (zc / -ze + 1) / 2


def hit_plane(eye, d, n, c):
    """Ray parameter t where eye + t d meets the plane n . p = c."""
    n = np.asarray(n, float)
    return (c - n @ eye) / _dot(d, n)


def bary3(P, a, b, c):
    """Barycentrics of points P (..., 3) in the 3D triangle abc (P assumed in its plane)."""
    a, b, c = (np.asarray(v, float) for v in (a, b, c))
    n = np.cross(b - a, c - a)
    nn = n @ n
    l0 = np.cross(c - b, P - b) @ n / nn
    l1 = np.cross(a - c, P - c) @ n / nn
    return np.stack([l0, l1, 1 - l0 - l1], axis=-1)


def bary2(px, py, a, b, c):
    """2D barycentrics of (px, py) in triangle abc (window coordinates)."""
    (ax, ay), (bx, by), (cx, cy) = a, b, c
    area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    l0 = ((cx - bx) * (py - by) - (cy - by) * (px - bx)) / area
    l1 = ((ax - cx) * (py - cy) - (ay - cy) * (px - cx)) / area
    return np.stack([l0, l1, 1 - l0 - l1], axis=-1)


def convex_hull(points):
    """Andrew's monotone chain, counter-clockwise, (K, 2)."""
    pts = sorted(map(tuple, np.asarray(points, float)))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def signed_distance_convex(poly, x, y):
    """Min over edges of the signed distance (> 0 inside) of (x, y) to a CCW convex polygon."""
    dist = np.full(np.shape(x), np.inf)
    for i in range(len(poly)):
        a, b = poly[i], poly[(i + 1) % len(poly)]
        e = b - a
        dist = np.minimum(dist, (e[0] * (y - a[1]) - e[1] * (x - a[0])) / np.hypot(*e))
    return dist


def reference_coverage(tri, W, H):
    """Exact fill rule of SPEC §1 for one window-space triangle, in integers.

    The vertices are snapped to 1/256 pixel (SPEC §1); a pixel centre strictly inside all
    three edges is covered; one exactly on an edge is covered only if that edge is a left
    edge (the interior lies towards +x) or a bottom edge (horizontal, interior towards +y).
    Independent of the winding. Returns bool (H, W), row 0 at the top.
    """
    S = 256
    v = np.rint(np.asarray(tri, float)[:, :2] * S).astype(np.int64)
    j, i = np.mgrid[0:H, 0:W]                     # j: window row from the bottom
    px, py = S * i + S // 2, S * j + S // 2
    ok = np.ones((H, W), bool)
    for k in range(3):
        a, b, c = v[k], v[(k + 1) % 3], v[(k + 2) % 3]
        nx, ny = -(b[1] - a[1]), b[0] - a[0]          # a normal of edge ab
        if nx * (c[0] - a[0]) + ny * (c[1] - a[1]) < 0:  # make it point inwards
            nx, ny = -nx, -ny
        owns = nx > 0 or (nx == 0 and ny > 0)            # left edge, or bottom edge
        e = nx * (px - a[0]) + ny * (py - a[1])
        ok &= (e > 0) | ((e == 0) & owns)
    if (v[1, 0] - v[0, 0]) * (v[2, 1] - v[0, 1]) == (v[1, 1] - v[0, 1]) * (v[2, 0] - v[0, 0]):
        ok[:] = False                                    # zero area after snapping
    return ok[::-1]


def rotation_matrix(seed):
    """A random proper rotation (4x4), from the QR decomposition of a Gaussian matrix."""
    rng = np.random.default_rng(seed)
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q @ np.diag(np.sign(np.diag(r)))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    M = np.eye(4)
    M[:3, :3] = q
    return M


def translation(tx, ty, tz):
    M = np.eye(4)
    M[:3, 3] = (tx, ty, tz)
    return M


def quad_mesh(corners, normals=None):
    """Two CCW triangles (0, 1, 2), (0, 2, 3) over four corners."""
    return lx.Mesh(np.asarray(corners, float), [[0, 1, 2], [0, 2, 3]], normals=normals)


def tri_mesh(a, b, c, z=0.0):
    return lx.Mesh([[a[0], a[1], z], [b[0], b[1], z], [c[0], c[1], z]], [[0, 1, 2]])


def flat_scene(mesh, colour=(1.0, 1.0, 1.0), ambient=1.0, **kw):
    """A scene showing ``mesh`` unlit: its colour is ka Ia = ``colour``."""
    scene = lx.Scene(ambient=ambient, **kw)
    scene.add(mesh, lx.Material(diffuse=colour))
    return scene


# ============================================================== 1. eq. (26) on a lit plane

W1, H1 = 40, 32
EYE1, TARGET1, UP1, FOVY1 = (0.7, -4.0, 3.0), (0.0, 0.8, 0.0), (0.0, 1.0, 0.0), math.radians(50)
BIG = 40.0


def plane_z0(size=BIG):
    """A big quad in z = 0 facing +z."""
    return quad_mesh([[-size, -size, 0], [size, -size, 0], [size, size, 0], [-size, size, 0]],
                     normals=np.tile([0.0, 0.0, 1.0], (4, 1)))


def render_plane(mat, lights, Ia, model="phong", camera=None, shading="phong", W=W1, H=H1,
                 size=BIG, far=200.0):
    """Render the z = 0 plane lit by ``lights`` (reference tuples), through a perspective camera.

    Returns (frame, expected colour (H, W, 3) unclamped, mask of pixels that see the plane).
    """
    eye, target, up, fovy = camera or (EYE1, TARGET1, UP1, FOVY1)
    scene = lx.Scene(ambient=Ia)
    scene.add(plane_z0(size), lx_material(mat))
    for light in lights:
        if light[0] == "point":
            scene.add_light(lx.PointLight(position=light[1], intensity=light[2], attenuation=light[3]))
        elif light[0] == "dir":
            scene.add_light(lx.DirectionalLight(direction=light[1], intensity=light[2]))
        else:
            scene.add_light(lx.SpotLight(position=light[1], direction=light[2], intensity=light[3],
                                         cutoff=light[4], exponent=light[5], attenuation=light[6]))
    cam = lx.Camera(eye=eye, target=target, up=up, fovy=fovy, near=0.1, far=far)
    frame = lx.render(scene, cam, width=W, height=H, shading=shading, specular=model)
    e, d = camera_rays(eye, target, up, fovy, W, H)
    t = hit_plane(e, d, (0, 0, 1), 0.0)
    P = e + t[..., None] * d
    mask = (t > 0) & (t < 0.999 * far) & (np.abs(P[..., 0]) < size - 1) & (np.abs(P[..., 1]) < size - 1)
    expected = eq26(P, np.array([0.0, 0.0, 1.0]), e - P, mat, lights, Ia, model)
    return frame, expected, mask


def assert_plane_matches(frame, expected, mask, tol=TOL):
    assert mask.sum() > 0.5 * mask.size
    assert np.all(frame.face_id[mask] >= 0)
    assert expected[mask].max() < 1.0, "test set-up: keep unclamped values below 1"
    err = np.abs(frame.color[mask] - expected[mask]).max()
    assert err < tol, f"max |colour - eq. (26)| = {err:.3g}"


MAT_FULL = {"ka": (0.3, 0.3, 0.3), "kd": (0.5, 0.5, 0.5), "ks": (0.4, 0.4, 0.4), "n": 20.0}
LIGHT_FULL = point((0.5, 1.0, 1.5), Ip=1.2, d0=0.8)


def test_plane_full_model_matches_eq26_at_every_pixel():
    frame, expected, mask = render_plane(MAT_FULL, [LIGHT_FULL], 0.25)
    assert_plane_matches(frame, expected, mask)
    # each term matters: dropping any one moves some pixel well beyond the tolerance
    for drop in ("ka", "kd", "ks"):
        m = dict(MAT_FULL, **{drop: (0.0, 0.0, 0.0)})
        e, d = camera_rays(EYE1, TARGET1, UP1, FOVY1, W1, H1)
        P = e + hit_plane(e, d, (0, 0, 1), 0.0)[..., None] * d
        other = eq26(P, (0, 0, 1.0), e - P, m, [LIGHT_FULL], 0.25)
        assert np.abs(other - expected)[mask].max() > 0.02, drop


def test_plane_chosen_pixel_by_hand():
    """One pixel worked through completely, no vectorised helpers."""
    W, H = W1, H1
    col, row = 23, 11
    eye = np.array(EYE1)
    f = np.array(TARGET1) - eye
    f /= np.linalg.norm(f)
    s = np.cross(f, UP1)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    xn = 2 * (col + 0.5) / W - 1
    yn = 2 * (H - row - 0.5) / H - 1
    th = math.tan(FOVY1 / 2)
    d = f + xn * th * (W / H) * s + yn * th * u
    P = eye - eye[2] / d[2] * d                     # on z = 0
    N = np.array([0.0, 0.0, 1.0])
    Lv = np.array(LIGHT_FULL[1]) - P
    dist = np.linalg.norm(Lv)
    L = Lv / dist
    V = (eye - P) / np.linalg.norm(eye - P)
    R = 2 * N * (N @ L) - L
    att = 1 / (dist + 0.8)
    I = 0.3 * 0.25 + 1.2 * (0.5 * (N @ L) * att + 0.4 * max(R @ V, 0) ** 20 * att)
    frame, _, _ = render_plane(MAT_FULL, [LIGHT_FULL], 0.25)
    np.testing.assert_allclose(frame.color[row, col], [I, I, I], atol=TOL)


def test_plane_through_a_rolled_camera():
    """A camera whose up vector is not +y (rolled image), non-square pixels grid."""
    cam = ((2.0, -3.0, 2.5), (0.2, 0.4, 0.0), (0.6, 0.4, 0.7), math.radians(65))
    frame, expected, mask = render_plane(MAT_FULL, [LIGHT_FULL], 0.25, camera=cam, W=36, H=44)
    assert_plane_matches(frame, expected, mask)


def test_plane_ks_zero_is_ambient_plus_lambert():
    mat = {"ka": 0.2, "kd": 0.6, "ks": 0.0, "n": 20.0}
    frame, expected, mask = render_plane(mat, [LIGHT_FULL], 0.3)
    assert_plane_matches(frame, expected, mask)


def test_plane_kd_zero_is_specular_only():
    mat = {"ka": 0.0, "kd": 0.0, "ks": 0.9, "n": 12.0}
    frame, expected, mask = render_plane(mat, [LIGHT_FULL], 0.3)
    assert_plane_matches(frame, expected, mask)
    assert frame.color[mask].max() > 0.1           # the highlight is there
    assert frame.color[mask].min() < 1e-3          # and nothing else lights the plane


def test_ambient_defaults_to_diffuse():
    kd = (0.6, 0.3, 0.9)
    Ia = (0.5, 0.8, 0.4)
    frame, expected, mask = render_plane({"kd": kd}, [], Ia)
    np.testing.assert_allclose(frame.color[mask], np.broadcast_to(np.multiply(kd, Ia), (mask.sum(), 3)),
                               atol=TOL)
    frame, _, mask = render_plane({"ka": (0.1, 0.2, 0.3), "kd": kd}, [], Ia)
    np.testing.assert_allclose(frame.color[mask][0], np.multiply((0.1, 0.2, 0.3), Ia), atol=TOL)


def test_emission_adds_to_ambient():
    mat = {"ka": 0.2, "kd": 0.5, "ke": (0.1, 0.0, 0.3)}
    frame, expected, mask = render_plane(mat, [], 0.5)
    np.testing.assert_allclose(frame.color[mask][0], [0.2, 0.1, 0.4], atol=TOL)


@pytest.mark.parametrize("d0", [0.25, 1.0, 3.0])
def test_attenuation_one_over_d_plus_d0(d0):
    mat = {"ka": 0.1, "kd": 0.7, "ks": 0.3, "n": 8.0}
    light = point((-0.5, 2.0, 1.2), Ip=0.9, d0=d0)
    frame, expected, mask = render_plane(mat, [light], 0.2)
    assert_plane_matches(frame, expected, mask)


def test_general_attenuation_kc_kl_kq():
    mat = {"ka": 0.1, "kd": 0.7, "ks": 0.3, "n": 8.0}
    light = ("point", (-0.5, 2.0, 1.2), 1.5, (0.5, 0.3, 0.2))
    frame, expected, mask = render_plane(mat, [light], 0.2)
    assert_plane_matches(frame, expected, mask)
    # and it is not the d0 model with kc as d0
    other = render_plane(mat, [point((-0.5, 2.0, 1.2), 1.5, 0.5)], 0.2)[1]
    assert np.abs(other - expected)[mask].max() > 0.05


def test_per_channel_coefficients():
    mat = {"ka": (0.2, 0.5, 0.05), "kd": (0.7, 0.3, 0.1), "ks": (0.1, 0.4, 0.25), "n": 15.0}
    light = point((0.3, 1.5, 1.0), Ip=(0.9, 0.5, 1.4), d0=1.0)
    frame, expected, mask = render_plane(mat, [light], (0.1, 0.3, 0.2))
    assert_plane_matches(frame, expected, mask)
    assert np.ptp(frame.color[mask].mean(axis=0)) > 0.05   # channels really differ


def test_two_lights_sum():
    mat = {"ka": 0.2, "kd": 0.4, "ks": 0.2, "n": 10.0}
    a = point((1.5, 0.0, 1.0), Ip=(0.8, 0.2, 0.5), d0=1.0)
    b = point((-1.5, 2.5, 2.0), Ip=(0.1, 0.7, 0.4), d0=0.5)
    Ia = 0.3
    fa, ea, mask = render_plane(mat, [a], Ia)
    fb, eb, _ = render_plane(mat, [b], Ia)
    fab, eab, _ = render_plane(mat, [a, b], Ia)
    assert_plane_matches(fab, eab, mask)
    ambient = 0.2 * 0.3
    np.testing.assert_allclose(fab.color[mask], fa.color[mask] + fb.color[mask] - ambient, atol=3e-5)


def test_light_behind_plane_gives_ambient_only_and_no_specular():
    """Grazing light from below, grazing viewer above: R.V ~ 1 although N.L < 0."""
    cam = ((-20.0, 0.0, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), math.radians(4))
    mat = {"ka": 0.3, "kd": 0.6, "ks": 1.0, "n": 5.0}
    light = point((20.0, 0.0, -1.0), Ip=1.0, d0=1.0)
    frame, expected, mask = render_plane(mat, [light], 0.5, camera=cam)
    np.testing.assert_allclose(expected[mask], 0.15, atol=1e-12)   # reference: ambient only
    # sanity: a model that only clamped the diffuse term would show a strong highlight here
    e, d = camera_rays(*cam[:3], cam[3], W1, H1)
    P = e + hit_plane(e, d, (0, 0, 1), 0.0)[..., None] * d
    L = _unit(np.array(light[1]) - P)
    R = 2 * np.array([0, 0, 1.0]) * L[..., 2:3] - L
    between = mask & (P[..., 0] < 15.0)
    assert between.sum() > 100
    assert (_dot(R, _unit(e - P))[between] > 0.9).all()
    assert_plane_matches(frame, expected, mask)
    # the same with Blinn: N.H > 0 there too, still nothing
    frame, _, _ = render_plane(mat, [light], 0.5, camera=cam, model="blinn")
    np.testing.assert_allclose(frame.color[mask], 0.15, atol=TOL)


def test_light_directly_below_plane():
    mat = {"ka": 0.3, "kd": 0.6, "ks": 1.0, "n": 5.0}
    frame, expected, mask = render_plane(mat, [point((0.0, 1.0, -0.5))], 0.5)
    np.testing.assert_allclose(frame.color[mask], 0.15, atol=TOL)


def test_directional_light_has_no_attenuation():
    mat = {"ka": 0.1, "kd": 0.6, "ks": 0.3, "n": 10.0}
    light = ("dir", (0.3, -0.4, -1.0), (0.8, 0.6, 0.4))
    frame, expected, mask = render_plane(mat, [light], 0.2)
    assert_plane_matches(frame, expected, mask)
    # Lambert part is the same at every pixel: kd Ip N.L with L = -direction
    nl = 1.0 / np.linalg.norm((0.3, -0.4, -1.0))
    assert np.isclose(expected[mask][:, 0].min(), 0.1 * 0.2 + 0.6 * 0.8 * nl, atol=1e-3)


def test_spot_light_inside_and_outside_cone():
    mat = {"ka": 0.2, "kd": 0.7, "ks": 0.3, "n": 10.0}
    pos, direction = (0.0, 1.0, 2.0), (0.0, 0.3, -1.0)
    cutoff = math.radians(25)
    light = ("spot", pos, direction, 1.5, cutoff, 3.0, (1.0, 0.5, 0.0))
    frame, expected, mask = render_plane(mat, [light], 0.4)
    assert_plane_matches(frame, expected, mask)
    # both regions are in the picture: outside the cone exactly ambient, inside brighter
    e, d = camera_rays(EYE1, TARGET1, UP1, FOVY1, W1, H1)
    P = e + hit_plane(e, d, (0, 0, 1), 0.0)[..., None] * d
    cos_phi = _dot(_unit(P - np.array(pos)), _unit(direction))
    outside = mask & (cos_phi < math.cos(cutoff) - 1e-3)
    inside = mask & (cos_phi > math.cos(cutoff) + 1e-3)
    assert outside.sum() > 20 and inside.sum() > 20
    np.testing.assert_allclose(frame.color[outside], 0.2 * 0.4, atol=TOL)
    assert (frame.color[inside][:, 0] > 0.2 * 0.4 + 0.01).all()


def test_blinn_and_phong_specular():
    mat = {"ka": 0.0, "kd": 0.1, "ks": 0.8, "n": 30.0}
    light = point((0.8, 1.5, 1.2), Ip=1.0, d0=0.5)
    fp, ep, mask = render_plane(mat, [light], 0.0, model="phong")
    fb, eb, _ = render_plane(mat, [light], 0.0, model="blinn")
    assert_plane_matches(fp, ep, mask)
    assert_plane_matches(fb, eb, mask)
    assert np.abs(ep - eb)[mask].max() > 0.05          # the two models differ measurably
    assert np.abs(fp.color - fb.color)[mask].max() > 0.05


def test_huge_plane_clipped_by_the_guard_band_still_shades_exactly():
    """Vertices 10^3 units away: the quad's near-plane cut lands far outside the guard band
    (|x| >> g w at w = near), so it is cut by the guard planes too, and the pieces'
    positions still interpolate to the point each pixel sees."""
    frame, expected, mask = render_plane(MAT_FULL, [LIGHT_FULL], 0.25, size=1e3, far=1e3)
    assert_plane_matches(frame, expected, mask, tol=2e-5)


def test_normals_transform_by_inverse_transpose():
    """A node with a non-uniform scale: normals go by the inverse transpose (SPEC §2)."""
    n_local = _unit([1.0, 0.0, 1.0])
    mesh = quad_mesh([[-40, -40, 0], [40, -40, 0], [40, 40, 0], [-40, 40, 0]],
                     normals=np.tile(n_local, (4, 1)))
    M = np.diag([3.0, 0.5, 1.0, 1.0])
    mat = {"ka": 0.1, "kd": 0.6, "ks": 0.3, "n": 10.0}
    light = point((0.5, 1.0, 2.0), Ip=1.0, d0=1.0)
    scene = lx.Scene(ambient=0.2)
    scene.add(mesh, lx_material(mat), transform=M)
    scene.add_light(lx.PointLight(position=light[1], intensity=light[2], d0=1.0))
    frame = lx.render(scene, lx.Camera(eye=EYE1, target=TARGET1, fovy=FOVY1), width=W1, height=H1,
                      shading="phong")
    e, d = camera_rays(EYE1, TARGET1, UP1, FOVY1, W1, H1)
    P = e + hit_plane(e, d, (0, 0, 1), 0.0)[..., None] * d
    n_world = np.linalg.inv(M[:3, :3]).T @ n_local            # ∝ (1/3, 0, 1)
    expected = eq26(P, n_world, e - P, mat, [light], 0.2)
    naive = eq26(P, M[:3, :3] @ n_local, e - P, mat, [light], 0.2)
    mask = frame.face_id >= 0
    assert mask.sum() > 0.8 * mask.size
    assert np.abs(naive - expected)[mask].max() > 0.05
    assert np.abs(frame.color[mask] - expected[mask]).max() < TOL


# ============================================================== 2. flat shading

def sphere_scene(slices, stacks, mat, light, Ia=0.2, transform=None):
    scene = lx.Scene(ambient=Ia)
    mesh = lx.primitives.sphere(radius=1.0, slices=slices, stacks=stacks)
    scene.add(mesh, lx_material(mat), transform=transform)
    scene.add_light(lx.PointLight(position=light[1], intensity=light[2], attenuation=light[3]))
    return scene, mesh


def test_flat_one_colour_per_face_equal_to_model_at_centroid():
    mat = {"ka": 0.3, "kd": (0.7, 0.4, 0.2), "ks": 0.5, "n": 10.0}
    light = point((2.0, 3.0, 4.0), Ip=1.0, d0=1.0)
    scene, mesh = sphere_scene(10, 6, mat, light, Ia=0.3)
    eye = (0.3, 0.5, 3.5)
    cam = lx.Camera(eye=eye, target=(0, 0, 0), fovy=math.radians(45))
    frame = lx.render(scene, cam, width=64, height=56, shading="flat")
    ids = frame.face_id
    seen = np.unique(ids[ids >= 0])
    assert len(seen) > 20
    for f in seen:
        group = frame.color[ids == f]
        assert np.ptp(group, axis=0).max() == 0.0, f"face {f} has more than one colour"
    # every visible face: model at its centroid, face normal (b - a) x (c - a), V to the eye
    p = mesh.positions[mesh.faces]                            # (F, 3, 3), identity transform
    centroid = p.mean(axis=1)
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    expected = np.clip(eq26(centroid, normal, np.asarray(eye) - centroid, mat, [light], 0.3), 0, 1)
    err = np.abs(frame.color[ids >= 0] - expected[ids[ids >= 0]]).max()
    assert err < TOL
    # the vertex normals (exact sphere normals) would give another colour: the test can tell
    vn = mesh.normals[mesh.faces].mean(axis=1)
    other = np.clip(eq26(centroid, vn, np.asarray(eye) - centroid, mat, [light], 0.3), 0, 1)
    assert np.abs(other - expected)[seen].max() > 0.01


def test_flat_chosen_face_by_hand():
    """One triangle, flat shaded: its colour worked out in full."""
    a, b, c = np.array([-1.0, -0.8, 0.0]), np.array([1.2, -0.5, -0.6]), np.array([0.1, 1.0, 0.4])
    mesh = lx.Mesh([a, b, c], [[0, 1, 2]], normals=[[0, 0, 1], [1, 0, 0], [0, 1, 0]])
    scene = lx.Scene(ambient=0.1)
    scene.add(mesh, lx.Material(diffuse=0.6, specular=0.5, shininess=4.0))
    scene.add_light(lx.PointLight(position=(1.0, 2.0, 3.0), intensity=0.9, d0=2.0))
    eye = np.array([0.0, 0.0, 4.0])
    frame = lx.render(scene, lx.Camera(eye=eye), width=48, height=48, shading="flat")
    P = (a + b + c) / 3
    N = np.cross(b - a, c - a)
    N /= np.linalg.norm(N)
    Lv = np.array([1.0, 2.0, 3.0]) - P
    d = np.linalg.norm(Lv)
    L = Lv / d
    V = (eye - P) / np.linalg.norm(eye - P)
    R = 2 * (N @ L) * N - L
    I = 0.6 * 0.1 + 0.9 * (0.6 * (N @ L) + 0.5 * max(R @ V, 0.0) ** 4) / (d + 2.0)
    assert 0 < I < 1
    covered = frame.face_id == 0
    assert covered.sum() > 100
    np.testing.assert_allclose(frame.color[covered], np.full((covered.sum(), 3), I), atol=TOL)


def test_mirrored_node_keeps_its_outside_front_facing():
    """scale(-1, 1, 1) turns a closed mesh's windings clockwise; the scene graph keeps its
    outside visible with culling on, and flat colours still use the outward normal."""
    mesh = lx.primitives.sphere(slices=10, stacks=6)
    M = np.diag([-1.0, 1.0, 1.0, 1.0]) @ rotation_matrix(21)
    mat = {"ka": 0.3, "kd": (0.7, 0.4, 0.2), "ks": 0.5, "n": 10.0}
    light = point((2.0, 3.0, 4.0), Ip=1.0, d0=1.0)
    scene = lx.Scene(ambient=0.3)
    scene.add(mesh, lx_material(mat), transform=M)
    scene.add_light(lx.PointLight(position=light[1], intensity=light[2], d0=1.0))
    eye = np.array([0.0, 0.0, 3.5])
    W = H = 48
    frame = lx.render(scene, lx.Camera(eye=eye, fovy=math.radians(45)), width=W, height=H,
                      shading="flat")
    world = mesh.positions @ M[:3, :3].T
    hull = convex_hull(_perspective_project(world, 3.5, math.radians(45), W, H))
    xw, yw = pixel_centres(W, H)
    inside = signed_distance_convex(hull, xw, yw) > 0.05
    assert (frame.coverage[inside] == 1).all()
    # the faces seen are the ones nearest the eye, lit with their outward normals
    p = world[mesh.faces]
    centroid = p.mean(axis=1)
    outward = -np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])      # mirrored: the order flips
    assert (np.einsum("ij,ij->i", outward, centroid) > 0).all()
    expected = np.clip(eq26(centroid, outward, eye - centroid, mat, [light], 0.3), 0, 1)
    ids = frame.face_id[inside]
    assert (np.einsum("ij,ij->i", outward[ids], eye - centroid[ids]) > 0).all()
    assert np.abs(frame.color[inside] - expected[ids]).max() < TOL


# ============================================================== 3. Gouraud

def test_gouraud_vertex_colours_and_barycentric_interpolation():
    W = H = 32
    # a 3x3 grid of vertices at pixel centres, 8 triangles, z varying, normals varying
    xs, ys = [4.5, 15.5, 27.5], [3.5, 14.5, 28.5]
    rng = np.random.default_rng(7)
    pos, nrm = [], []
    for j, y in enumerate(ys):
        for i, x in enumerate(xs):
            pos.append([x, y, rng.uniform(-2, 2)])
            nrm.append(_unit([rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), 1.0]))
    nrm[4] = _unit([0.0, 0.1, 1.0])       # the centre vertex faces the light: over-bright
    pos, nrm = np.array(pos), np.array(nrm)
    faces = []
    for j in range(2):
        for i in range(2):
            a, b, c, d = 3 * j + i, 3 * j + i + 1, 3 * (j + 1) + i + 1, 3 * (j + 1) + i
            faces += [[a, b, c], [a, c, d]]
    mesh = lx.Mesh(pos, faces, normals=nrm)
    mat = {"ka": 0.3, "kd": (0.9, 0.6, 0.3), "ks": 0.8, "n": 6.0}
    light = point((16.0, 15.0, 12.0), Ip=(16.0, 10.0, 5.0), d0=1.0)
    scene = lx.Scene(ambient=0.4)
    scene.add(mesh, lx_material(mat))
    scene.add_light(lx.PointLight(position=light[1], intensity=light[2], d0=1.0))
    frame = lx.render(scene, pixel_camera(W, H), width=W, height=H, shading="gouraud")

    raw = eq26(pos, nrm, np.array([0.0, 0.0, 1.0]), mat, [light], 0.4)   # V = -forward = +z
    vcol = np.clip(raw, 0, 1)
    assert raw.max() > 1.2 and raw.min() < 0.9, "test set-up: some vertex colours are clamped"

    # at each vertex pixel that is drawn, the colour is that vertex's (clamped) colour
    drawn_vertices = 0
    for v in range(len(pos)):
        col, row = int(pos[v, 0]), H - 1 - int(pos[v, 1])
        if frame.face_id[row, col] >= 0:
            drawn_vertices += 1
            np.testing.assert_allclose(frame.color[row, col], vcol[v], atol=TOL)
    assert frame.face_id[H - 1 - 14, 15] >= 0          # the interior vertex is always owned
    assert drawn_vertices >= 2

    # everywhere: barycentric interpolation (window space == perspective-correct, w = 1)
    xw, yw = pixel_centres(W, H)
    F = np.asarray(faces)
    covered = frame.face_id >= 0
    assert covered.sum() > 400
    f = frame.face_id[covered]
    tri = pos[F[f]]                                          # (n, 3, 3)
    lam = np.stack([bary2(x, y, t[0, :2], t[1, :2], t[2, :2])
                    for x, y, t in zip(xw[covered], yw[covered], tri)])
    assert lam.min() > -1e-9
    expected = np.einsum("nk,nkc->nc", lam, vcol[F[f]])
    err = np.abs(frame.color[covered] - expected).max()
    assert err < TOL, err
    # interpolating before clamping would be different: the test sees the clamp
    unclamped_first = np.clip(np.einsum("nk,nkc->nc", lam, raw[F[f]]), 0, 1)
    assert np.abs(unclamped_first - expected).max() > 0.05
    # the same faces wound clockwise, drawn with culling off: same pixels, same colours
    back = lx.Scene(ambient=0.4)
    back.add(lx.Mesh(pos, F[:, ::-1], normals=nrm), lx_material(mat))
    back.add_light(lx.PointLight(position=light[1], intensity=light[2], d0=1.0))
    for shading in ("gouraud", "phong"):
        ccw = lx.render(scene, pixel_camera(W, H), width=W, height=H, shading=shading)
        cw = lx.render(back, pixel_camera(W, H), width=W, height=H, shading=shading,
                       cull_backfaces=False)
        assert np.array_equal(cw.face_id, ccw.face_id)
        np.testing.assert_allclose(cw.color, ccw.color, atol=1e-6)


def test_shading_does_not_depend_on_threads_or_the_frame_before():
    """Flat lights runs of pixels and Gouraud lights each vertex once per thread (relighting
    those another thread marked): the picture must not depend on how many threads there
    are, nor on the per-vertex scratch a previous frame left in the buffer pool."""
    import numba
    sphere = lx.primitives.sphere(slices=48, stacks=24)
    scene, dimmer = lx.Scene(ambient=0.2), lx.Scene(ambient=0.1)  # same mesh, other colours
    for s, light in ((scene, (8, 8, 8)), (dimmer, (2, 1, 1))):
        s.add(sphere, lx.Material(diffuse=(0.7, 0.4, 0.2), specular=0.8, shininess=30))
        s.add_light(lx.PointLight(position=(2, 3, 4), intensity=light))
    cam = lx.Camera(eye=(0, 0, 3), fovy=math.radians(45))
    threads = numba.get_num_threads()
    try:
        for shading in ("flat", "gouraud", "phong"):
            numba.set_num_threads(1)
            one = lx.render(scene, cam, width=120, height=90, shading=shading)
            numba.set_num_threads(threads)
            other = lx.render(dimmer, cam, width=120, height=90, shading=shading)
            del other  # its buffers go back to the pool, scratch and all
            many = lx.render(scene, cam, width=120, height=90, shading=shading)
            again = lx.render(scene, cam, width=120, height=90, shading=shading)
            assert (one.face_id >= 0).sum() > 3000
            for frame in (many, again):
                assert np.array_equal(frame.face_id, one.face_id)
                assert np.array_equal(frame.color, one.color), shading
    finally:
        numba.set_num_threads(threads)


# ============================================================== 4. Phong vs Gouraud

def _sphere_pair(slices, stacks, n):
    mat = {"ka": 0.2, "kd": (0.6, 0.3, 0.3), "ks": 0.8, "n": n}
    light = point((2.0, 2.5, 4.0), Ip=1.5, d0=1.0)
    scene, _ = sphere_scene(slices, stacks, mat, light)
    cam = lx.Camera(eye=(0, 0, 3.2), fovy=math.radians(45))
    g = lx.render(scene, cam, width=96, height=96, shading="gouraud")
    p = lx.render(scene, cam, width=96, height=96, shading="phong")
    assert np.array_equal(g.face_id, p.face_id)
    m = g.face_id >= 0
    return np.abs(g.color[m] - p.color[m])


def test_phong_and_gouraud_agree_on_dense_sphere():
    diff = _sphere_pair(128, 64, 20.0)
    assert diff.mean() < 2 / 255


def test_phong_and_gouraud_differ_on_coarse_sphere():
    diff = _sphere_pair(8, 4, 100.0)
    assert diff.max() > 0.1


# ============================================================== 5. watertightness

def _perspective_project(points, eye_z, fovy, W, H):
    """Window x, y of world points for a camera at (0, 0, eye_z) looking down -z, y up."""
    t = math.tan(fovy / 2)
    depth = eye_z - points[:, 2]
    xn = points[:, 0] / depth / (t * W / H)
    yn = points[:, 1] / depth / t
    return np.stack([(xn + 1) * W / 2, (yn + 1) * H / 2], axis=1)


@pytest.mark.parametrize("shape,seed", [("sphere", 1), ("sphere", 2), ("cube", 3), ("cube", 4)])
def test_convex_closed_mesh_covered_once_front_twice_total(shape, seed):
    W, H = 80, 64
    fovy = math.radians(40)
    mesh = lx.primitives.sphere(slices=24, stacks=12) if shape == "sphere" else lx.primitives.cube(1.6)
    M = rotation_matrix(seed)
    scene = lx.Scene(ambient=1.0)
    scene.add(mesh, lx.Material(diffuse=1.0), transform=M)
    cam = lx.Camera(eye=(0, 0, 4.0), fovy=fovy)
    world = mesh.positions @ M[:3, :3].T
    hull = convex_hull(_perspective_project(world, 4.0, fovy, W, H))
    xw, yw = pixel_centres(W, H)
    dist = signed_distance_convex(hull, xw, yw)
    inside, outside = dist > 0.05, dist < -0.05
    assert inside.sum() > 500
    front = lx.render(scene, cam, width=W, height=H, shading="flat")
    both = lx.render(scene, cam, width=W, height=H, shading="flat", cull_backfaces=False)
    # no hole anywhere inside the silhouette, nothing outside it
    assert (front.face_id[inside] >= 0).all()
    assert (front.face_id[outside] == -1).all()
    # convex: exactly one front face and one back face over every interior pixel
    assert (front.coverage[inside] == 1).all(), np.unique(front.coverage[inside])
    assert (both.coverage[inside] == 2).all(), np.unique(both.coverage[inside])
    assert (both.coverage[outside] == 0).all()
    assert front.coverage.max() <= 1


@pytest.mark.parametrize("seed", [11, 12, 13])
def test_jittered_rotated_grid_is_watertight(seed):
    """A planar grid with jittered interior vertices and random windings, randomly rotated:
    with culling off every pixel of its projected outline is covered exactly once."""
    W, H = 72, 60
    fovy = math.radians(50)
    rng = np.random.default_rng(seed)
    n = 9
    g = np.linspace(-1.2, 1.2, n + 1)
    X, Y = np.meshgrid(g, g)
    h = g[1] - g[0]
    interior = np.zeros_like(X, bool)
    interior[1:-1, 1:-1] = True
    X = X + np.where(interior, rng.uniform(-0.3, 0.3, X.shape) * h, 0)
    Y = Y + np.where(interior, rng.uniform(-0.3, 0.3, Y.shape) * h, 0)
    local = np.stack([X.ravel(), Y.ravel(), np.zeros(X.size)], axis=1)
    faces = []
    for j in range(n):
        for i in range(n):
            a, b = j * (n + 1) + i, j * (n + 1) + i + 1
            c, d = b + n + 1, a + n + 1
            tris = [[a, b, c], [a, c, d]] if rng.random() < 0.5 else [[a, b, d], [b, c, d]]
            for t in tris:
                faces.append(t[::-1] if rng.random() < 0.3 else t)   # random windings
    for k in range(100):                      # a random rotation not too edge-on
        M = rotation_matrix(seed * 100 + k)
        if abs(M[2, 2]) > 0.45:
            break
    world = local @ M[:3, :3].T
    mesh = lx.Mesh(world, faces)
    scene = flat_scene(mesh)
    cam = lx.Camera(eye=(0, 0, 4.0), fovy=fovy)
    frame = lx.render(scene, cam, width=W, height=H, shading="flat", cull_backfaces=False)
    corners = np.array([[-1.2, -1.2, 0], [1.2, -1.2, 0], [1.2, 1.2, 0], [-1.2, 1.2, 0]]) @ M[:3, :3].T
    outline = convex_hull(_perspective_project(corners, 4.0, fovy, W, H))
    xw, yw = pixel_centres(W, H)
    dist = signed_distance_convex(outline, xw, yw)
    inside, outside = dist > 0.05, dist < -0.05
    assert inside.sum() > 300
    assert (frame.coverage[inside] == 1).all(), np.unique(frame.coverage[inside], return_counts=True)
    assert (frame.coverage[outside] == 0).all()
    assert frame.coverage.max() <= 1


def test_pixel_aligned_tessellated_plane_coverage_exactly_one():
    """Vertices on pixel centres and pixel corners, diagonals through pixel centres, mixed
    windings, culling off: coverage == 1 exactly on the analytic footprint, 0 elsewhere."""
    W = H = 32
    xs = [4.5, 6.0, 8.5, 9.0, 12.5, 15.5, 16.0, 20.5, 24.0, 27.5]   # centres and edges
    ys = [3.5, 5.0, 7.5, 8.0, 11.0, 14.5, 19.5, 22.0, 26.5]
    pos = np.array([[x, y, 0.0] for y in ys for x in xs])
    nx = len(xs)
    faces = []
    rng = np.random.default_rng(5)
    for j in range(len(ys) - 1):
        for i in range(nx - 1):
            a, b = j * nx + i, j * nx + i + 1
            c, d = b + nx, a + nx
            tris = [[a, b, c], [a, c, d]] if (i + j) % 2 else [[a, b, d], [b, c, d]]
            for t in tris:
                faces.append(t[::-1] if rng.random() < 0.4 else t)
    mesh = lx.Mesh(pos, faces)
    frame = lx.render(flat_scene(mesh), pixel_camera(W, H), width=W, height=H, shading="flat",
                      cull_backfaces=False)
    # footprint: x in [4.5, 27.5), y in [3.5, 26.5): left/bottom edges in, right/top out
    xw, yw = pixel_centres(W, H)
    footprint = (xw >= 4.5) & (xw < 27.5) & (yw >= 3.5) & (yw < 26.5)
    assert np.array_equal(frame.coverage, footprint.astype(np.int32)), \
        np.argwhere(frame.coverage != footprint)
    # and each covered pixel is owned by the one triangle the exact fill rule gives it
    expect_id = np.full((H, W), -1)
    for k, f in enumerate(faces):
        m = reference_coverage(pos[f, :2], W, H)
        assert not (m & (expect_id >= 0)).any()
        expect_id[m] = k
    assert np.array_equal(frame.face_id, expect_id)


def test_fan_around_pixel_centre_owned_once():
    W = H = 24
    c = np.array([12.5, 11.5])
    ring = np.array([[18.5, 11.5], [18.5, 17.5], [12.5, 17.5], [6.5, 17.5], [6.5, 11.5],
                     [6.5, 5.5], [12.5, 5.5], [18.5, 5.5]])
    pos = np.vstack([c, ring])
    pos = np.hstack([pos, np.zeros((9, 1))])
    faces = [[0, 1 + k, 1 + (k + 1) % 8] for k in range(8)]
    frame = lx.render(flat_scene(lx.Mesh(pos, faces)), pixel_camera(W, H), width=W, height=H)
    xw, yw = pixel_centres(W, H)
    footprint = (xw >= 6.5) & (xw < 18.5) & (yw >= 5.5) & (yw < 17.5)
    assert np.array_equal(frame.coverage, footprint.astype(np.int32))
    assert frame.coverage[H - 1 - 11, 12] == 1


# ============================================================== 6. fill rule

FILL_TRIANGLES = {
    # vertical left edge x = 5.5 through centres: column 5 is drawn
    "left_vertical": [(5.5, 3.5), (14.5, 9.5), (5.5, 17.5)],
    # vertical right edge x = 15.5: column 15 is not
    "right_vertical": [(15.5, 3.5), (15.5, 17.5), (4.5, 10.0)],
    # horizontal bottom edge y = 4.5: row 4 drawn; horizontal top edge y = 16.5: row 16 not
    "bottom_horizontal": [(3.5, 4.5), (17.5, 4.5), (10.5, 16.0)],
    "top_horizontal": [(3.5, 16.5), (10.0, 3.5), (17.5, 16.5)],
    # sloped edges through many centres (slope 1 and 2) on both sides
    "sloped": [(4.5, 2.5), (18.5, 16.5), (4.5, 16.5)],
    "sloped2": [(10.5, 1.5), (17.5, 15.5), (3.5, 15.5)],
    # a thin sliver along a diagonal of centres
    "sliver": [(2.5, 2.5), (18.5, 18.5), (2.5, 3.5)],
}


@pytest.mark.parametrize("name", sorted(FILL_TRIANGLES))
@pytest.mark.parametrize("flip", [False, True])
def test_fill_rule_left_bottom_edges_belong(name, flip):
    W = H = 20
    tri = np.array(FILL_TRIANGLES[name], float)
    if flip:
        tri = tri[::-1]
    expected = reference_coverage(tri, W, H)
    frame = lx.render(flat_scene(tri_mesh(*tri)), pixel_camera(W, H), width=W, height=H,
                      shading="flat", cull_backfaces=False)
    got = frame.coverage == 1
    assert np.array_equal(got, expected), (np.argwhere(got & ~expected), np.argwhere(~got & expected))
    assert np.array_equal(frame.face_id == 0, expected)


def test_fill_rule_explicit_pixels():
    """The rule spelled out on pixels, independent of the reference rasterizer."""
    W = H = 20
    cam = pixel_camera(W, H)

    def covered(tri, col, j):       # j: window row from the bottom
        f = lx.render(flat_scene(tri_mesh(*tri)), cam, width=W, height=H, cull_backfaces=False)
        return f.coverage[H - 1 - j, col] == 1

    left = [(5.5, 3.5), (14.5, 9.5), (5.5, 17.5)]
    assert covered(left, 5, 9)             # centre (5.5, 9.5) on the left edge: in
    assert not covered(left, 4, 9)
    right = [(15.5, 3.5), (15.5, 17.5), (4.5, 10.0)]
    assert not covered(right, 15, 10)      # centre (15.5, 10.5) on the right edge: out
    assert covered(right, 14, 10)
    bottom = [(3.5, 4.5), (17.5, 4.5), (10.5, 16.0)]
    assert covered(bottom, 10, 4)          # centre (10.5, 4.5) on the bottom edge: in
    top = [(3.5, 16.5), (10.0, 3.5), (17.5, 16.5)]
    assert not covered(top, 10, 16)        # centre (10.5, 16.5) on the top edge: out
    assert covered(top, 10, 15)


def test_coverage_decided_on_snapped_vertices():
    """Coverage is decided on vertices rounded to the 1/256-pixel grid (SPEC §1):
    left edge   x = 5.5025  (1408.64/256) -> 5.50390625: centre 5.5 left of it, column 5 out;
    right edge  x = 15.5015 (3968.38/256) -> 15.5: centre on a right edge, column 15 out;
    bottom edge y = 2.5015  -> 2.5: centre on a bottom edge, row 2 in;
    top edge    y = 17.5025 -> 17.50390625: centre 17.5 below it, row 17 in.
    Unsnapped coordinates would give columns 6..15 and rows 3..17; truncation instead of
    rounding, columns 5..14 and rows 2..16."""
    W = H = 20
    quad = np.array([(5.5025, 2.5015), (15.5015, 2.5015), (15.5015, 17.5025), (5.5025, 17.5025)])
    mesh = lx.Mesh(np.c_[quad, np.zeros(4)], [[0, 1, 2], [0, 2, 3]])
    f = lx.render(flat_scene(mesh), pixel_camera(W, H), width=W, height=H)
    cols = np.nonzero(f.coverage.any(axis=0))[0]
    assert (cols.min(), cols.max()) == (6, 14)
    j = H - 1 - np.nonzero(f.coverage.any(axis=1))[0]   # window rows, from the bottom
    assert (j.min(), j.max()) == (2, 17)
    assert f.coverage.max() == 1 and f.coverage.sum() == 9 * 16


@pytest.mark.parametrize("seed, wide", [(0, False), (1, False), (2, False), (3, True)])
def test_random_triangles_coverage_and_visibility_exact(seed, wide):
    """Random triangles on a 1/4-pixel grid (many pixel centres fall exactly on edges and
    vertices), partly off-screen, both windings, crossing the tiles' rows (every
    TILE_HEIGHT) and, in a frame wider than a tile, the column where the second tile
    starts: coverage is the sum of the exact per-triangle fill rule, and the nearest
    triangle wins each pixel."""
    from luxel.raster.rasterize import TILE_WIDTH
    W, H = (TILE_WIDTH + 30, 40) if wide else (75, 70)
    x_lo = TILE_WIDTH - 45 if wide else 0  # wide: the triangles gather round the tile edge
    rng = np.random.default_rng(seed)
    n = 14
    tris = rng.integers((x_lo - 8) * 4, (W + 8) * 4, size=(n, 3, 2)) / 4.0
    tris[..., 1] = rng.integers(-8 * 4, (H + 8) * 4, size=(n, 3)) / 4.0
    z = rng.permutation(n) * 0.5 - 3.0                 # one depth per triangle, all distinct
    pos = np.concatenate([np.c_[t, np.full(3, zz)] for t, zz in zip(tris, z)])
    mesh = lx.Mesh(pos, np.arange(3 * n).reshape(n, 3))
    frame = lx.render(flat_scene(mesh), pixel_camera(W, H), width=W, height=H,
                      cull_backfaces=False)
    masks = np.stack([reference_coverage(t, W, H) for t in tris])
    assert np.array_equal(frame.coverage, masks.sum(axis=0))
    assert frame.coverage.max() >= 3                   # overlaps really happen
    nearest = np.where(masks.any(axis=0), np.argmax(np.where(masks, z[:, None, None], -np.inf), axis=0), -1)
    assert np.array_equal(frame.face_id, nearest)
    # with culling, only counter-clockwise (window, y up) triangles remain
    ccw = np.array([(t[1, 0] - t[0, 0]) * (t[2, 1] - t[0, 1]) - (t[1, 1] - t[0, 1]) * (t[2, 0] - t[0, 0]) > 0
                    for t in tris])
    assert 0 < ccw.sum() < n
    culled = lx.render(flat_scene(mesh), pixel_camera(W, H), width=W, height=H)
    assert np.array_equal(culled.coverage, masks[ccw].sum(axis=0))


def test_single_pixel_image():
    """A 1x1 image split along its diagonal: the centre (0.5, 0.5) is on the shared edge,
    a right edge of the lower-left half and a left edge of the upper-right half."""
    cam = pixel_camera(1, 1)
    lower = lx.render(flat_scene(tri_mesh((0.0, 0.0), (1.0, 0.0), (0.0, 1.0))), cam, width=1, height=1)
    upper = lx.render(flat_scene(tri_mesh((1.0, 1.0), (0.0, 1.0), (1.0, 0.0))), cam, width=1, height=1)
    assert lower.face_id[0, 0] == -1 and upper.face_id[0, 0] == 0


def test_image_row_zero_is_the_top():
    W, H = 20, 16
    tri = [(2.0, 13.0), (6.0, 13.0), (2.0, 15.9)]     # near the top of the window (y up)
    f = lx.render(flat_scene(tri_mesh(*tri)), pixel_camera(W, H), width=W, height=H)
    rows = np.nonzero(f.face_id >= 0)[0]
    assert len(rows) and rows.max() <= 2


# ============================================================== 7. clipping

def _analytic_mask(eye, d, tri, near, far):
    """Pixels whose ray meets the triangle at eye depth in [near, far], and a margin mask of
    pixels that are safely decided (not within a hair of an edge or of a clip plane)."""
    a, b, c = (np.asarray(v, float) for v in tri)
    n = np.cross(b - a, c - a)
    t = hit_plane(eye, d, n, n @ a)
    P = eye + t[..., None] * d
    lam = bary3(P, a, b, c)
    inside_tri = lam.min(axis=-1) > 0
    ok = inside_tri & (t >= near) & (t <= far)
    safe = (np.abs(lam).min(axis=-1) > 2e-3) & (np.abs(t - near) > 2e-3 * near) & \
           (np.abs(t - far) > 2e-3 * far)
    return ok, safe, t


NEAR_CASES = {
    "one_behind": [(-2.0, -1.5, -3.0), (2.0, -1.5, -3.0), (0.0, 1.5, 2.0)],
    "one_in_eye_plane": [(-2.0, -1.5, -3.0), (2.0, -1.5, -3.0), (0.0, 1.5, 0.0)],   # w = 0
    "one_on_near_plane": [(-2.0, -1.5, -3.0), (2.0, -1.5, -3.0), (0.0, 1.5, -0.5)],
    "one_behind_facing_away": [(-2.0, -1.5, -3.0), (2.0, -1.5, -3.0), (0.0, 1.5, 40.0)],
    "two_behind": [(-2.0, -1.0, 2.0), (2.5, -0.5, 3.0), (0.0, 1.0, -4.0)],
    "through_near_and_far": [(-1.5, -1.0, 5.0), (1.5, -1.0, 5.0), (0.0, -1.0, -300.0)],
}


@pytest.mark.parametrize("case", sorted(NEAR_CASES))
def test_near_plane_clips_triangle_with_vertices_behind_the_camera(case):
    """Triangles crossing the near plane (and one the far plane too) are cut, not inverted:
    the pixels drawn are exactly those whose ray meets the triangle between near and far.
    A triangle that turns its back to the eye is culled, or drawn when culling is off."""
    W = H = 48
    near, far, fovy = 0.5, 100.0, math.radians(90)
    tri = NEAR_CASES[case]
    scene = flat_scene(lx.Mesh(tri, [[0, 1, 2]]))
    cam = lx.Camera(eye=(0, 0, 0), target=(0, 0, -1), fovy=fovy, near=near, far=far)
    eye, d = camera_rays((0, 0, 0), (0, 0, -1), (0, 1, 0), fovy, W, H)
    expected, safe, t = _analytic_mask(eye, d, tri, near, far)
    assert expected.sum() > 150
    a, b, c = (np.array(v) for v in tri)
    facing = np.cross(b - a, c - a) @ (eye - a) > 0         # seen from its front
    assert facing == (case != "one_behind_facing_away")
    for cull in (True, False):
        frame = lx.render(scene, cam, width=W, height=H, shading="flat", cull_backfaces=cull)
        got = frame.face_id == 0
        want = expected if (facing or not cull) else np.zeros_like(expected)
        assert np.array_equal(got[safe], want[safe]), np.argwhere((got != want) & safe)
        assert np.array_equal(frame.coverage == 1, got) and frame.coverage.max() <= 1
        if case == "one_behind":
            # the part in front of the near plane (y <= 0 there) projects below the image
            # centre: an unclipped triangle would wrap through infinity instead
            xw, yw = pixel_centres(W, H)
            assert not got[yw > H / 2].any()
        # depth of the clipped triangle is the analytic window depth
        np.testing.assert_allclose(frame.depth[got & safe], window_depth(t, near, far)[got & safe],
                                   atol=2e-6)


def test_mesh_entirely_behind_camera_draws_nothing():
    W = H = 32
    mesh = lx.Mesh([(-3, -3, 2), (3, -3, 2), (0, 3, 5)], [[0, 1, 2]])
    cam = lx.Camera(eye=(0, 0, 0), target=(0, 0, -1), fovy=math.radians(90), near=0.5)
    for cull in (True, False):
        f = lx.render(flat_scene(mesh), cam, width=W, height=H, cull_backfaces=cull)
        assert (f.face_id == -1).all() and (f.coverage == 0).all() and (f.depth == 1.0).all()
    # the same triangle in front (mirrored through the eye) is drawn: the camera works
    front = lx.Mesh([(-3, -3, -2), (3, -3, -2), (0, 3, -5)], [[0, 1, 2]])
    f = lx.render(flat_scene(front), cam, width=W, height=H, cull_backfaces=False)
    assert (f.face_id == 0).sum() > 50


def test_far_plane_clips():
    W, H = 48, 40
    near, far, fovy = 0.5, 10.0, math.radians(70)
    tri = [(-3.0, -2.0, -1.5), (3.0, -2.0, -1.5), (0.0, -2.0, -40.0)]   # a floor into the distance
    scene = flat_scene(lx.Mesh(tri, [[0, 1, 2]]))
    cam = lx.Camera(eye=(0, 0, 0), target=(0, 0, -1), fovy=fovy, near=near, far=far)
    eye, d = camera_rays((0, 0, 0), (0, 0, -1), (0, 1, 0), fovy, W, H)
    expected, safe, t = _analytic_mask(eye, d, tri, near, far)
    unclipped, _, _ = _analytic_mask(eye, d, tri, near, 1e9)
    assert expected.sum() > 100 and (unclipped & ~expected & safe).sum() > 20
    frame = lx.render(scene, cam, width=W, height=H, shading="flat")
    got = frame.face_id == 0
    assert np.array_equal(got[safe], expected[safe]), np.argwhere((got != expected) & safe)
    np.testing.assert_allclose(frame.depth[got & safe], window_depth(t, near, far)[got & safe],
                               atol=2e-6)
    assert frame.depth[got].max() <= 1.0


def test_near_clipped_ground_grid_is_watertight_and_shaded_exactly():
    """A jittered ground grid reaching behind the camera: many triangles are cut by the near
    plane, shared edges too; coverage stays exactly 1 and Phong sees the true world point."""
    W, H = 64, 48
    near, far, fovy = 1.0, 100.0, math.radians(80)
    eye3, target = (0.0, 0.0, 0.0), (0.0, -1.0, -1.2)
    ground = -0.5
    rng = np.random.default_rng(3)
    n = 16
    gx, gz = np.linspace(-40, 40, n + 1), np.linspace(5, -40, n + 1)
    X, Z = np.meshgrid(gx, gz)
    interior = np.zeros_like(X, bool)
    interior[1:-1, 1:-1] = True
    X = X + np.where(interior, rng.uniform(-1.2, 1.2, X.shape), 0)
    Z = Z + np.where(interior, rng.uniform(-0.7, 0.7, X.shape), 0)
    pos = np.stack([X.ravel(), np.full(X.size, ground), Z.ravel()], axis=1)
    faces = []
    for j in range(n):
        for i in range(n):
            a, b = j * (n + 1) + i, j * (n + 1) + i + 1      # rows run towards -z
            c, d = b + n + 1, a + n + 1
            faces += [[a, b, c], [a, c, d]]
    mesh = lx.Mesh(pos, faces, normals=np.tile([0.0, 1.0, 0.0], (len(pos), 1)))
    assert (np.cross(pos[faces][:, 1] - pos[faces][:, 0], pos[faces][:, 2] - pos[faces][:, 0])[:, 1] > 0).all()
    mat = {"ka": 0.2, "kd": 0.5, "ks": 0.4, "n": 16.0}
    light = point((1.0, 1.5, -3.0), Ip=1.5, d0=1.0)
    scene = lx.Scene(ambient=0.3)
    scene.add(mesh, lx_material(mat))
    scene.add_light(lx.PointLight(position=light[1], intensity=light[2], d0=1.0))
    cam = lx.Camera(eye=eye3, target=target, fovy=fovy, near=near, far=far)
    eye, d = camera_rays(eye3, target, (0, 1, 0), fovy, W, H)
    t = hit_plane(eye, d, (0, 1, 0), ground)
    P = eye + t[..., None] * d
    on_grid = (np.abs(P[..., 0]) < 40) & (P[..., 2] > -40) & (P[..., 2] < 5)
    expected_mask = (t >= near) & (t <= far) & on_grid
    safe = (np.abs(t - near) > 2e-3) & (np.abs(P[..., 0]) < 39) & (P[..., 2] > -39) & (t > 0)
    safe |= (t < 0)                                          # above the horizon: nothing
    assert (expected_mask & safe).sum() > 300 and (~expected_mask & safe).sum() > 100
    # pixels looking at ground nearer than the near plane: clipped away
    clipped = (t > 0) & (t < near - 2e-3)
    assert clipped.sum() > 100
    F = np.asarray(faces)
    vcol = np.clip(eq26(pos, (0, 1.0, 0), eye - pos, mat, [light], 0.3), 0, 1)
    for cull, shading in ((True, "phong"), (False, "phong"), (True, "gouraud")):
        frame = lx.render(scene, cam, width=W, height=H, shading=shading, cull_backfaces=cull)
        got = frame.face_id >= 0
        assert np.array_equal(got[safe], expected_mask[safe]), np.argwhere((got != expected_mask) & safe)
        assert frame.coverage.max() == 1, np.argwhere(frame.coverage > 1)
        assert np.array_equal(frame.coverage == 1, got)
        m = got & safe
        # face_id names the original (unclipped) face that contains the point seen
        lam = np.stack([bary3(p_, *pos[F[f]]) for p_, f in zip(P[m], frame.face_id[m])])
        assert lam.min() > -0.02 and (lam.min(axis=1) > -1e-9).mean() > 0.9
        if shading == "phong":
            ref = eq26(P, (0, 1.0, 0), eye - P, mat, [light], 0.3)[m]
            assert ref.max() < 1
        else:   # the original face's vertex colours, at the point's barycentrics
            ref = np.einsum("nk,nkc->nc", lam, vcol[F[frame.face_id[m]]])
        assert np.abs(frame.color[m] - ref).max() < 2e-5
        np.testing.assert_allclose(frame.depth[m], window_depth(t, near, far)[m], atol=2e-6)


def test_orthographic_near_plane_clips():
    """Orthographic: the near plane is z_eye = -near; world z > eye_z - near is cut away."""
    W = H = 32
    eye_z, near = 10.0, 4.0
    mesh = quad_mesh([[0, 0, 0], [32, 0, 0], [32, 32, 12], [0, 32, 12]])   # z = 12 y / 32
    frame = lx.render(flat_scene(mesh), pixel_camera(W, H, z=eye_z, near=near, far=50.0),
                      width=W, height=H, cull_backfaces=False)
    xw, yw = pixel_centres(W, H)
    z = 12 * yw / 32
    expected = z <= eye_z - near                            # y_w <= 16
    safe = np.abs(z - (eye_z - near)) > 1e-3
    assert np.array_equal((frame.face_id >= 0)[safe], expected[safe])
    assert expected.sum() > 100 and (~expected).sum() > 100


# ============================================================== 8. depth

def test_interpenetrating_triangles_nearer_wins_and_depth_is_analytic():
    W, H = 56, 48
    near, far, fovy = 1.0, 20.0, math.radians(60)
    A = [(-6.0, -6.0, -1.8), (6.0, -6.0, 1.8), (0.0, 8.0, 0.0)]      # z = 0.3 x (+ const in y)
    B = [(-6.0, -5.0, 1.0), (6.0, -5.0, -1.0), (0.0, 7.0, 0.5)]
    mesh = lx.Mesh(A + B, [[0, 1, 2], [3, 4, 5]])
    scene = flat_scene(mesh)
    eye3 = (0.0, 0.0, 5.0)
    cam = lx.Camera(eye=eye3, fovy=fovy, near=near, far=far)
    frame = lx.render(scene, cam, width=W, height=H, shading="flat")
    eye, d = camera_rays(eye3, (0, 0, 0), (0, 1, 0), fovy, W, H)
    inA, safeA, tA = _analytic_mask(eye, d, A, near, far)
    inB, safeB, tB = _analytic_mask(eye, d, B, near, far)
    zA, zB = window_depth(tA, near, far), window_depth(tB, near, far)
    both = inA & inB & safeA & safeB & (np.abs(zA - zB) > 1e-5)
    assert both.sum() > 300
    expect = np.where(zA < zB, 0, 1)
    assert (expect[both] == 0).sum() > 50 and (expect[both] == 1).sum() > 50   # each wins a side
    assert np.array_equal(frame.face_id[both], expect[both])
    zwin = np.where(zA < zB, zA, zB)
    np.testing.assert_allclose(frame.depth[both], zwin[both], atol=2e-6)
    # submitted in the other order: the same winners
    mesh2 = lx.Mesh(B + A, [[0, 1, 2], [3, 4, 5]])
    frame2 = lx.render(flat_scene(mesh2), cam, width=W, height=H, shading="flat")
    assert np.array_equal(frame2.face_id[both], 1 - expect[both])
    # background depth is 1
    assert (frame.depth[frame.face_id == -1] == 1.0).all()


def test_depth_of_plane_at_a_few_pixels():
    W, H = 32, 32
    near, far, fovy = 0.5, 50.0, math.radians(45)
    eye3, target = (1.0, -3.0, 4.0), (0.0, 0.0, 0.0)
    mesh = plane_z0()
    cam = lx.Camera(eye=eye3, target=target, fovy=fovy, near=near, far=far)
    frame = lx.render(flat_scene(mesh), cam, width=W, height=H)
    eye, d = camera_rays(eye3, target, (0, 1, 0), fovy, W, H)
    t = hit_plane(eye, d, (0, 0, 1), 0.0)
    for col, row in [(0, 0), (5, 20), (16, 16), (31, 31), (30, 2)]:
        assert abs(frame.depth[row, col] - window_depth(t[row, col], near, far)) < 1e-6


def test_orthographic_depth_is_linear():
    W = H = 16
    near, far = 1.0, 21.0
    mesh = quad_mesh([[0, 0, -2], [16, 0, -2], [16, 16, 6], [0, 16, 6]])
    frame = lx.render(flat_scene(mesh), pixel_camera(W, H, z=10.0, near=near, far=far),
                      width=W, height=H)
    xw, yw = pixel_centres(W, H)
    z = -2 + yw / 2                          # world z of the quad over each pixel centre
    dist = 10.0 - z                          # distance in front of the eye
    expected = (dist - near) / (far - near)  # glOrtho: z_w linear in eye depth
    np.testing.assert_allclose(frame.depth, expected, atol=1e-6)


# ============================================================== 9. culling

def test_backface_culling():
    W = H = 24
    ccw = [(3.0, 3.0), (20.0, 4.0), (8.0, 20.0)]
    cw = ccw[::-1]
    cam = pixel_camera(W, H)
    for tri, front in ((ccw, True), (cw, False)):
        on = lx.render(flat_scene(tri_mesh(*tri)), cam, width=W, height=H, cull_backfaces=True)
        off = lx.render(flat_scene(tri_mesh(*tri)), cam, width=W, height=H, cull_backfaces=False)
        assert (off.face_id == 0).sum() > 100
        if front:
            assert np.array_equal(on.face_id, off.face_id)
        else:
            assert (on.face_id == -1).all() and (on.coverage == 0).all()
        # the same footprint either way
        assert np.array_equal(off.face_id == 0, reference_coverage(np.array(tri), W, H))


def test_culling_uses_window_winding_not_normals():
    """A triangle seen from behind (camera below it) is back-facing, whatever its normals."""
    mesh = lx.Mesh([(-1, -1, 0), (1, -1, 0), (0, 1, 0)], [[0, 1, 2]], normals=[(0, 0, 1)] * 3)
    cam_front = lx.Camera(eye=(0, 0, 3))
    cam_back = lx.Camera(eye=(0, 0, -3))
    assert (lx.render(flat_scene(mesh), cam_front, width=24, height=24).face_id == 0).any()
    assert (lx.render(flat_scene(mesh), cam_back, width=24, height=24).face_id == -1).all()
    assert (lx.render(flat_scene(mesh), cam_back, width=24, height=24,
                      cull_backfaces=False).face_id == 0).any()


# ============================================================== 10. perspective-correct

@pytest.mark.parametrize("shading", ["gouraud", "phong"])
def test_perspective_correct_interpolation(shading):
    """A receding strip whose vertex normals give the near end brightness 0.9 and the far
    end 0.1 under a head-on directional light (kd = 1, no ambient, no specular)."""
    W, H = 40, 40
    fovy = math.radians(60)
    corners = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 8.0, 0.0], [-1.0, 8.0, 0.0]])
    cosines = np.array([0.9, 0.9, 0.1, 0.1])
    normals = np.stack([np.sqrt(1 - cosines ** 2), np.zeros(4), cosines], axis=1)
    mesh = quad_mesh(corners, normals=normals)
    scene = lx.Scene(ambient=0.0)
    scene.add(mesh, lx.Material(ambient=0.0, diffuse=1.0, specular=0.0))
    scene.add_light(lx.DirectionalLight(direction=(0, 0, -1), intensity=1.0))
    eye3, target = (0.0, -1.0, 1.0), (0.0, 2.5, 0.0)
    cam = lx.Camera(eye=eye3, target=target, fovy=fovy, near=0.1, far=50)
    frame = lx.render(scene, cam, width=W, height=H, shading=shading)
    eye, d = camera_rays(eye3, target, (0, 1, 0), fovy, W, H)
    t = hit_plane(eye, d, (0, 0, 1), 0.0)
    P = eye + t[..., None] * d
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    # perspective-correct: barycentrics of the world point seen
    covered = frame.face_id >= 0
    lam3 = np.zeros((H, W, 3))
    for f in (0, 1):
        m = covered & (frame.face_id == f)
        lam3[m] = bary3(P[m], *corners[faces[f]])
    safe = covered & (lam3.min(axis=-1) > 1e-3)
    assert safe.sum() > 300
    fid = frame.face_id[safe]
    if shading == "gouraud":
        expected = np.einsum("nk,nk->n", lam3[safe], cosines[faces[fid]])
    else:
        n = _unit(np.einsum("nk,nkc->nc", lam3[safe], normals[faces[fid]]))
        expected = n[:, 2]
    got = frame.color[safe][:, 0]
    assert np.abs(got - expected).max() < TOL
    # the affine (screen-space) interpolation would be visibly different here
    proj = np.zeros((4, 2))
    fwd = _unit(np.subtract(target, eye3))
    s = _unit(np.cross(fwd, (0, 1, 0)))
    u = np.cross(s, fwd)
    for k, c in enumerate(corners):
        v = c - eye
        depth = v @ fwd
        tt = math.tan(fovy / 2)
        proj[k] = ((v @ s) / depth / tt + 1) * W / 2, ((v @ u) / depth / tt + 1) * H / 2
    xw, yw = pixel_centres(W, H)
    lam2 = np.stack([bary2(x, y, *proj[faces[f]]) for x, y, f in
                     zip(xw[safe], yw[safe], fid)])
    if shading == "gouraud":
        affine = np.einsum("nk,nk->n", lam2, cosines[faces[fid]])
    else:
        affine = _unit(np.einsum("nk,nkc->nc", lam2, normals[faces[fid]]))[:, 2]
    assert np.abs(affine - expected).max() > 0.05


# ============================================================== 11. scene graph

def test_nested_transforms_compose_parent_times_child():
    W = H = 40
    tri = np.array([[0.0, 0.0, 0.0], [5.0, 0.0, 0.0], [0.0, 3.0, 0.0]])
    mesh = lx.Mesh(tri, [[0, 1, 2]])
    c, s = math.cos(0.5), math.sin(0.5)
    Rz = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    S = np.diag([2.0, 1.5, 1.0, 1.0])
    parent_M = translation(18.3, 9.7, 0.0) @ Rz
    child_M = S @ translation(1.0, 0.5, 0.0)
    grand_M = translation(0.0, 6.0, 0.0)
    scene = lx.Scene(ambient=1.0)
    parent = scene.add(None, lx.Material(diffuse=(1.0, 0.0, 0.0)), transform=parent_M)
    child = parent.add(mesh, None, transform=child_M)
    child.add(mesh, lx.Material(diffuse=(0.0, 0.0, 1.0)), transform=grand_M)
    frame = lx.render(scene, pixel_camera(W, H), width=W, height=H, shading="flat")
    xw, yw = pixel_centres(W, H)

    def footprint(M):
        p = (np.c_[tri, np.ones(3)] @ M.T)[:, :2]
        e1, e2 = p[1] - p[0], p[2] - p[0]
        poly = p if e1[0] * e2[1] - e1[1] * e2[0] > 0 else p[::-1]
        return signed_distance_convex(poly, xw, yw)

    for face, M, colour in ((0, parent_M @ child_M, (1, 0, 0)),
                            (1, parent_M @ child_M @ grand_M, (0, 0, 1))):
        dist = footprint(M)
        inside, outside = dist > 0.01, dist < -0.01
        assert inside.sum() > 10
        assert (frame.face_id[inside] == face).all()
        assert (frame.face_id[outside] != face).all()
        # material inheritance: the child takes the parent's red, the grandchild its own blue
        np.testing.assert_allclose(frame.color[inside], np.broadcast_to(colour, (inside.sum(), 3)))
    # the other order (child @ parent) would put it elsewhere: the test can tell
    assert not np.array_equal(footprint(child_M @ parent_M) > 0.01,
                              footprint(parent_M @ child_M) > 0.01)
    # face ids index scene.flatten().faces, whose world corners are parent @ child @ p
    draw = scene.flatten()
    assert len(draw.faces) == 2
    for face, M in ((0, parent_M @ child_M), (1, parent_M @ child_M @ grand_M)):
        np.testing.assert_allclose(draw.positions[draw.faces[face]], (np.c_[tri, np.ones(3)] @ M.T)[:, :3],
                                   atol=1e-12)
    # what shading reads: the same vertices interleaved, one cache line per vertex
    from luxel.scene.scene import VERTEX_NORMAL, VERTEX_POSITION, VERTEX_UV
    v = draw.vertices
    assert v.shape == (len(draw.positions), 8) and v.ctypes.data % 64 == 0
    assert np.array_equal(v[:, VERTEX_POSITION:VERTEX_POSITION + 3], draw.positions)
    assert np.array_equal(v[:, VERTEX_NORMAL:VERTEX_NORMAL + 3], draw.normals)
    assert np.array_equal(v[:, VERTEX_UV:VERTEX_UV + 2], draw.uvs)
    # a DrawList built by hand (without vertices) gets the same table
    import dataclasses
    fields = {f.name: getattr(draw, f.name) for f in dataclasses.fields(draw)
              if f.name != "vertices"}
    assert np.array_equal(lx.DrawList(**fields).vertices, v)


def test_material_inheritance_through_several_levels():
    W = H = 24
    red, green = lx.Material(diffuse=(1, 0, 0)), lx.Material(diffuse=(0, 1, 0))
    scene = lx.Scene(ambient=1.0)
    a = scene.add(None, red)
    b = a.add(None, None, transform=translation(0, 0, 0))
    b.add(tri_mesh((2, 2), (10, 2), (2, 10)))                         # inherits red
    b.add(tri_mesh((13, 2), (21, 2), (13, 10)), green)                  # own green
    g = b.add(None, green)
    g.add(tri_mesh((2, 13), (10, 13), (2, 21)))                         # inherits green
    scene.add(tri_mesh((13, 13), (21, 13), (13, 21)))                   # default material
    frame = lx.render(scene, pixel_camera(W, H), width=W, height=H, shading="flat")
    at = lambda x, y: frame.color[H - 1 - y, x]                        # noqa: E731
    np.testing.assert_allclose(at(4, 4), (1, 0, 0))
    np.testing.assert_allclose(at(15, 4), (0, 1, 0))
    np.testing.assert_allclose(at(4, 15), (0, 1, 0))
    default = lx.Material()
    np.testing.assert_allclose(at(15, 15), default.ambient, atol=TOL)


# ============================================================== 12. bad input

def _simple():
    scene = flat_scene(tri_mesh((1, 1), (5, 1), (1, 5)))
    return scene, pixel_camera(8, 8)


@pytest.mark.parametrize("kw,match", [
    ({"width": 0}, "width"), ({"width": -4}, "width"), ({"width": 12.5}, "width"),
    ({"width": 100000}, "width"), ({"width": "64"}, "width"), ({"width": True}, "width"),
    ({"height": 0}, "height"), ({"height": -1}, "height"), ({"height": 8.0}, "height"),
    ({"height": 100000}, "height"), ({"height": None}, "height"),
    ({"shading": "toon"}, "shading"), ({"shading": None}, "shading"),
    ({"specular": "cook-torrance"}, "specular"),
])
def test_render_rejects_bad_arguments(kw, match):
    scene, cam = _simple()
    args = dict(width=8, height=8)
    args.update(kw)
    with pytest.raises(lx.LuxelError, match=match) as info:
        lx.render(scene, cam, **args)
    assert "\n" not in str(info.value)


def test_render_accepts_numpy_integer_sizes():
    scene, cam = _simple()
    f = lx.render(scene, cam, width=np.int64(8), height=np.int32(6))
    assert f.color.shape == (6, 8, 3)


def test_render_rejects_non_scene_and_non_camera():
    scene, cam = _simple()
    with pytest.raises(lx.LuxelError, match="scene") as info:
        lx.render("scene.yaml", cam, width=8, height=8)
    assert "\n" not in str(info.value)
    with pytest.raises(lx.LuxelError, match="camera") as info:
        lx.render(scene, np.eye(4), width=8, height=8)
    assert "\n" not in str(info.value)
    with pytest.raises(lx.LuxelError, match="scene"):
        lx.render(cam, scene, width=8, height=8)


@pytest.mark.parametrize("make,match", [
    (lambda: lx.Mesh([[0, 0, 0], [1, 0, np.nan], [0, 1, 0]], [[0, 1, 2]]), "positions"),
    (lambda: lx.Mesh([[0, 0, 0], [1, 0, np.inf], [0, 1, 0]], [[0, 1, 2]]), "positions"),
    (lambda: lx.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 3]]), "faces"),
    (lambda: lx.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, -1]]), "faces"),
    (lambda: lx.Mesh([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]]), "positions"),
    (lambda: lx.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2, 0]]), "faces"),
    (lambda: lx.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1.5, 2]]), "faces"),
    (lambda: lx.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], normals=[[0, 0, 1]]), "normals"),
    (lambda: lx.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], normals=np.zeros((3, 2))),
     "normals"),
    (lambda: lx.Scene().add("mesh", lx.Material()), "mesh"),
    (lambda: lx.Scene().add(tri_mesh((0, 0), (1, 0), (0, 1)), "red"), "material"),
    (lambda: lx.Scene().add(tri_mesh((0, 0), (1, 0), (0, 1)), transform=np.eye(3)), "transform"),
    (lambda: lx.Scene().add_light("sun"), "light|Light"),
    (lambda: lx.Scene().add(tri_mesh((0, 0), (1, 0), (0, 1)), transform=np.full((4, 4), np.nan)),
     "transform"),
    (lambda: lx.Camera(near=0.0), "near"),
    (lambda: lx.Camera(near=2.0, far=1.0), "far"),
    (lambda: lx.Camera(fovy=0.0), "fovy"),
    (lambda: lx.Camera(fovy=4.0), "fovy"),
    (lambda: lx.Camera(eye=(0, 0, 1), target=(0, 0, 1)), "eye"),
    (lambda: lx.Camera(eye=(0, 0, np.nan)), "eye"),
    (lambda: lx.OrthographicCamera(height=0.0), "height"),
    (lambda: lx.PointLight(position=(0, np.nan, 0)), "position"),
    (lambda: lx.PointLight(d0=-1.0), "d0"),
    (lambda: lx.PointLight(intensity=(1, 1)), "intensity"),
    (lambda: lx.DirectionalLight(direction=(0, 0, 0)), "direction"),
    (lambda: lx.SpotLight(cutoff=2.0), "cutoff"),
    (lambda: lx.Material(diffuse=(-0.1, 0.5, 0.5)), "diffuse"),
    (lambda: lx.Material(shininess=np.nan), "shininess"),
    (lambda: lx.Scene(ambient=(1, 2)), "ambient"),
])
def test_bad_scene_input(make, match):
    with pytest.raises(lx.LuxelError, match=match) as info:
        make()
    assert "\n" not in str(info.value)


def test_degenerate_triangles_are_skipped_silently():
    W = H = 24
    pos = [[2, 2, 0], [20, 2, 0], [2, 20, 0],       # a good triangle
           [3, 3, 0], [9, 9, 0], [15, 15, 0],       # collinear: zero area
           [5, 5, 0], [5, 5, 0], [12, 7, 0],        # two equal vertices
           [8, 8, 0], [8, 8, 0], [8, 8, 0],         # a point
           [5, 5.5, 0], [15, 5.5, 3], [10, 5.5, -2],        # edge-on: a line in the window
           [4, 7.5, 0], [12, 7.5005, 0], [20, 7.501, 0]]    # zero area once snapped
    faces = [[3, 4, 5], [0, 1, 2], [6, 7, 8], [9, 10, 11], [12, 13, 14], [15, 16, 17]]
    mesh = lx.Mesh(pos, faces)
    for shading in ("flat", "gouraud", "phong"):
        scene = lx.Scene(ambient=0.2)
        scene.add(mesh, lx.Material(diffuse=0.7, specular=0.5))
        scene.add_light(lx.PointLight(position=(10, 10, 10), d0=1.0))
        for cull in (True, False):
            f = lx.render(scene, pixel_camera(W, H), width=W, height=H, shading=shading,
                          cull_backfaces=cull)
            assert set(np.unique(f.face_id)) == {-1, 1}
            assert f.coverage.max() == 1
            assert np.isfinite(f.color).all()
            assert np.array_equal(f.face_id == 1, reference_coverage(np.array(pos)[[0, 1, 2], :2], W, H))


def test_background_is_clamped_like_everything_else():
    f = lx.render(lx.Scene(background=(2.0, 0.5, 0.0)), lx.Camera(), width=4, height=3)
    np.testing.assert_allclose(f.color, np.broadcast_to((1.0, 0.5, 0.0), (3, 4, 3)))


def test_empty_scene_is_background():
    scene = lx.Scene(background=(0.1, 0.2, 0.3))
    f = lx.render(scene, lx.Camera(), width=10, height=6)
    assert f.color.shape == (6, 10, 3) and f.color.dtype == np.float32
    np.testing.assert_allclose(f.color, np.broadcast_to((0.1, 0.2, 0.3), (6, 10, 3)), atol=1e-7)
    assert (f.depth == 1.0).all() and (f.face_id == -1).all() and (f.coverage == 0).all()
    assert f.depth.dtype == np.float32 and f.face_id.dtype == np.int32 and f.coverage.dtype == np.int32


# ============================================================== frame output

def test_frame_clamps_and_converts_to_uint8(tmp_path):
    W = H = 16
    scene = lx.Scene(ambient=1.0, background=(0.2, 0.5, 0.0))
    scene.add(quad_mesh([[0, 0, 0], [8, 0, 0], [8, 16, 0], [0, 16, 0]]),
              lx.Material(ambient=(3.0, 0.4, 0.0), diffuse=0.1))
    f = lx.render(scene, pixel_camera(W, H), width=W, height=H, shading="flat")
    assert f.color.max() <= 1.0 and f.color.min() >= 0.0
    np.testing.assert_allclose(f.color[0, 0], (1.0, 0.4, 0.0), atol=1e-7)   # 3.0 clamped to 1
    np.testing.assert_allclose(f.color[0, 12], (0.2, 0.5, 0.0), atol=1e-7)  # background
    u8 = f.to_uint8()
    assert u8.dtype == np.uint8
    assert tuple(u8[0, 0]) == (255, round(255 * 0.4), 0)
    assert tuple(u8[0, 12]) == (round(255 * 0.2), round(255 * 0.5), 0)
    from PIL import Image
    f.save(tmp_path / "out.png")
    assert np.array_equal(np.asarray(Image.open(tmp_path / "out.png").convert("RGB")), u8)


# ============================================================== 13. without the JIT

JIT_SCRIPT = textwrap.dedent("""
    import math, sys
    import numpy as np
    import luxel as lx

    def run(prefix):
        scene = lx.Scene(ambient=(0.2, 0.25, 0.3), background=(0.05, 0.0, 0.1))
        scene.add(lx.primitives.sphere(radius=0.8, slices=6, stacks=4),
                  lx.Material(diffuse=(0.8, 0.3, 0.2), specular=0.6, shininess=12),
                  transform=np.array([[1, 0, 0, -0.4], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1.0]]))
        quad = lx.Mesh([[-2, -1, -1], [2, -1, -1], [2, -1, -4], [-2, -1, -4]],
                       [[0, 1, 2], [0, 2, 3]])
        scene.add(quad, lx.Material(ambient=0.1, diffuse=(0.2, 0.7, 0.3), specular=0.3))
        # a triangle crossing the near plane, so clipping runs too
        scene.add(lx.Mesh([[0.5, -0.5, 0.0], [1.5, -0.5, 0.0], [1.0, 0.8, 4.0]], [[0, 1, 2]]),
                  lx.Material(diffuse=(0.3, 0.3, 0.9)))
        scene.add_light(lx.PointLight(position=(2, 3, 4), intensity=(1.0, 0.9, 0.8), d0=1.0))
        scene.add_light(lx.SpotLight(position=(-2, 2, 2), direction=(1, -1, -1), intensity=0.7,
                                     cutoff=math.radians(40), exponent=2.0, d0=0.5))
        scene.add_light(lx.DirectionalLight(direction=(0, -1, -0.5), intensity=0.3))
        cam = lx.Camera(eye=(0.3, 0.4, 3.0), target=(0, 0, 0), fovy=math.radians(55), near=0.5)
        out = []
        for shading in ("flat", "gouraud", "phong"):
            for spec in ("phong", "blinn"):
                f = lx.render(scene, cam, width=24, height=24, shading=shading, specular=spec,
                              cull_backfaces=(spec == "phong"))
                out.append(f.color)
                out.append(f.depth[..., None].repeat(3, axis=2))
                out.append(f.face_id[..., None].repeat(3, axis=2).astype(np.float32))
        np.save(prefix, np.stack(out))

    if __name__ == "__main__":
        run(sys.argv[1])
""")


def test_pure_python_kernels_match_jit(tmp_path):
    a, b = with_and_without_jit(JIT_SCRIPT, tmp_path, "jit_check")
    assert a.shape == b.shape == (18, 24, 24, 3)
    assert (a[2::3] >= 0).any()               # something was drawn
    np.testing.assert_allclose(a, b, atol=1e-5, rtol=0)
