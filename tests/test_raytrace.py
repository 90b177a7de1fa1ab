"""End-to-end tests of the Whitted ray tracer (SPEC §6) with expected values worked by hand.

Every expectation is computed independently with plain NumPy geometry: the camera is
inverted by hand, rays are intersected with planes and spheres by their textbook
formulas, Snell's law is applied through the angles (sin θr = sin θi / ior) rather than
through luxel's vector form, and eq. (26) is written out again below. Nothing calls
luxel's internals to produce an expectation (``luxel.shading.vec.reflect`` / ``refract``
are the functions under test in the unit tests, never a reference).

Two camera set-ups recur:

- an orthographic camera (``ortho_rays``): every primary ray has the same direction,
  so a pixel's ray is a parallel line through the pixel centre;
- a perspective camera (``camera_rays``): the ray through each pixel centre, with
  direction d . forward == 1, so eye + t d lies at eye-space depth t.
"""

import math
import textwrap

import numpy as np
import pytest

import luxel as lx
from helpers.cameras import pixel_centres
from helpers.nojit import with_and_without_jit
from helpers.model import dot as _dot, eq26, lx_light, lx_material, point, unit as _unit  # noqa: F401
from luxel.shading.vec import reflect, refract

TOL = 1e-5
RT = dict(renderer="raytrace")


# ============================================================== reference maths

def _basis(eye, target, up):
    f = _unit(np.asarray(target, float) - np.asarray(eye, float))
    s = _unit(np.cross(f, up))
    return f, s, np.cross(s, f)


def camera_rays(eye, target, up, fovy, W, H):
    """Ray through each pixel centre of a gluLookAt + gluPerspective camera:
    (eye (3,), d (H, W, 3)) with d . forward == 1 (t is eye-space depth)."""
    eye = np.asarray(eye, float)
    f, s, u = _basis(eye, target, up)
    xw, yw = pixel_centres(W, H)
    xn, yn = 2 * xw / W - 1, 2 * yw / H - 1
    t = math.tan(fovy / 2)
    return eye, f + (xn * t * W / H)[..., None] * s + (yn * t)[..., None] * u


def ortho_rays(eye, target, up, height, W, H):
    """Origins (H, W, 3) on the eye plane and the common unit direction of a glOrtho camera
    ``height`` units tall (width = height W/H)."""
    eye = np.asarray(eye, float)
    f, s, u = _basis(eye, target, up)
    xw, yw = pixel_centres(W, H)
    xn, yn = 2 * xw / W - 1, 2 * yw / H - 1
    o = eye + (xn * height / 2 * W / H)[..., None] * s + (yn * height / 2)[..., None] * u
    return o, f


def window_depth(t, near, far):
    """z_w = (z_ndc + 1)/2 of a point at eye-space depth t, gluPerspective."""
    ze = -np.asarray(t, float)
    zc = (far + near) / (near - far) * ze + 2 * far * near / (near - far)
    return (zc / -ze + 1) / 2


def sphere_hit(o, d, c, r):
    """Nearest t > 0 of o + t d on the sphere (c, r) (inf on a miss), and the distance of the
    line from the centre (to keep test pixels away from the silhouette)."""
    d = np.asarray(d, float)
    oc = np.asarray(o, float) - np.asarray(c, float)
    a = _dot(d, d)
    b = _dot(oc, d)
    perp = oc - (b / a)[..., None] * d
    dist = np.linalg.norm(perp, axis=-1)
    disc = b * b - a * (_dot(oc, oc) - r * r)
    root = np.sqrt(np.maximum(disc, 0.0))
    t0, t1 = (-b - root) / a, (-b + root) / a
    t = np.where(t0 > 1e-9, t0, np.where(t1 > 1e-9, t1, np.inf))
    return np.where(disc >= 0, t, np.inf), dist


def segment_meets_sphere(P, Q, c, r):
    """Distance from the sphere centre to the segment PQ (vectorised over P)."""
    P = np.asarray(P, float)
    seg = np.asarray(Q, float) - P
    s = np.clip(_dot(np.asarray(c, float) - P, seg) / _dot(seg, seg), 0.0, 1.0)
    closest = P + s[..., None] * seg
    return np.linalg.norm(closest - np.asarray(c, float), axis=-1)


def snell_angle(theta_i, n1, n2):
    """θr from sin θr = (n1/n2) sin θi (eq. 27); None beyond the critical angle."""
    s = n1 / n2 * math.sin(theta_i)
    return None if s > 1.0 else math.asin(s)


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])


def translation(tx, ty, tz):
    M = np.eye(4)
    M[:3, 3] = (tx, ty, tz)
    return M


def scaling(sx, sy, sz):
    return np.diag([sx, sy, sz, 1.0])


def random_rotation(seed):
    rng = np.random.default_rng(seed)
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q @ np.diag(np.sign(np.diag(r)))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    M = np.eye(4)
    M[:3, :3] = q
    return M


def quad(corners, uvs=None):
    """Two triangles (0, 1, 2), (0, 2, 3) over four corners (CCW seen from the side the
    corners turn counter-clockwise)."""
    return lx.Mesh(np.asarray(corners, float), [[0, 1, 2], [0, 2, 3]], uvs=uvs)


def quad_z(x0, x1, y0, y1, z):
    """An axis-aligned rectangle in the plane z = const, facing +z."""
    return quad([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]])


def quad_y(x0, x1, z0, z1, y, uv=False):
    """An axis-aligned rectangle in the plane y = const, facing +y; with uv=True, u runs
    along +x from x0 and v along +z from z0, both over [0, 1]."""
    corners = [[x0, y, z1], [x1, y, z1], [x1, y, z0], [x0, y, z0]]   # CCW seen from +y
    uvs = [[0, 1], [1, 1], [1, 0], [0, 0]] if uv else None
    return quad(corners, uvs)


def unlit(colour):
    """A material showing ``colour`` under Ia = 1 with no lights: ka = colour, nothing else."""
    return lx.Material(ambient=colour, diffuse=0.0)


def gradient_plane_z(z, half=10.0):
    """A big rectangle at depth z, facing +z, textured with the 2-texel ramp (black, white),
    bilinear and clamped. Under Ia = 1 with ka = kd = 1 its colour is the texel:
    c(x) = clamp(2 u - 1/2) with u = (x + half) / (2 half) (SPEC §5 bilinear, texel centres
    at u = 1/4 and 3/4), i.e. c = x / half + 1/2 for |x| <= half / 2 (see ``ramp``)."""
    mesh = quad([[-half, -half, z], [half, -half, z], [half, half, z], [-half, half, z]],
                uvs=[[0, 0], [1, 0], [1, 1], [0, 1]])
    tex = lx.Texture(np.array([[0.0, 1.0]]))
    mat = lx.Material(ambient=1.0, diffuse=1.0, texture=tex, texture_filter="bilinear",
                      texture_wrap="clamp")
    return mesh, mat


def ramp(x, half=10.0):
    return np.clip(x / half + 0.5, 0.0, 1.0)


def interior(face_id):
    """Pixels whose 3x3 neighbourhood has one face id (edge pixels of the image excluded)."""
    H, W = face_id.shape
    ok = np.zeros((H, W), bool)
    c = face_id[1:-1, 1:-1]
    inner = np.ones_like(c, bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            inner &= face_id[1 + dy:H - 1 + dy, 1 + dx:W - 1 + dx] == c
    ok[1:-1, 1:-1] = inner
    return ok


def glass(ior=1.5, kt=1.0, kr=0.0):
    """A clear material: no local colour at all (ka = kd = ks = 0), only kt / kr."""
    return lx.Material(ambient=0.0, diffuse=0.0, specular=0.0, transparency=kt,
                       reflectivity=kr, ior=ior)


MIRROR = lx.Material(ambient=0.0, diffuse=0.0, specular=0.0, reflectivity=1.0)


# ============================================================== 1. ray tracer == rasterizer

MAT_PLANE = {"ka": (0.25, 0.3, 0.2), "kd": (0.5, 0.6, 0.4), "ks": 0.3, "n": 10.0}
MAT_SPHERE = {"ka": (0.3, 0.1, 0.1), "kd": (0.8, 0.3, 0.2), "ks": 0.5, "n": 20.0}
MAT_CUBE = {"ka": (0.1, 0.15, 0.3), "kd": (0.2, 0.4, 0.8), "ks": 0.4, "n": 8.0}
LIGHTS_1 = [point((3.0, 4.0, 5.0), Ip=0.8, d0=1.0), ("dir", (-0.3, -1.0, -0.5), (0.3, 0.3, 0.4))]


def _opaque_scene():
    scene = lx.Scene(ambient=(0.2, 0.2, 0.25), background=(0.05, 0.1, 0.15))
    scene.add(lx.primitives.plane(width=8.0, depth=8.0, segments=3), lx_material(MAT_PLANE),
              transform=translation(0.0, -1.0, 0.0))
    scene.add(lx.primitives.sphere(radius=0.9, slices=40, stacks=20), lx_material(MAT_SPHERE),
              transform=translation(-1.0, -0.1, 0.0))
    scene.add(lx.primitives.cube(size=1.2), lx_material(MAT_CUBE),
              transform=translation(1.2, -0.4, 0.3) @ rot_y(math.radians(30)))
    for light in LIGHTS_1:
        scene.add_light(lx_light(light))
    cam = lx.Camera(eye=(0.5, 1.5, 5.5), target=(0.0, -0.3, 0.0), fovy=math.radians(45),
                    near=0.5, far=30.0)
    return scene, cam


def test_raytracer_agrees_with_phong_rasterizer_on_opaque_scene():
    """Shadows off, nothing reflective: both renderers evaluate eq. (26) with the same
    interpolated normal at the point each pixel centre sees (SPEC §6)."""
    scene, cam = _opaque_scene()
    W, H = 96, 72
    ras = lx.render(scene, cam, W, H, shading="phong")
    ray = lx.render(scene, cam, W, H, shadows=False, analytic=False, max_depth=3, **RT)
    n_plane, n_sphere = 2 * 3 * 3, 2 * 40 * 19

    def patches(f):
        """Smooth patches: the plane, the sphere (shared vertex normals), each cube side."""
        return np.where(f < 0, -1, np.where(f < n_plane, 0, np.where(
            f < n_plane + n_sphere, 1, 2 + (f - n_plane - n_sphere) // 2)))

    f = ras.face_id
    patch = patches(f)
    smooth = interior(patch) & interior(patches(ray.face_id)) & (f >= 0)
    for k in (0, 1, 2):
        assert (smooth & (patch == k) if k < 2 else smooth & (patch >= 2)).sum() > 150, k
    err = np.abs(ray.color[smooth] - ras.color[smooth]).max()
    assert err <= 1 / 255, f"max |raytrace - raster| = {err:.3g}"
    assert np.abs(ray.depth[smooth] - ras.depth[smooth]).max() <= 1e-5
    # the same face wherever no face edge is within a pixel, and almost everywhere else
    faces = interior(ras.face_id) & interior(ray.face_id) & (f >= 0)
    assert faces.sum() > 1500
    assert np.array_equal(ray.face_id[faces], f[faces])
    assert (ray.face_id[smooth] != f[smooth]).mean() < 0.01
    # the background is the background in both
    empty = (f == -1) & (ray.face_id == -1)
    assert empty.sum() > 20
    np.testing.assert_allclose(ray.color[empty], np.broadcast_to((0.05, 0.1, 0.15), (empty.sum(), 3)),
                               atol=1e-7)
    assert (ray.depth[empty] == 1.0).all()


def test_raytraced_plane_matches_eq26_by_hand():
    """The plane pixels of the same scene against eq. (26) written out (shadows off)."""
    scene, cam = _opaque_scene()
    W, H = 96, 72
    ray = lx.render(scene, cam, W, H, shadows=False, analytic=False, **RT)
    e, d = camera_rays(cam.eye, cam.target, cam.up, cam.fovy, W, H)
    t = (-1.0 - e[1]) / d[..., 1]
    P = e + t[..., None] * d
    plane_faces = np.arange(2 * 3 * 3)           # the plane's 18 triangles come first
    mask = interior(ray.face_id) & np.isin(ray.face_id, plane_faces)
    assert mask.sum() > 300
    expected = eq26(P, (0.0, 1.0, 0.0), e - P, MAT_PLANE, LIGHTS_1, (0.2, 0.2, 0.25))
    assert expected[mask].max() < 1.0
    np.testing.assert_allclose(ray.color[mask], expected[mask], atol=TOL)
    np.testing.assert_allclose(ray.depth[mask], window_depth(t[mask], 0.5, 30.0), atol=1e-6)


def test_alpha_cut_out_texels_are_seen_through_as_in_the_rasterizer():
    """SPEC §5: texels with alpha < 0.5 cut the surface out; §6: the ray tracer renders the
    same model, so a ray passes through a cut-out texel to what lies behind."""
    W, H = 16, 8
    scene = lx.Scene(ambient=1.0, background=(0.0, 0.0, 0.0))
    rgba = np.ones((1, 2, 4))
    rgba[0, 0, 3] = 0.0                              # left texel transparent (cut out)
    front = quad([[0, 0, 1], [W, 0, 1], [W, H, 1], [0, H, 1]],
                 uvs=[[0, 0], [1, 0], [1, 1], [0, 1]])
    scene.add(front, lx.Material(ambient=1.0, diffuse=1.0, texture=lx.Texture(rgba),
                                 texture_filter="nearest"))
    scene.add(quad_z(-1, W + 1, -1, H + 1, 0.0), unlit((0.2, 0.4, 0.9)))
    cam = lx.OrthographicCamera(eye=(W / 2, H / 2, 10), target=(W / 2, H / 2, 0), height=H)
    ras = lx.render(scene, cam, W, H, shading="flat")
    ray = lx.render(scene, cam, W, H, **RT)
    left, right = np.s_[:, : W // 2], np.s_[:, W // 2:]
    np.testing.assert_allclose(ras.color[left], np.broadcast_to((0.2, 0.4, 0.9), (H, W // 2, 3)),
                               atol=1e-6)
    np.testing.assert_allclose(ras.color[right], 1.0, atol=1e-6)
    np.testing.assert_allclose(ray.color, ras.color, atol=1e-6)
    # The same quad (faces 2q, 2q + 1) at every pixel; which of its two triangles owns a
    # centre lying exactly on the shared diagonal is the rasterizer's fill rule, a tie for rays.
    assert np.array_equal(ray.face_id // 2, ras.face_id // 2)


def test_magnified_texture_agrees_with_the_rasterizer():
    """A texture seen larger than its texels (level 0 for every filter, SPEC §5): the ray
    tracer's texel lookups are the rasterizer's, pixel for pixel."""
    W, H = 48, 32
    tex = lx.Texture.checker(squares=4, colors=((0.9, 0.8, 0.1), (0.1, 0.2, 0.7)), texels_per_square=2)
    for filt in ("nearest", "bilinear", "trilinear"):
        scene = lx.Scene(ambient=1.0)
        scene.add(quad_y(-10, 10, -10, 10, 0.0, uv=True),
                  lx.Material(ambient=1.0, diffuse=1.0, texture=tex, texture_filter=filt))
        cam = lx.Camera(eye=(0, 3, 6), target=(0, 0, -2), fovy=math.radians(50))
        ras = lx.render(scene, cam, W, H, shading="phong")
        ray = lx.render(scene, cam, W, H, **RT)
        m = interior(np.where(ras.face_id >= 0, 0, -1)) & (ras.face_id >= 0)
        assert m.sum() > 500
        np.testing.assert_allclose(ray.color[m], ras.color[m], atol=2e-5, err_msg=filt)


# ============================================================== 2. refraction: Snell, the slab

def _frame_of(normal):
    """Two unit vectors completing ``normal`` to a right-handed orthonormal frame."""
    n = _unit(normal)
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t = _unit(np.cross(n, a))
    return t, np.cross(n, t)


@pytest.mark.parametrize("eta", [1 / 1.5, 1 / 1.33, 1 / 2.4, 1.5, 1.33, 1.0])
def test_refract_gives_snell_angles(eta):
    rng = np.random.default_rng(7)
    for k in range(40):
        N = _unit(rng.normal(size=3))
        t, _ = _frame_of(N)
        crit = math.asin(min(1.0, 1.0 / eta)) if eta > 1 else math.pi / 2
        theta_i = rng.uniform(0.0, min(crit, math.radians(89.0)) * 0.999)
        phi = rng.uniform(0, 2 * math.pi)
        b = np.cross(N, t)
        tangent = math.cos(phi) * t + math.sin(phi) * b          # unit, in the surface
        I = -math.cos(theta_i) * N + math.sin(theta_i) * tangent  # travelling into the surface
        T, ok = refract(tuple(I), tuple(N), eta)
        assert ok
        T = np.array(T)
        assert abs(np.linalg.norm(T) - 1.0) < 1e-12
        theta_r = snell_angle(theta_i, eta, 1.0)                   # sin θr = η sin θi
        # T continues through the surface at θr from -N, in the plane of I and N, on the
        # same side of N as I's tangential part
        expected = -math.cos(theta_r) * N + math.sin(theta_r) * tangent
        np.testing.assert_allclose(T, expected, atol=1e-12)
        assert abs(np.dot(np.cross(I, N), T)) < 1e-12


def test_refract_at_normal_incidence_goes_straight_on():
    for eta in (1 / 1.5, 1.5):
        T, ok = refract((0.0, 0.0, -1.0), (0.0, 0.0, 1.0), eta)
        assert ok
        np.testing.assert_allclose(T, (0.0, 0.0, -1.0), atol=1e-15)


@pytest.mark.parametrize("ior", [1.33, 1.5, 2.4])
def test_refract_total_internal_reflection_beyond_the_critical_angle(ior):
    """Leaving glass (η = ior): ok is True just below asin(1/ior) and False just beyond."""
    N = np.array([0.0, 1.0, 0.0])
    crit = math.asin(1.0 / ior)
    for theta, expected in [(crit - 1e-6, True), (crit - 0.2, True), (0.0, True),
                            (crit + 1e-6, False), (crit + 0.1, False), (math.radians(89.9), False)]:
        I = (math.sin(theta), -math.cos(theta), 0.0)
        T, ok = refract(I, tuple(N), ior)
        assert bool(ok) == expected, (theta, ok)
        if ok:
            # just below the critical angle the refracted ray grazes the surface
            sin_r = math.hypot(T[0], T[2])
            assert abs(sin_r - ior * math.sin(theta)) < 1e-9
    # entering (η = 1/ior) there is never total internal reflection
    for theta in np.linspace(0.0, math.radians(89.99), 30):
        assert refract((math.sin(theta), -math.cos(theta), 0.0), tuple(N), 1.0 / ior)[1]


def test_reflect_is_the_mirror_law():
    rng = np.random.default_rng(3)
    for _ in range(30):
        N = _unit(rng.normal(size=3))
        L = _unit(rng.normal(size=3))
        R = np.array(reflect(tuple(L), tuple(N)))
        assert abs(np.linalg.norm(R) - 1.0) < 1e-12
        assert abs(np.dot(R, N) - np.dot(L, N)) < 1e-12            # same angle to N
        tan_L = L - np.dot(L, N) * N
        np.testing.assert_allclose(R - np.dot(R, N) * N, -tan_L, atol=1e-12)  # tangent reversed


def _slab_scene(theta, thickness, z_back, ior=1.5):
    """A thin glass box (thickness along its local z, 24 x 24 across), turned by theta about
    y, in front of the ramp plane at z = z_back; seen through an orthographic camera
    looking down -z from z = 20 (the box stays between the two)."""
    scene = lx.Scene(ambient=1.0, background=(0.9, 0.1, 0.5))
    M = rot_y(theta) @ scaling(12.0, 12.0, thickness / 2)        # cube corners at ±1
    scene.add(lx.primitives.cube(size=2.0), glass(ior), transform=M)
    mesh, mat = gradient_plane_z(z_back)
    scene.add(mesh, mat)
    cam = lx.OrthographicCamera(eye=(0, 0, 20), target=(0, 0, 0), height=0.8, near=0.1, far=100)
    return scene, cam


@pytest.mark.parametrize("theta_deg", [0.0, 25.0, 40.0, 60.0])
def test_glass_slab_displaces_a_ray_by_the_analytic_amount(theta_deg):
    """A ray through a slab of thickness t comes out parallel to itself, displaced by
    d = t sin(θ − θr) / cos θr (perpendicular to the ray), θr from Snell (eq. 27)."""
    theta = math.radians(theta_deg)
    thickness = 1.0
    W, H = 64, 8
    theta_r = snell_angle(theta, 1.0, 1.5)
    shift = thickness * math.sin(theta - theta_r) / math.cos(theta_r)
    # The same displacement by a second, independent route: follow the ray by hand.
    # Front face: n = (sin θ, 0, cos θ); inside the ray runs at θr from -n, on the side of
    # the incident ray's tangential part.
    n = np.array([math.sin(theta), 0.0, math.cos(theta)])
    tang = np.array([math.cos(theta), 0.0, -math.sin(theta)])    # unit, in the face
    x_in = np.array([0.0, 0.0, thickness / 2 / math.cos(theta)])  # the ray x = 0 meets the face
    inside = -math.cos(theta_r) * n + math.sin(theta_r) * tang
    x_out = x_in + thickness / math.cos(theta_r) * inside          # across the slab
    assert abs(x_out[0] + shift) < 1e-12                            # leaves on the line x = -shift
    o, f = ortho_rays((0, 0, 20), (0, 0, 0), (0, 1, 0), 0.8, W, H)
    assert np.allclose(f, (0, 0, -1))
    expected = ramp(o[..., 0] - shift)
    # Tolerance: secondary rays start ~1e-6 scene sizes off the surface (SPEC §6), which
    # moves the point seen by ~1e-4 / 10 in colour at most, 0.1 % of the shift at 40°.
    frames = []
    for z_back in (-14.0, -20.0):            # parallel: the shift does not depend on the distance
        scene, cam = _slab_scene(theta, thickness, z_back)
        frame = lx.render(scene, cam, W, H, **RT)
        frames.append(frame.color)
        assert (frame.face_id >= 0).all() and (frame.face_id < 12).all()   # all through the glass
        np.testing.assert_allclose(frame.color[..., 0], expected, atol=2e-5)
        np.testing.assert_allclose(frame.color[..., 2], expected, atol=2e-5)
    np.testing.assert_allclose(frames[0], frames[1], atol=2e-5)
    if theta_deg > 0:
        assert np.abs(expected - ramp(o[..., 0])).min() > 0.01     # the shift is visible


# ============================================================== 3. total internal reflection

def _tir_setup(kt):
    """An axis-aligned glass cube [-1, 1]³ seen through its top face (z = 1) by an orthographic
    camera tilted 40° from -z towards +x; behind it the ramp plane at z = -3."""
    alpha = math.radians(40.0)
    d = np.array([math.sin(alpha), 0.0, -math.cos(alpha)])
    C = np.array([0.4, 0.0, 1.0])
    eye = C - 6.0 * d
    scene = lx.Scene(ambient=1.0, background=(0.9, 0.1, 0.5))
    scene.add(lx.primitives.cube(size=2.0), glass(1.5, kt=kt))
    mesh, mat = gradient_plane_z(-3.0)
    scene.add(mesh, mat)
    cam = lx.OrthographicCamera(eye=eye, target=C, up=(0, 1, 0), height=1.0, near=0.1, far=50)
    return scene, cam, alpha, eye, C


@pytest.mark.parametrize("kt", [1.0, 0.5])
def test_total_internal_reflection_in_a_glass_cube(kt):
    """Through the top face at 40°: inside, the ray meets the side face x = 1 at 90° − θr,
    beyond the critical angle asin(1/1.5) for every θr, so it is mirrored (at full weight,
    SPEC §6), leaves through the bottom face and lands on the ramp at a predictable x.
    Weight: kt entering × 1 (TIR) × kt leaving."""
    W, H = 64, 16
    scene, cam, alpha, eye, C = _tir_setup(kt)
    frame = lx.render(scene, cam, W, H, **RT)
    o, d = ortho_rays(eye, C, (0, 1, 0), 1.0, W, H)
    t_top = (1.0 - o[..., 2]) / d[2]
    x0, y0 = o[..., 0] + t_top * d[0], o[..., 1] + t_top * d[1]
    alpha_r = snell_angle(alpha, 1.0, 1.5)
    assert math.pi / 2 - alpha_r > math.asin(1 / 1.5)                    # TIR at the side face
    z1 = 1.0 - (1.0 - x0) / math.tan(alpha_r)                             # meets x = 1 here
    x_exit = 1.0 - (z1 + 1.0) * math.tan(alpha_r)                         # mirrored, meets z = -1
    assert snell_angle(alpha_r, 1.5, 1.0) == pytest.approx(alpha)         # and leaves at α again
    x_land = x_exit - 2.0 * math.tan(alpha)                               # mirrored in x: goes -x
    mask = (x0 > 0.1) & (x0 < 0.95) & (np.abs(y0) < 0.9)
    assert mask.sum() > 60
    assert (z1[mask] > -0.95).all()
    expected = kt * 1.0 * kt * ramp(x_land)
    np.testing.assert_allclose(frame.color[mask][:, 0], expected[mask], atol=2e-6)
    # what lies straight behind (no bending, no mirror) or a lossy mirror would look different
    straight = ramp(x0 + 4 * math.tan(alpha))
    assert np.abs(frame.color[mask][:, 0] - kt * kt * straight[mask]).min() > 0.05
    if kt < 1:
        assert np.abs(frame.color[mask][:, 0] - kt ** 3 * ramp(x_land)[mask]).min() > 0.01


# ============================================================== 4. mirror sphere over a checker

CHECK_A, CHECK_B = (0.9, 0.6, 0.1), (0.1, 0.3, 0.8)


def _checker_colour(u, v, squares):
    """Texel (floor(u S), floor(v S)) of lx.Texture.checker: colors[0] at (0, 0), alternating."""
    i, j = np.floor(u * squares), np.floor(v * squares)
    odd = ((i + j) % 2).astype(bool)
    return np.where(odd[..., None], np.array(CHECK_B), np.array(CHECK_A))


def test_mirror_sphere_reflects_the_checkerboard_where_the_mirror_law_says():
    W, H = 64, 48
    S, half, y_plane = 12, 6.0, -1.2
    c, r = np.array([0.0, 0.0, 0.0]), 1.0
    scene = lx.Scene(ambient=1.0, background=(0.0, 0.9, 0.2))
    tex = lx.Texture.checker(squares=S, colors=(CHECK_A, CHECK_B), texels_per_square=1)
    scene.add(quad_y(-half, half, -half, half, y_plane, uv=True),
              lx.Material(ambient=1.0, diffuse=1.0, texture=tex, texture_filter="nearest"))
    scene.add(lx.primitives.sphere(radius=r), MIRROR)
    eye, target = (0.3, 1.6, 4.5), (0.0, -0.3, 0.0)
    cam = lx.Camera(eye=eye, target=target, fovy=math.radians(45), near=0.1, far=50)
    frame = lx.render(scene, cam, W, H, **RT)
    e, d = camera_rays(eye, target, (0, 1, 0), math.radians(45), W, H)
    t, dist = sphere_hit(e, d, c, r)
    on_sphere = np.isfinite(t)
    assert np.array_equal(frame.face_id == -2, on_sphere)
    P = e + np.where(on_sphere, t, 0.0)[..., None] * d
    N = (P - c) / r
    D = _unit(d)
    R = D - 2 * _dot(D, N)[..., None] * N                   # mirror direction
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (y_plane - P[..., 1]) / R[..., 1]
    Q = P + s[..., None] * R
    u, v = (Q[..., 0] + half) / (2 * half), (Q[..., 2] + half) / (2 * half)
    on_board = (s > 0) & (np.abs(Q[..., 0]) < half) & (np.abs(Q[..., 2]) < half)
    fu, fv = (u * S) % 1, (v * S) % 1
    clear = (np.minimum(fu, 1 - fu) > 0.03) & (np.minimum(fv, 1 - fv) > 0.03)
    steady = on_sphere & (-_dot(D, N) > 0.25)               # away from the silhouette
    sees_board = steady & on_board & clear
    sees_sky = steady & (R[..., 1] > 0.05)
    assert sees_board.sum() > 100 and sees_sky.sum() > 50
    expected = _checker_colour(u, v, S)
    np.testing.assert_allclose(frame.color[sees_board], expected[sees_board], atol=1e-6)
    np.testing.assert_allclose(frame.color[sees_sky], np.broadcast_to((0, 0.9, 0.2), (sees_sky.sum(), 3)),
                               atol=1e-6)
    # both checker colours appear in the reflection
    assert len(np.unique(expected[sees_board][:, 0])) == 2
    # and the board seen directly
    tp = (y_plane - e[1]) / d[..., 1]
    Qd = e + tp[..., None] * d
    ud, vd = (Qd[..., 0] + half) / (2 * half), (Qd[..., 2] + half) / (2 * half)
    gu, gv = (ud * S) % 1, (vd * S) % 1
    direct = ((frame.face_id >= 0) & (np.minimum(gu, 1 - gu) > 0.03) & (np.minimum(gv, 1 - gv) > 0.03)
              & (dist > r + 0.05))
    assert direct.sum() > 300
    np.testing.assert_allclose(frame.color[direct], _checker_colour(ud, vd, S)[direct], atol=1e-6)


# ============================================================== 5. shadows

MAT_FLOOR = {"ka": 0.2, "kd": (0.6, 0.5, 0.4), "ks": 0.3, "n": 10.0}


def _floor_rays(W, H, eye, target, fovy):
    e, d = camera_rays(eye, target, (0, 1, 0), fovy, W, H)
    t = -e[1] / d[..., 1]
    P = e + t[..., None] * d
    return e, d, t, P


@pytest.mark.parametrize("kt", [0.0, 0.5])
def test_sphere_shadow_falls_where_geometry_says(kt):
    """Opaque sphere: plane pixels whose shadow ray meets the sphere are ambient only; the
    rest are eq. (26). A transparent sphere (kt) is two surfaces: the light × kt²."""
    W, H = 64, 48
    light = point((1.0, 5.0, 1.0), Ip=1.0, d0=1.0)
    c, r = np.array([0.5, 1.5, 0.5]), 0.6
    Ia = 0.3
    scene = lx.Scene(ambient=Ia)
    scene.add(quad_y(-6, 6, -6, 6, 0.0), lx_material(MAT_FLOOR))
    scene.add(lx.primitives.sphere(radius=r), lx.Material(diffuse=(0.7, 0.2, 0.2), transparency=kt,
                                                          ior=1.0), transform=translation(*c))
    scene.add_light(lx_light(light))
    eye, target, fovy = (0.0, 6.0, 7.0), (0.0, 0.0, -0.5), math.radians(50)
    cam = lx.Camera(eye=eye, target=target, fovy=fovy)
    frame = lx.render(scene, cam, W, H, **RT)
    e, d, t, P = _floor_rays(W, H, eye, target, fovy)
    _, dist_view = sphere_hit(e, d, c, r)
    seen = (t > 0) & (np.abs(P[..., 0]) < 5.9) & (np.abs(P[..., 2]) < 5.9) & (dist_view > r + 0.02)
    dist = segment_meets_sphere(P, light[1], c, r)
    shadow = seen & (dist < r - 0.02)
    lit = seen & (dist > r + 0.02)
    assert shadow.sum() > 40 and lit.sum() > 600
    full = eq26(P, (0, 1, 0), e - P, MAT_FLOOR, [light], Ia)
    ambient = 0.2 * Ia
    through = kt * kt
    expected = ambient + through * (full - ambient)
    np.testing.assert_allclose(frame.color[lit], full[lit], atol=TOL)
    np.testing.assert_allclose(frame.color[shadow], expected[shadow], atol=TOL)
    # the shadow is a real one: the lit model there would be much brighter
    assert (full[shadow] - expected[shadow]).min() > 0.03
    # and shadows=False lights every plane pixel
    free = lx.render(scene, cam, W, H, shadows=False, **RT)
    np.testing.assert_allclose(free.color[shadow | lit], full[shadow | lit], atol=TOL)


def test_transparent_occluder_scales_the_light_and_opaque_one_behind_it_blocks():
    """Shadow rays are not bent; each surface crossed multiplies the light by its kt (per
    channel); an opaque occluder blocks (SPEC §6). Occluders: a transparent quad at y = 2,
    kt = (0.5, 0.25, 0.8), and an opaque quad at y = 3 overlapping half of it; the camera
    looks at the floor from below both, so it sees no occluder in front of the floor."""
    W, H = 64, 48
    kt = np.array([0.5, 0.25, 0.8])
    light = point((0.2, 6.0, 0.1), Ip=1.2, d0=1.0)
    Ia = 0.3
    scene = lx.Scene(ambient=Ia)
    scene.add(quad_y(-8, 8, -8, 8, 0.0), lx_material(MAT_FLOOR))
    scene.add(quad_y(-1.5, 0.5, -1.0, 1.0, 2.0), lx.Material(diffuse=0.5, transparency=tuple(kt)))
    scene.add(quad_y(-0.5, 1.5, -1.0, 1.0, 3.0), lx.Material(diffuse=0.5))
    scene.add_light(lx_light(light))
    eye, target, fovy = (0.0, 1.0, 6.0), (0.0, 0.0, 0.0), math.radians(60)
    frame = lx.render(scene, lx.Camera(eye=eye, target=target, fovy=fovy), W, H, **RT)
    e, d, t, P = _floor_rays(W, H, eye, target, fovy)
    seen = (t > 0) & (np.abs(P[..., 0]) < 7.9) & (np.abs(P[..., 2]) < 7.9)
    Lp = np.array(light[1])

    def crosses(y, x0, x1, z0, z1, margin=0.03):
        s = (y - P[..., 1]) / (Lp[1] - P[..., 1])
        X = P + s[..., None] * (Lp - P)
        inside = (X[..., 0] > x0 + margin) & (X[..., 0] < x1 - margin) & \
                 (X[..., 2] > z0 + margin) & (X[..., 2] < z1 - margin)
        outside = (X[..., 0] < x0 - margin) | (X[..., 0] > x1 + margin) | \
                  (X[..., 2] < z0 - margin) | (X[..., 2] > z1 + margin)
        return inside, outside

    t_in, t_out = crosses(2.0, -1.5, 0.5, -1.0, 1.0)
    o_in, o_out = crosses(3.0, -0.5, 1.5, -1.0, 1.0)
    full = eq26(P, (0, 1, 0), e - P, MAT_FLOOR, [light], Ia)
    ambient = 0.2 * Ia
    cases = {
        "none": (seen & t_out & o_out, full),
        "transparent only": (seen & t_in & o_out, ambient + kt * (full - ambient)),
        "opaque only": (seen & t_out & o_in, np.full_like(full, ambient)),
        "both": (seen & t_in & o_in, np.full_like(full, ambient)),
    }
    for name, (mask, expected) in cases.items():
        assert mask.sum() > 15, name
        np.testing.assert_allclose(frame.color[mask], expected[mask], atol=TOL, err_msg=name)


def test_directional_light_is_shadowed_along_its_direction():
    """A directional light has no distance: the shadow ray runs to infinity along -direction;
    an opaque quad casts its parallel projection on the floor."""
    W, H = 48, 36
    light = ("dir", (0.3, -1.0, 0.2), (0.9, 0.8, 0.7))
    Ia = 0.3
    scene = lx.Scene(ambient=Ia)
    scene.add(quad_y(-8, 8, -8, 8, 0.0), lx_material(MAT_FLOOR))
    scene.add(quad_y(-1.5, 1.5, -1.5, 1.5, 2.0), lx.Material(diffuse=0.5))
    scene.add_light(lx_light(light))
    eye, target, fovy = (0.0, 1.8, 4.5), (0.0, 0.0, 0.3), math.radians(60)
    frame = lx.render(scene, lx.Camera(eye=eye, target=target, fovy=fovy), W, H, **RT)
    e, d, t, P = _floor_rays(W, H, eye, target, fovy)
    seen = (t > 0) & (np.abs(P[..., 0]) < 7.9) & (np.abs(P[..., 2]) < 7.9)
    L = -_unit(light[1])
    X = P + (2.0 / L[1]) * L                          # where the shadow ray crosses y = 2
    inside = (np.abs(X[..., 0]) < 1.47) & (np.abs(X[..., 2]) < 1.47)
    outside = (np.abs(X[..., 0]) > 1.53) | (np.abs(X[..., 2]) > 1.53)
    full = eq26(P, (0, 1, 0), e - P, MAT_FLOOR, [light], Ia)
    assert (seen & inside).sum() > 100 and (seen & outside).sum() > 300
    np.testing.assert_allclose(frame.color[seen & outside], full[seen & outside], atol=TOL)
    np.testing.assert_allclose(frame.color[seen & inside], 0.2 * Ia, atol=TOL)


# ============================================================== 6. max_depth

A_LOCAL, B_LOCAL = np.array([0.3, 0.1, 0.2]), np.array([0.2, 0.3, 0.1])
A_KR, B_KR = np.array([0.5, 0.7, 0.3]), np.array([0.6, 0.4, 0.8])


def _two_mirrors():
    """Mirror A at z = 0 facing +z, mirror B at z = 10 facing -z, an orthographic camera
    between them looking down -z: every primary ray bounces A, B, A, B, ... along z."""
    scene = lx.Scene(ambient=1.0, background=(1.0, 1.0, 1.0))
    scene.add(quad_z(-50, 50, -50, 50, 0.0), lx.Material(ambient=tuple(A_LOCAL), diffuse=0.0,
                                                          reflectivity=tuple(A_KR)))
    B = quad([[-50, -50, 10], [-50, 50, 10], [50, 50, 10], [50, -50, 10]])   # faces -z
    scene.add(B, lx.Material(ambient=tuple(B_LOCAL), diffuse=0.0, reflectivity=tuple(B_KR)))
    cam = lx.OrthographicCamera(eye=(0, 0, 5), target=(0, 0, 0), height=2.0, near=0.1, far=100.0)
    return scene, cam


def test_max_depth_adds_one_bounce_per_level():
    scene, cam = _two_mirrors()
    locals_ = [A_LOCAL, B_LOCAL]
    krs = [A_KR, B_KR]
    expected = np.zeros(3)
    weight = np.ones(3)
    previous = None
    for depth in range(0, 9):
        expected = expected + weight * locals_[depth % 2]      # the hit at this depth
        weight = weight * krs[depth % 2]
        frame = lx.render(scene, cam, 8, 6, max_depth=depth, **RT)
        np.testing.assert_allclose(frame.color, np.broadcast_to(expected, (6, 8, 3)), atol=2e-6,
                                   err_msg=f"max_depth={depth}")
        if previous is not None:
            assert (frame.color - previous).min() > 1e-4      # each level adds the next bounce
        previous = frame.color
    assert (frame.face_id >= 0).all() and np.unique(frame.face_id).size <= 2
    # the series converges to (a + ra b) / (1 - ra rb)
    limit = (A_LOCAL + A_KR * B_LOCAL) / (1 - A_KR * B_KR)
    frame = lx.render(scene, cam, 8, 6, max_depth=30, **RT)
    np.testing.assert_allclose(frame.color[0, 0], limit, atol=1e-5)


def test_ray_beyond_max_depth_returns_black():
    """One mirror over a white background: max_depth = 0 is the local colour only, not
    local + background; max_depth = 1 adds kr · background."""
    scene = lx.Scene(ambient=1.0, background=(1.0, 1.0, 1.0))
    scene.add(quad_z(-50, 50, -50, 50, 0.0), lx.Material(ambient=tuple(A_LOCAL), diffuse=0.0,
                                                          reflectivity=tuple(A_KR)))
    cam = lx.OrthographicCamera(eye=(0, 0, 5), target=(0, 0, 0), height=2.0)
    f0 = lx.render(scene, cam, 8, 6, max_depth=0, **RT)
    f1 = lx.render(scene, cam, 8, 6, max_depth=1, **RT)
    np.testing.assert_allclose(f0.color, np.broadcast_to(A_LOCAL, (6, 8, 3)), atol=1e-6)
    np.testing.assert_allclose(f1.color, np.broadcast_to(A_LOCAL + A_KR, (6, 8, 3)), atol=1e-6)
    # glass likewise: the refracted ray of depth > max_depth is black, not the background
    scene = lx.Scene(ambient=1.0, background=(1.0, 1.0, 1.0))
    scene.add(quad_z(-50, 50, -50, 50, 0.0), glass(1.0, kt=0.5))
    f0 = lx.render(scene, cam, 8, 6, max_depth=0, **RT)
    f1 = lx.render(scene, cam, 8, 6, max_depth=1, **RT)
    np.testing.assert_allclose(f0.color, 0.0, atol=1e-7)
    np.testing.assert_allclose(f1.color, 0.5, atol=1e-6)


# ============================================================== 7. near and far

def test_primary_rays_see_only_between_near_and_far_as_the_rasterizer():
    """Camera at z = 5 looking down -z, near 2, far 10. A quad at distance 1 (left half) is
    not seen: the quad at distance 5 behind it is. A quad at distance 12 (everywhere) is
    not seen either: the right half shows the background."""
    W, H = 48, 32
    scene = lx.Scene(ambient=1.0, background=(0.0, 0.0, 0.0))
    scene.add(quad_z(-20, 0.0, -20, 20, 4.0), unlit((1.0, 0.0, 0.0)))       # faces 0, 1
    scene.add(quad_z(-20, -0.5, -20, 20, 0.0), unlit((0.0, 1.0, 0.0)))      # faces 2, 3
    scene.add(quad_z(-40, 40, -40, 40, -7.0), unlit((0.0, 0.0, 1.0)))       # faces 4, 5
    cam = lx.Camera(eye=(0, 0, 5), target=(0, 0, 0), fovy=math.radians(50), near=2.0, far=10.0)
    ray = lx.render(scene, cam, W, H, **RT)
    ras = lx.render(scene, cam, W, H)
    e, d = camera_rays((0, 0, 5), (0, 0, 0), (0, 1, 0), math.radians(50), W, H)
    x_mid = e[0] + 5.0 * d[..., 0]                       # where the ray crosses z = 0
    green = x_mid < -0.6
    black = x_mid > -0.4
    assert green.sum() > 200 and black.sum() > 200
    for frame in (ray, ras):
        assert np.isin(frame.face_id[green], (2, 3)).all()
        assert (frame.face_id[black] == -1).all()
        np.testing.assert_allclose(frame.color[green], np.broadcast_to((0, 1, 0), (green.sum(), 3)),
                                   atol=1e-6)
        np.testing.assert_allclose(frame.color[black], 0.0, atol=1e-7)
    np.testing.assert_allclose(ray.depth[green], window_depth(5.0, 2.0, 10.0), atol=1e-6)
    # far enough back or near enough forward, the same quads are seen
    near_cam = lx.Camera(eye=(0, 0, 5), target=(0, 0, 0), fovy=math.radians(50), near=0.5, far=20.0)
    f = lx.render(scene, near_cam, W, H, **RT)
    assert np.isin(f.face_id[(x_mid < -0.1)], (0, 1)).all()
    assert np.isin(f.face_id[black & (x_mid > 0.4)], (4, 5)).all()


def test_secondary_rays_are_not_limited_by_near():
    """A mirror sees, behind the near plane, a quad the primary rays skip."""
    W, H = 32, 24
    scene = lx.Scene(ambient=1.0, background=(0.0, 0.0, 0.0))
    scene.add(quad_z(-20, 0.0, -20, 20, 4.0), unlit((1.0, 0.0, 0.0)))       # distance 1 < near
    scene.add(quad_z(-20, 20, -20, 20, 0.0),
              lx.Material(ambient=(0.0, 0.2, 0.0), diffuse=0.0, reflectivity=0.5))
    cam = lx.Camera(eye=(0, 0, 5), target=(0, 0, 0), fovy=math.radians(50), near=2.0, far=10.0)
    frame = lx.render(scene, cam, W, H, **RT)
    e, d = camera_rays((0, 0, 5), (0, 0, 0), (0, 1, 0), math.radians(50), W, H)
    # reflected in z = 0 the ray keeps its x slope; it meets z = 4 at x = 9 d_x (t = 5 + 4)
    x_back = 9.0 * d[..., 0]
    sees_red = x_back < -0.2
    sees_black = x_back > 0.2
    assert sees_red.sum() > 100 and sees_black.sum() > 100
    assert np.isin(frame.face_id, (2, 3)).all()
    np.testing.assert_allclose(frame.color[sees_red],
                               np.broadcast_to((0.5, 0.2, 0.0), (sees_red.sum(), 3)), atol=1e-6)
    np.testing.assert_allclose(frame.color[sees_black],
                               np.broadcast_to((0.0, 0.2, 0.0), (sees_black.sum(), 3)), atol=1e-6)


# ============================================================== 8. two-sided surfaces

MAT_TRI = {"ka": 0.2, "kd": (0.7, 0.5, 0.3), "ks": 0.5, "n": 12.0}


@pytest.mark.parametrize("light_z,lit", [(-3.0, True), (3.0, False)])
def test_single_triangle_seen_from_its_back_is_two_sided(light_z, lit):
    """A triangle facing +z seen from z < 0: shaded with N = -z (towards the viewer); lit
    when the light is on the viewer's side, ambient only when it is behind."""
    W, H = 40, 32
    Ia = 0.3
    tri = lx.Mesh([[-2, -2, 0], [2, -2, 0], [0, 2, 0]], [[0, 1, 2]], normals=[[0, 0, 1]] * 3)
    light = point((0.5, 0.8, light_z), Ip=1.0, d0=0.5)
    scene = lx.Scene(ambient=Ia)
    scene.add(tri, lx_material(MAT_TRI))
    scene.add_light(lx_light(light))
    eye, target, fovy = (0.3, 0.2, -4.0), (0.0, 0.0, 0.0), math.radians(60)
    frame = lx.render(scene, lx.Camera(eye=eye, target=target, fovy=fovy), W, H, **RT)
    e, d = camera_rays(eye, target, (0, 1, 0), fovy, W, H)
    t = -e[2] / d[..., 2]
    P = e + t[..., None] * d
    mask = interior(frame.face_id) & (frame.face_id == 0)
    assert mask.sum() > 100
    expected = eq26(P, (0, 0, -1.0), e - P, MAT_TRI, [light], Ia)
    np.testing.assert_allclose(frame.color[mask], expected[mask], atol=TOL)
    if lit:
        assert (frame.color[mask][:, 0] > 0.2 * Ia + 0.05).all()
    else:
        np.testing.assert_allclose(frame.color[mask], 0.2 * Ia, atol=TOL)


# ============================================================== 9. analytic spheres

def _analytic_scene(analytic_mat):
    c = np.array([0.2, -0.1, 0.3])
    scale = 1.5
    r = 0.7 * scale
    M = translation(*c) @ random_rotation(11) @ scaling(scale, scale, scale)
    scene = lx.Scene(ambient=(0.2, 0.25, 0.3), background=(0.0, 0.0, 0.1))
    scene.add(lx.primitives.sphere(radius=0.7, slices=8, stacks=4), lx_material(analytic_mat),
              transform=M)
    return scene, c, r


MAT_BALL = {"ka": (0.2, 0.1, 0.1), "kd": (0.7, 0.4, 0.2), "ks": 0.6, "n": 25.0}
LIGHT_BALL = point((2.0, 3.0, 4.0), Ip=(1.0, 0.9, 0.8), d0=1.0)


def test_analytic_sphere_silhouette_is_the_exact_disc_and_shading_uses_exact_normal():
    W, H = 64, 48
    eye, target, fovy = (0.4, 0.3, 4.0), (0.0, 0.0, 0.0), math.radians(45)
    scene, c, r = _analytic_scene(MAT_BALL)
    scene.add_light(lx_light(LIGHT_BALL))
    cam = lx.Camera(eye=eye, target=target, fovy=fovy, near=0.5, far=20.0)
    frame = lx.render(scene, cam, W, H, **RT)
    e, d = camera_rays(eye, target, (0, 1, 0), fovy, W, H)
    t, dist = sphere_hit(e, d, c, r)
    disc = dist < r
    assert np.abs(dist - r).min() > 1e-6                # no pixel centre on the rim itself
    assert disc.sum() > 300
    assert np.array_equal(frame.face_id == -2, disc)
    assert (frame.face_id[~disc] == -1).all()
    P = e + np.where(disc, t, 1.0)[..., None] * d
    N = (P - c) / r
    expected = eq26(P, N, e - P, MAT_BALL, [LIGHT_BALL], (0.2, 0.25, 0.3))
    assert expected[disc].max() < 1.0
    np.testing.assert_allclose(frame.color[disc], expected[disc], atol=TOL)
    np.testing.assert_allclose(frame.depth[disc], window_depth(t[disc], 0.5, 20.0), atol=1e-6)
    # the coarse mesh (analytic=False) has a visibly different outline
    mesh = lx.render(scene, cam, W, H, analytic=False, **RT)
    assert (mesh.face_id[disc] == -1).sum() > 10 and (mesh.face_id >= 0).sum() < disc.sum()


def test_analytic_sphere_one_pixel_by_hand():
    """One pixel worked through completely, no vectorised helpers."""
    W, H = 64, 48
    col, row = 37, 20
    eye, target, fovy = np.array([0.4, 0.3, 4.0]), np.array([0.0, 0.0, 0.0]), math.radians(45)
    scene, c, r = _analytic_scene(MAT_BALL)
    scene.add_light(lx_light(LIGHT_BALL))
    frame = lx.render(scene, lx.Camera(eye=tuple(eye), target=tuple(target), fovy=fovy), W, H, **RT)
    f = (target - eye) / np.linalg.norm(target - eye)
    s = np.cross(f, (0, 1, 0))
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    th = math.tan(fovy / 2)
    d = f + (2 * (col + 0.5) / W - 1) * th * W / H * s + (2 * (H - row - 0.5) / H - 1) * th * u
    # |eye + t d - c|² = r²
    a, b, cc = d @ d, 2 * d @ (eye - c), (eye - c) @ (eye - c) - r * r
    t = (-b - math.sqrt(b * b - 4 * a * cc)) / (2 * a)
    P = eye + t * d
    N = (P - c) / r
    Lv = np.array(LIGHT_BALL[1]) - P
    dist = np.linalg.norm(Lv)
    L = Lv / dist
    V = (eye - P) / np.linalg.norm(eye - P)
    R = 2 * N * (N @ L) - L
    assert N @ L > 0 and R @ V > 0
    att = 1 / (dist + 1.0)
    I = (np.array(MAT_BALL["ka"]) * (0.2, 0.25, 0.3)
         + np.array(LIGHT_BALL[2]) * (np.array(MAT_BALL["kd"]) * (N @ L) + 0.6 * (R @ V) ** 25) * att)
    np.testing.assert_allclose(frame.color[row, col], I, atol=TOL)


def test_non_uniformly_scaled_sphere_is_traced_as_its_triangles():
    """Only rotation, uniform scale and translation keep a sphere primitive round; an
    ellipsoid is its mesh (face ids >= 0, never -2)."""
    scene = lx.Scene()
    scene.add(lx.primitives.sphere(radius=1.0, slices=12, stacks=6), lx.Material(),
              transform=scaling(1.0, 1.6, 1.0))
    scene.add(lx.primitives.sphere(radius=0.5), lx.Material(), transform=translation(2.0, 0, 0)
              @ random_rotation(5) @ scaling(0.8, 0.8, 0.8))
    cam = lx.Camera(eye=(1.0, 0, 6), target=(1.0, 0, 0))
    f = lx.render(scene, cam, 48, 32, **RT)
    e, d = camera_rays((1.0, 0, 6), (1.0, 0, 0), (0, 1, 0), math.radians(45), 48, 32)
    _, dist = sphere_hit(e, d, (2.0, 0, 0), 0.4)
    assert np.array_equal(f.face_id == -2, dist < 0.4)
    n_faces = 2 * 12 * 5
    assert ((f.face_id >= 0) & (f.face_id < n_faces)).sum() > 50


def test_texture_on_an_analytic_sphere_uses_the_primitive_uv_at_the_exact_point():
    """(u, v) at a hit is that of lx.primitives.sphere at the exact normal, in the sphere's
    own (rotated) frame: u the longitude, 0.5 at local +z, 0.75 at local +x; v = 0.5 +
    latitude / π (geometry.primitives)."""
    W, H = 64, 48
    S = 8
    R = random_rotation(21)
    c = np.array([0.1, -0.2, 0.0])
    scene = lx.Scene(ambient=1.0)
    tex = lx.Texture.checker(squares=S, colors=(CHECK_A, CHECK_B), texels_per_square=1)
    scene.add(lx.primitives.sphere(radius=1.0), lx.Material(ambient=1.0, diffuse=1.0, texture=tex,
                                                          texture_filter="nearest"),
              transform=translation(*c) @ R)
    eye, target, fovy = (0.0, 0.5, 4.0), (0.0, 0.0, 0.0), math.radians(45)
    frame = lx.render(scene, lx.Camera(eye=eye, target=target, fovy=fovy), W, H, **RT)
    e, d = camera_rays(eye, target, (0, 1, 0), fovy, W, H)
    t, dist = sphere_hit(e, d, c, 1.0)
    hit = np.isfinite(t)
    N = e + np.where(hit, t, 0.0)[..., None] * d - c
    n = N @ R[:3, :3]                                   # R^T N: the local direction
    u = (np.arctan2(-n[..., 0], -n[..., 2]) / (2 * np.pi)) % 1.0   # x = -sin 2πu, z = -cos 2πu
    v = 0.5 + np.arcsin(np.clip(n[..., 1], -1, 1)) / np.pi
    fu, fv = (u * S) % 1, (v * S) % 1
    clear = (np.minimum(fu, 1 - fu) > 0.05) & (np.minimum(fv, 1 - fv) > 0.05) & (dist < 0.95)
    mask = hit & clear
    assert mask.sum() > 300
    expected = _checker_colour(u, v, S)
    np.testing.assert_allclose(frame.color[mask], expected[mask], atol=1e-6)


# ============================================================== 10. Fresnel (Schlick)

def _glass_ball():
    scene = lx.Scene(ambient=1.0, background=(1.0, 1.0, 1.0))
    scene.add(lx.primitives.sphere(radius=1.0), glass(1.5, kt=1.0))
    eye, target, fovy = (0.0, 0.0, 4.0), (0.0, 0.0, 0.0), math.radians(40)
    e, d = camera_rays(eye, target, (0, 1, 0), fovy, 48, 48)
    t, _ = sphere_hit(e, d, (0, 0, 0), 1.0)
    hit = np.isfinite(t)
    N = e + np.where(hit, t, 0)[..., None] * d
    cos_i = -_dot(_unit(d), N)
    return scene, lx.Camera(eye=eye, target=target, fovy=fovy), hit, cos_i


def _schlick(cos_i, n1=1.0, n2=1.5):
    r0 = ((n1 - n2) / (n1 + n2)) ** 2
    return r0 + (1 - r0) * (1 - cos_i) ** 5


def test_fresnel_weights_reflection_towards_grazing_angles():
    """max_depth = 1 isolates the reflection: the refracted ray's next hit is the inside
    of the ball, whose local colour is 0, and nothing is traced beyond it. The reflected
    ray sees the white background, so a pixel shows its reflected weight: 0 without
    Fresnel (kr = 0), Schlick's R(θ) = R0 + (1 − R0)(1 − cos θ)^5 with it."""
    scene, cam, hit, cos_i = _glass_ball()
    plain = lx.render(scene, cam, 48, 48, max_depth=1, **RT)
    fres = lx.render(scene, cam, 48, 48, max_depth=1, fresnel=True, **RT)
    assert hit.sum() > 400
    np.testing.assert_allclose(plain.color[hit], 0.0, atol=1e-7)
    expected = _schlick(cos_i)
    np.testing.assert_allclose(fres.color[hit][:, 0], expected[hit], atol=TOL)
    rim, centre = hit & (cos_i < 0.3), hit & (cos_i > 0.99)
    assert rim.sum() > 10 and centre.sum() > 4
    assert fres.color[rim][:, 0].min() > 0.15 > 3 * fres.color[centre][:, 0].max()
    np.testing.assert_allclose(fres.color[centre][:, 0], 0.04, atol=2e-3)   # R0 = (0.5/2.5)²


def test_fresnel_leaves_one_minus_r0_through_each_surface_at_normal_incidence():
    """max_depth = 2: front reflection R (background, weight R), through both surfaces
    (1 − R)² to the background; the inner reflection at the back meets the ball's inside
    (black) and stops. In a sphere the exit angle equals the entry angle, so both surfaces
    have the same R: the pixel is R + (1 − R)²; near normal incidence R0 + (1 − R0)²."""
    scene, cam, hit, cos_i = _glass_ball()
    plain = lx.render(scene, cam, 48, 48, max_depth=2, **RT)
    fres = lx.render(scene, cam, 48, 48, max_depth=2, fresnel=True, **RT)
    np.testing.assert_allclose(plain.color[hit], 1.0, atol=1e-6)
    R = _schlick(cos_i)
    # (towards the rim the secondary rays' start offset, SPEC §6, moves the exit angle a
    # little, and R changes fast with it there: the tolerance allows for that)
    np.testing.assert_allclose(fres.color[hit][:, 0], (R + (1 - R) ** 2)[hit], atol=1e-4)
    centre = hit & (cos_i > 0.999)
    assert centre.sum() >= 4
    np.testing.assert_allclose(fres.color[centre][:, 0], 0.04 + 0.96 ** 2, atol=5e-4)


# ============================================================== 11. anti-aliasing, arguments

def _edge_scene(W, H, edge_x):
    scene = lx.Scene(ambient=1.0, background=(0.1, 0.2, 0.3))
    scene.add(quad_z(-5, edge_x, -5, H + 5, 0.0), unlit((0.9, 0.7, 0.5)))
    cam = lx.OrthographicCamera(eye=(W / 2, H / 2, 10), target=(W / 2, H / 2, 0), height=H)
    return scene, cam


def test_samples_anti_alias_an_edge():
    W, H = 24, 8
    A, B = np.array([0.9, 0.7, 0.5]), np.array([0.1, 0.2, 0.3])
    scene, cam = _edge_scene(W, H, 10.5 + 1e-3)       # pixel column 10 straddles the edge
    one = lx.render(scene, cam, W, H, samples=1, **RT)
    np.testing.assert_allclose(one.color[:, :11], np.broadcast_to(A, (H, 11, 3)), atol=1e-7)
    np.testing.assert_allclose(one.color[:, 11:], np.broadcast_to(B, (H, W - 11, 3)), atol=1e-7)
    for n in (4, 9):
        aa = lx.render(scene, cam, W, H, samples=n, **RT)
        np.testing.assert_allclose(aa.color[:, :10], np.broadcast_to(A, (H, 10, 3)), atol=1e-7)
        np.testing.assert_allclose(aa.color[:, 11:], np.broadcast_to(B, (H, W - 11, 3)), atol=1e-7)
        edge = aa.color[:, 10]
        # strictly between: a mean of n samples each A or B, k of them A with 0 < k < n
        k = (edge[:, 0] - B[0]) / (A[0] - B[0]) * n
        assert np.allclose(k, np.round(k), atol=1e-4)
        assert ((np.round(k) > 0) & (np.round(k) < n)).all()
        np.testing.assert_allclose(edge, np.round(k)[:, None] / n * A + (1 - np.round(k)[:, None] / n) * B,
                                   atol=1e-6)
        # face id and depth still describe the pixel centre
        assert np.array_equal(aa.face_id, one.face_id)
        assert np.array_equal(aa.depth, one.depth)


@pytest.mark.parametrize("kw,match", [
    ({"samples": 3}, "samples"), ({"samples": 2}, "samples"), ({"samples": 0}, "samples"),
    ({"samples": 4.0}, "samples"), ({"max_depth": -1}, "max_depth"),
    ({"max_depth": 2.5}, "max_depth"), ({"renderer": "foo"}, "renderer"),
    ({"renderer": None}, "renderer"),
])
def test_raytrace_rejects_bad_arguments(kw, match):
    scene, cam = _edge_scene(8, 8, 4.0)
    args = dict(renderer="raytrace")
    args.update(kw)
    with pytest.raises(lx.LuxelError, match=match) as info:
        lx.render(scene, cam, 8, 8, **args)
    assert "\n" not in str(info.value)


# ============================================================== 12. determinism, no JIT

JIT_SCRIPT = textwrap.dedent("""
    import math, sys
    import numpy as np
    import luxel as lx

    def run(prefix):
        scene = lx.Scene(ambient=(0.2, 0.25, 0.3), background=(0.3, 0.4, 0.6))
        T = lambda x, y, z: np.array([[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1.0]])
        scene.add(lx.primitives.sphere(radius=0.6, slices=6, stacks=4),
                  lx.Material(diffuse=(0.8, 0.3, 0.2), specular=0.6, shininess=12, reflectivity=0.3),
                  transform=T(-0.7, 0.0, -0.5))
        scene.add(lx.primitives.sphere(radius=0.5, slices=6, stacks=4),
                  lx.Material(diffuse=0.0, ambient=0.0, specular=0.5, transparency=0.9,
                              reflectivity=0.1, ior=1.5),
                  transform=T(0.6, -0.1, 0.4))
        scene.add(lx.primitives.plane(width=6.0, depth=6.0), lx.Material(diffuse=(0.3, 0.7, 0.4)),
                  transform=T(0.0, -0.6, 0.0))
        scene.add_light(lx.PointLight(position=(2, 3, 4), intensity=(1.0, 0.9, 0.8), d0=1.0))
        scene.add_light(lx.DirectionalLight(direction=(0.3, -1, -0.5), intensity=0.3))
        cam = lx.Camera(eye=(0.3, 1.0, 3.5), target=(0, -0.2, 0), fovy=math.radians(50), near=0.5)
        out = []
        for analytic in (True, False):
            for fresnel in (False, True):
                f = lx.render(scene, cam, width=16, height=12, renderer="raytrace", max_depth=3,
                              analytic=analytic, fresnel=fresnel)
                out.append(f.color)
                out.append(f.depth[..., None].repeat(3, axis=2))
                out.append(f.face_id[..., None].repeat(3, axis=2).astype(np.float32))
        f = lx.render(scene, cam, width=16, height=12, renderer="raytrace", max_depth=3, samples=4)
        out.append(f.color)
        np.save(prefix, np.stack(out))

    if __name__ == "__main__":
        run(sys.argv[1])
""")


def test_two_renders_are_identical():
    scene, cam = _opaque_scene()
    scene.add(lx.primitives.sphere(radius=0.5), glass(1.5, kt=0.8, kr=0.2),
              transform=translation(0.3, 0.2, 1.5))
    a = lx.render(scene, cam, 48, 36, samples=4, fresnel=True, **RT)
    b = lx.render(scene, cam, 48, 36, samples=4, fresnel=True, **RT)
    assert np.array_equal(a.color, b.color)
    assert np.array_equal(a.depth, b.depth)
    assert np.array_equal(a.face_id, b.face_id)


def test_pure_python_tracer_matches_jit(tmp_path):
    a, b = with_and_without_jit(JIT_SCRIPT, tmp_path, "rt_jit_check")
    assert a.shape == b.shape == (13, 12, 16, 3)
    assert (a[2] == -2).any() and (a[8] >= 0).any()          # analytic spheres, then triangles
    np.testing.assert_allclose(a, b, atol=1e-5, rtol=0)


def test_a_mesh_marked_flat_is_shaded_with_its_face_normals():
    """SPEC §6 / issue: interpolated vertex normals for meshes, the face normal when the mesh
    is marked flat. A coarse sphere lit head-on: flat, every triangle shows one colour, and
    that colour is eq. (26) with the face normal at the hit point (here: ambient + kd N·L of a
    directional light, so it depends on N only)."""
    coarse = lx.primitives.sphere(slices=8, stacks=4)
    flat = lx.Mesh(coarse.positions, coarse.faces, coarse.normals, coarse.uvs, flat=True)
    cam = lx.OrthographicCamera(eye=(0, 0, 5), target=(0, 0, 0), height=2.4)
    frames = []
    for mesh in (coarse, flat):
        scene = lx.Scene(ambient=0.1)
        scene.add(mesh, lx.Material(diffuse=0.8))
        scene.add_light(lx.DirectionalLight(direction=(-0.3, -0.4, -1.0), intensity=1.0))
        frames.append(lx.render(scene, cam, 48, 48, renderer="raytrace", analytic=False))
    smooth, faceted = frames
    P, F = flat.positions, flat.faces
    L = -np.array([-0.3, -0.4, -1.0]) / np.linalg.norm([-0.3, -0.4, -1.0])
    for f in np.unique(faceted.face_id[faceted.face_id >= 0]):
        n = np.cross(P[F[f, 1]] - P[F[f, 0]], P[F[f, 2]] - P[F[f, 0]])
        n /= np.linalg.norm(n)
        expected = 0.1 * 0.8 + 0.8 * max(n @ L, 0.0)
        np.testing.assert_allclose(faceted.color[faceted.face_id == f], expected, atol=1e-5)
    # The smooth mesh interpolates: one face shows several colours.
    f = np.bincount(smooth.face_id[smooth.face_id >= 0]).argmax()
    assert np.ptp(smooth.color[smooth.face_id == f][:, 0]) > 0.01
