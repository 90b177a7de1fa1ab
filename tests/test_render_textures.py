"""Textured rendering end to end (lx.render with textured materials) against SPEC §5.

Every expected value is computed here with plain NumPy from SPEC §5 (and §1, §3, §4):
texel indices, GL_REPEAT / GL_CLAMP_TO_EDGE / GL_MIRRORED_REPEAT, bilinear weights,
the mip chain as 2x2 box averages, the level of detail, the perspective-correct (u, v)
of the point a pixel centre sees (ray–plane intersection). Nothing calls luxel's
sampling functions to produce an expectation.

Texel (i, j): i from the left, j from the BOTTOM (SPEC §5). Test images are built
bottom-first as ``level[j, i]`` and handed to ``lx.Texture`` flipped (``[::-1]``),
since Texture takes row 0 = the image's TOP row.

Two camera set-ups, as in test_render.py:

- ``pixel_camera(W, H)``: orthographic, window x, y == world x, y; pixel (col, row)
  has its centre at world (col + 0.5, H - row - 0.5).
- a perspective camera, inverted by ``camera_rays``.
"""

import math

import numpy as np
import pytest
from PIL import Image

import luxel as lx
from helpers.cameras import pixel_camera, pixel_centres
from helpers.model import dot as _dot, unit as _unit  # noqa: F401

TOL = 1e-5


# ============================================================== cameras and geometry

def ortho_depth(z, cam_z=10.0, near=0.5, far=100.0):
    """Window depth of world z seen by pixel_camera (glOrtho: linear in eye depth)."""
    return ((cam_z - z) - near) / (far - near)


def camera_basis(eye, target, up):
    eye = np.asarray(eye, float)
    f = _unit(np.asarray(target, float) - eye)
    s = _unit(np.cross(f, up))
    u = np.cross(s, f)
    return eye, f, s, u


def camera_rays(eye, target, up, fovy, W, H, xw=None, yw=None):
    """Ray through each window point (default: pixel centres) of a gluLookAt +
    gluPerspective camera: (eye, d) with d . forward == 1 (t = eye-space depth)."""
    eye, f, s, u = camera_basis(eye, target, up)
    if xw is None:
        xw, yw = pixel_centres(W, H)
    xn = 2 * np.asarray(xw) / W - 1
    yn = 2 * np.asarray(yw) / H - 1
    t = math.tan(fovy / 2)
    d = f + (xn * t * W / H)[..., None] * s + (yn * t)[..., None] * u
    return eye, d


def project(eye, target, up, fovy, W, H, P):
    """Window (x, y) of world points P (..., 3) through the same camera."""
    eye, f, s, u = camera_basis(eye, target, up)
    v = np.asarray(P, float) - eye
    depth = v @ f
    t = math.tan(fovy / 2)
    x = ((v @ s) / depth / (t * W / H) + 1) * W / 2
    y = ((v @ u) / depth / t + 1) * H / 2
    return np.stack([x, y], axis=-1)


def hit_plane(eye, d, n, c):
    """Ray parameter t where eye + t d meets the plane n . p = c."""
    n = np.asarray(n, float)
    return (c - n @ eye) / _dot(d, n)


def bary2(px, py, a, b, c):
    """2D barycentrics of (px, py) in triangle abc."""
    (ax, ay), (bx, by), (cx, cy) = a, b, c
    area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    l0 = ((cx - bx) * (py - by) - (cy - by) * (px - bx)) / area
    l1 = ((ax - cx) * (py - cy) - (ay - cy) * (px - cx)) / area
    return np.stack([l0, l1, 1 - l0 - l1], axis=-1)


QUAD_FACES = [[0, 1, 2], [0, 2, 3]]


def uv_quad(x0, y0, x1, y1, u0, v0, u1, v1, z=0.0):
    """Axis-aligned quad in z = const facing +z, (u, v) affine in (x, y):
    (x0, y0) -> (u0, v0), (x1, y1) -> (u1, v1)."""
    pos = [[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]]
    uvs = [[u0, v0], [u1, v0], [u1, v1], [u0, v1]]
    return lx.Mesh(pos, QUAD_FACES, normals=np.tile([0.0, 0.0, 1.0], (4, 1)), uvs=uvs)


def quad_uv_at(x, y, x0, y0, x1, y1, u0, v0, u1, v1):
    return u0 + (x - x0) / (x1 - x0) * (u1 - u0), v0 + (y - y0) / (y1 - y0) * (v1 - v0)


def texture_from(level, **kw):
    """lx.Texture of a bottom-first level[j, i] (Texture wants the top row first)."""
    return lx.Texture(np.ascontiguousarray(np.asarray(level)[::-1]), **kw)


def unlit_material(texture, **kw):
    """ka = kd = 1, no specular: with Ia = 1 and no lights, colour == texel exactly."""
    return lx.Material(diffuse=1.0, specular=0.0, texture=texture, **kw)


def render_unlit(meshes_materials, W, H, camera=None, shading="phong", **kw):
    scene = lx.Scene(ambient=1.0, background=(0.0, 0.0, 0.0))
    for mesh, mat in meshes_materials:
        scene.add(mesh, mat)
    return lx.render(scene, camera or pixel_camera(W, H), width=W, height=H, shading=shading, **kw)


# ============================================================== SPEC §5 by hand

def wrap_ref(i, n, mode):
    """GL_REPEAT / GL_CLAMP_TO_EDGE / GL_MIRRORED_REPEAT on integer texel indices."""
    i = np.asarray(i, np.int64)
    if mode == "repeat":
        return np.mod(i, n)
    if mode == "clamp":
        return np.clip(i, 0, n - 1)
    assert mode == "mirror"
    m = np.mod(i, 2 * n)                          # 0 .. n-1 forwards, n .. 2n-1 backwards
    return np.where(m < n, m, 2 * n - 1 - m)


def _modes(wrap):
    return (wrap, wrap) if isinstance(wrap, str) else tuple(wrap)


def nearest_ref(level, u, v, wrap="repeat"):
    """Texel (floor(u W), floor(v H)) of bottom-first level[j, i], wrapped."""
    ws, wt = _modes(wrap)
    h, w = level.shape[:2]
    i = wrap_ref(np.floor(np.asarray(u) * w), w, ws)
    j = wrap_ref(np.floor(np.asarray(v) * h), h, wt)
    return level[j, i]


def bilinear_ref(level, u, v, wrap="repeat"):
    """The 4 texels around (u W - 0.5, v H - 0.5), weighted by the fractions, each wrapped."""
    ws, wt = _modes(wrap)
    h, w = level.shape[:2]
    x = np.asarray(u) * w - 0.5
    y = np.asarray(v) * h - 0.5
    i0 = np.floor(x)
    j0 = np.floor(y)
    a = (x - i0)[..., None]
    b = (y - j0)[..., None]
    i0 = i0.astype(np.int64)
    j0 = j0.astype(np.int64)

    def t(i, j):
        return level[wrap_ref(j, h, wt), wrap_ref(i, w, ws)]

    return ((1 - a) * (1 - b) * t(i0, j0) + a * (1 - b) * t(i0 + 1, j0)
            + (1 - a) * b * t(i0, j0 + 1) + a * b * t(i0 + 1, j0 + 1))


def mip_chain(level0):
    """Levels as 2x2 box averages (sizes halve; power-of-two sides only here)."""
    levels = [np.asarray(level0, float)]
    while max(levels[-1].shape[:2]) > 1:
        a = levels[-1]
        h, w = a.shape[:2]
        assert h % 2 == 0 and w % 2 == 0, "test set-up: keep both sides powers of two"
        levels.append(0.25 * (a[0::2, 0::2] + a[1::2, 0::2] + a[0::2, 1::2] + a[1::2, 1::2]))
    return levels


def trilinear_ref(levels, u, v, lam, wrap="repeat"):
    """GL_LINEAR_MIPMAP_LINEAR per pixel: lam <= 0 -> bilinear on level 0, else bilinear on
    floor(lam) and floor(lam) + 1 (clamped to the last level), mixed by frac(lam)."""
    u, v, lam = (np.asarray(a, float) for a in (u, v, lam))
    last = len(levels) - 1
    out = np.zeros(u.shape + (levels[0].shape[2],))
    lam_c = np.clip(lam, 0.0, last)
    d1 = np.minimum(np.floor(lam_c).astype(int), last)
    d2 = np.minimum(d1 + 1, last)
    f = np.where(lam <= 0, 0.0, lam_c - np.floor(lam_c))
    for k in range(last + 1):
        m1 = d1 == k
        if m1.any():
            out[m1] += (1 - f[m1])[:, None] * bilinear_ref(levels[k], u[m1], v[m1], wrap)
        m2 = d2 == k
        if m2.any():
            out[m2] += f[m2][:, None] * bilinear_ref(levels[k], u[m2], v[m2], wrap)
    return out


def random_level(w, h, seed, channels=3, lo=0.05, hi=0.95):
    return np.random.default_rng(seed).uniform(lo, hi, size=(h, w, channels))


def safe_frac(s, margin):
    """s (texel coordinates) at least ``margin`` away from an integer (a texel edge)."""
    f = np.asarray(s) - np.floor(s)
    return (f > margin) & (f < 1 - margin)


# ============================================================== 1. nearest + wrap modes

W1, H1 = 48, 24
TW1, TH1 = 8, 4                  # non-square texture: W and H must not be swapped
LEVEL1 = random_level(TW1, TH1, seed=1)
# The quad covers the whole image with (u, v) from -1 to 2 on both axes: u * 8 = x/2 - 8
# and v * 4 = y/2 - 4, so pixel centres sit a quarter texel from the texel edges.
QUAD1 = (0.0, 0.0, float(W1), float(H1), -1.0, -1.0, 2.0, 2.0)


def render_quad1(wrap, filt="nearest", level=LEVEL1):
    mesh = uv_quad(*QUAD1)
    return render_unlit([(mesh, unlit_material(texture_from(level), texture_wrap=wrap,
                                                texture_filter=filt))], W1, H1)


def quad1_uv():
    xw, yw = pixel_centres(W1, H1)
    return quad_uv_at(xw, yw, *QUAD1)


WRAP_CASES = ["repeat", "clamp", "mirror", ("repeat", "mirror"), ("mirror", "clamp"),
              ("clamp", "repeat")]


@pytest.mark.parametrize("wrap", WRAP_CASES, ids=lambda w: w if isinstance(w, str) else "-".join(w))
def test_nearest_every_pixel_matches_gl_wrap_of_texel_indices(wrap):
    frame = render_quad1(wrap)
    assert (frame.face_id >= 0).all()
    u, v = quad1_uv()
    assert safe_frac(u * TW1, 0.2).all() and safe_frac(v * TH1, 0.2).all()
    expected = nearest_ref(LEVEL1, u, v, wrap)
    err = np.abs(frame.color - expected).max()
    assert err < TOL, f"max |colour - texel| = {err:.3g}"


def test_wrap_modes_really_differ_outside_unit_square():
    """The set-up above distinguishes the modes: each pair differs at many pixels, and all
    agree inside [0, 1]^2."""
    u, v = quad1_uv()
    imgs = {m: render_quad1(m).color for m in ("repeat", "clamp", "mirror")}
    inside = (u > 0) & (u < 1) & (v > 0) & (v < 1)
    for a, b in (("repeat", "clamp"), ("repeat", "mirror"), ("clamp", "mirror")):
        differ = np.abs(imgs[a] - imgs[b]).max(axis=-1) > 1e-3
        assert differ.sum() > 0.2 * differ.size, (a, b)
        assert not differ[inside].any(), (a, b)


def test_nearest_hand_checked_pixels():
    """A few pixels worked out without the vectorised helpers (texture 8 x 4, u, v in [-1, 2])."""
    frame_r = render_quad1("repeat").color
    frame_c = render_quad1("clamp").color
    frame_m = render_quad1("mirror").color
    # pixel (col 0, row 0): centre (0.5, 23.5): u*8 = 0.25 - 8 -> i = -8; v*4 = 11.75 - 4 -> j = 7
    #   repeat: i = 0, j = 3; clamp: i = 0, j = 3; mirror: i = -8 -> 7, j = 7 -> 0
    np.testing.assert_allclose(frame_r[0, 0], LEVEL1[3, 0], atol=TOL)
    np.testing.assert_allclose(frame_c[0, 0], LEVEL1[3, 0], atol=TOL)
    np.testing.assert_allclose(frame_m[0, 0], LEVEL1[0, 7], atol=TOL)
    # pixel (col 5, row 20): centre (5.5, 3.5): u*8 = 2.75 - 8 -> i = -6; v*4 = 1.75 - 4 -> j = -3
    #   repeat: (2, 1); clamp: (0, 0); mirror: i = -6 -> 5, j = -3 -> 2
    np.testing.assert_allclose(frame_r[20, 5], LEVEL1[1, 2], atol=TOL)
    np.testing.assert_allclose(frame_c[20, 5], LEVEL1[0, 0], atol=TOL)
    np.testing.assert_allclose(frame_m[20, 5], LEVEL1[2, 5], atol=TOL)
    # pixel (col 40, row 2): centre (40.5, 21.5): u*8 = 20.25 - 8 -> i = 12; v*4 -> j = 6
    #   repeat: (4, 2); clamp: (7, 3); mirror: i = 12 -> 3, j = 6 -> 1
    np.testing.assert_allclose(frame_r[2, 40], LEVEL1[2, 4], atol=TOL)
    np.testing.assert_allclose(frame_c[2, 40], LEVEL1[3, 7], atol=TOL)
    np.testing.assert_allclose(frame_m[2, 40], LEVEL1[1, 3], atol=TOL)


def test_v_zero_is_the_image_bottom_row():
    """With v increasing upwards, the image's top row (array row 0) is at the top of the quad,
    its left column at the left."""
    W = H = 16
    top_first = np.zeros((2, 2, 3))
    top_first[0, 0] = (1, 0, 0)      # top-left: red
    top_first[0, 1] = (0, 1, 0)      # top-right: green
    top_first[1, 0] = (0, 0, 1)      # bottom-left: blue
    top_first[1, 1] = (1, 1, 0)      # bottom-right: yellow
    mesh = uv_quad(0, 0, W, H, 0, 0, 1, 1)
    frame = render_unlit([(mesh, unlit_material(lx.Texture(top_first), texture_filter="nearest"))],
                         W, H)
    c = frame.color
    np.testing.assert_allclose(c[:8, :8], np.broadcast_to((1, 0, 0), (8, 8, 3)), atol=TOL)
    np.testing.assert_allclose(c[:8, 8:], np.broadcast_to((0, 1, 0), (8, 8, 3)), atol=TOL)
    np.testing.assert_allclose(c[8:, :8], np.broadcast_to((0, 0, 1), (8, 8, 3)), atol=TOL)
    np.testing.assert_allclose(c[8:, 8:], np.broadcast_to((1, 1, 0), (8, 8, 3)), atol=TOL)


def test_uint8_texture_and_png_file_keep_orientation(tmp_path):
    """A PNG written top row first shows its top row at the top; uint8 is divided by 255."""
    W = H = 12
    rng = np.random.default_rng(7)
    top_first = rng.integers(0, 256, size=(3, 4, 3), dtype=np.uint8)
    path = tmp_path / "tex.png"
    Image.fromarray(top_first).save(path)
    mesh = uv_quad(0, 0, W, H, 0, 0, 1, 1)
    xw, yw = pixel_centres(W, H)
    u, v = quad_uv_at(xw, yw, 0, 0, W, H, 0, 0, 1, 1)
    expected = nearest_ref(top_first[::-1].astype(float) / 255.0, u, v)
    for tex in (lx.Texture(top_first), lx.Texture.load(path)):
        frame = render_unlit([(mesh, unlit_material(tex, texture_filter="nearest"))], W, H)
        np.testing.assert_allclose(frame.color, expected, atol=TOL)
    # row 0 of the image (top) shows the PNG's top row: column 0 of it
    np.testing.assert_allclose(frame.color[0, 0], top_first[0, 0] / 255.0, atol=TOL)


def test_checker_texel_zero_is_bottom_left():
    W = H = 16
    tex = lx.Texture.checker(squares=2, colors=((1.0, 0.2, 0.0), (0.0, 0.3, 1.0)), texels_per_square=1)
    mesh = uv_quad(0, 0, W, H, 0, 0, 1, 1)
    frame = render_unlit([(mesh, unlit_material(tex, texture_filter="nearest"))], W, H)
    np.testing.assert_allclose(frame.color[H - 1, 0], (1.0, 0.2, 0.0), atol=TOL)   # bottom-left
    np.testing.assert_allclose(frame.color[0, 0], (0.0, 0.3, 1.0), atol=TOL)       # top-left
    np.testing.assert_allclose(frame.color[0, W - 1], (1.0, 0.2, 0.0), atol=TOL)   # top-right


# ============================================================== 2. bilinear

def test_bilinear_texel_centres_and_midpoints():
    """A 4x4 texture on an 8x8-pixel quad placed so that the texel-space coordinate
    s = u W at pixel column k is 0.5 + k/2: even columns sit on texel centres, odd ones
    half-way between two texels (likewise for rows, from the bottom)."""
    W = H = 8
    level = random_level(4, 4, seed=2)
    s0, s1 = 0.25, W / 2 + 0.25             # s = x/2 + 0.25
    mesh = uv_quad(0, 0, W, H, s0 / 4, s0 / 4, s1 / 4, s1 / 4)
    frame = render_unlit([(mesh, unlit_material(texture_from(level), texture_filter="bilinear",
                                                texture_wrap="repeat"))], W, H)
    c = frame.color
    for k in range(W):                       # column
        for jw in range(H):                  # window row from the bottom
            row = H - 1 - jw
            if k % 2 == 0 and jw % 2 == 0:
                want = level[jw // 2, k // 2]
            elif k % 2 == 1 and jw % 2 == 0:
                want = 0.5 * (level[jw // 2, (k - 1) // 2] + level[jw // 2, ((k + 1) // 2) % 4])
            elif k % 2 == 0 and jw % 2 == 1:
                want = 0.5 * (level[(jw - 1) // 2, k // 2] + level[((jw + 1) // 2) % 4, k // 2])
            else:
                i0, i1 = (k - 1) // 2, ((k + 1) // 2) % 4
                j0, j1 = (jw - 1) // 2, ((jw + 1) // 2) % 4
                want = 0.25 * (level[j0, i0] + level[j0, i1] + level[j1, i0] + level[j1, i1])
            np.testing.assert_allclose(c[row, k], want, atol=TOL, err_msg=f"pixel col {k} row {row}")


@pytest.mark.parametrize("wrap", ["repeat", "clamp", "mirror"])
def test_bilinear_every_pixel_matches_numpy(wrap):
    """Arbitrary (non-aligned) mapping with (u, v) outside [0, 1]: GL_LINEAR everywhere."""
    W, H = 40, 28
    level = random_level(5, 6, seed=3)
    quad = (0.0, 0.0, float(W), float(H), -0.37, -0.61, 1.83, 1.29)
    mesh = uv_quad(*quad)
    frame = render_unlit([(mesh, unlit_material(texture_from(level), texture_filter="bilinear",
                                                texture_wrap=wrap))], W, H)
    xw, yw = pixel_centres(W, H)
    u, v = quad_uv_at(xw, yw, *quad)
    expected = bilinear_ref(level, u, v, wrap)
    assert np.abs(frame.color - expected).max() < TOL
    # and it is not nearest
    assert np.abs(frame.color - nearest_ref(level, u, v, wrap)).max() > 0.05


# ============================================================== 3. trilinear

def checker_level(n):
    j, i = np.mgrid[0:n, 0:n]
    return np.repeat(((i + j) % 2).astype(float)[..., None], 3, axis=2)


def render_minified(level, texels_per_pixel_x, texels_per_pixel_y=None, P=16, filt="trilinear",
                    wrap="repeat"):
    """A P x P pixel quad over (u, v) in [0, P tpx / TW] x [0, P tpy / TH]."""
    tpy = texels_per_pixel_x if texels_per_pixel_y is None else texels_per_pixel_y
    h, w = level.shape[:2]
    quad = (0.0, 0.0, float(P), float(P), 0.0, 0.0, P * texels_per_pixel_x / w, P * tpy / h)
    mesh = uv_quad(*quad)
    frame = render_unlit([(mesh, unlit_material(texture_from(level), texture_filter=filt,
                                                texture_wrap=wrap))], P, P)
    xw, yw = pixel_centres(P, P)
    return frame, quad_uv_at(xw, yw, *quad)


def test_trilinear_one_texel_per_pixel_is_level_zero():
    level = random_level(16, 16, seed=4)
    frame, (u, v) = render_minified(level, 1.0)
    np.testing.assert_allclose(frame.color, level[::-1], atol=TOL)   # texel centres: exact texels
    frame_c, _ = render_minified(checker_level(16), 1.0)
    np.testing.assert_allclose(frame_c.color, checker_level(16)[::-1], atol=TOL)


def test_trilinear_two_texels_per_pixel_is_level_one_box_average():
    frame_c, _ = render_minified(checker_level(32), 2.0)
    np.testing.assert_allclose(frame_c.color, 0.5, atol=TOL)          # 1-texel checker -> grey
    level = random_level(32, 32, seed=5)
    frame, _ = render_minified(level, 2.0)
    box = 0.25 * (level[0::2, 0::2] + level[1::2, 0::2] + level[0::2, 1::2] + level[1::2, 1::2])
    np.testing.assert_allclose(frame.color, box[::-1], atol=TOL)
    # shifted by half a level-0 texel, pixel centres sit on level-0 texel centres: bilinear
    # then shows the checker itself, trilinear still the uniform grey of level 1
    P = 16
    quad = (0.0, 0.0, float(P), float(P), 0.5 / 32, 0.5 / 32, 1 + 0.5 / 32, 1 + 0.5 / 32)
    for filt, want in (("trilinear", np.full((P, P, 3), 0.5)),
                       ("bilinear", checker_level(32)[1::2, 1::2][::-1])):
        frame_s = render_unlit([(uv_quad(*quad), unlit_material(texture_from(checker_level(32)),
                                                                texture_filter=filt))], P, P)
        np.testing.assert_allclose(frame_s.color, want, atol=TOL, err_msg=filt)


def test_trilinear_four_texels_per_pixel_is_level_two():
    level = random_level(64, 64, seed=6)
    frame, _ = render_minified(level, 4.0)
    lv2 = mip_chain(level)[2]
    assert lv2.shape[:2] == (16, 16)
    np.testing.assert_allclose(frame.color, lv2[::-1], atol=TOL)
    frame_c, _ = render_minified(checker_level(64), 4.0)
    np.testing.assert_allclose(frame_c.color, 0.5, atol=TOL)


def test_trilinear_lod_uses_the_larger_derivative():
    """2 texels per pixel along x, 1 along y: rho = max(2, 1) -> level 1 exactly."""
    level = random_level(32, 16, seed=8)
    frame, _ = render_minified(level, 2.0, 1.0)
    lv1 = 0.25 * (level[0::2, 0::2] + level[1::2, 0::2] + level[0::2, 1::2] + level[1::2, 1::2])
    assert lv1.shape[:2] == (8, 16)
    xw, yw = pixel_centres(16, 16)
    u, v = xw * 2 / 32, yw / 16
    expected = bilinear_ref(lv1, u, v)
    np.testing.assert_allclose(frame.color, expected, atol=TOL)


@pytest.mark.parametrize("size,lam", [(64, 1.5), (64, 2.25), (8, 2.5), (8, 2.75)])
def test_trilinear_blends_two_levels_by_the_fraction_of_lambda(size, lam):
    """rho = 2^lam texels per pixel: (1 - frac) level floor(lam) + frac level floor(lam) + 1,
    bilinear in each, at every pixel (8 x 8: between the 2x2 level and the last, 1x1, one)."""
    level = random_level(size, size, seed=9)
    frame, (u, v) = render_minified(level, 2.0 ** lam)
    levels = mip_chain(level)
    d, f = int(math.floor(lam)), lam - math.floor(lam)
    expected = (1 - f) * bilinear_ref(levels[d], u, v) + f * bilinear_ref(levels[d + 1], u, v)
    np.testing.assert_allclose(frame.color, expected, atol=TOL)
    # neither level alone
    assert np.abs(frame.color - bilinear_ref(levels[d], u, v)).max() > 0.01
    assert np.abs(frame.color - bilinear_ref(levels[d + 1], u, v)).max() > 0.01


def test_trilinear_magnified_is_bilinear_on_level_zero():
    level = random_level(8, 8, seed=10)
    frame, (u, v) = render_minified(level, 0.3, 0.45)
    np.testing.assert_allclose(frame.color, bilinear_ref(level, u, v), atol=TOL)


def test_trilinear_minified_to_one_pixel_is_the_mean():
    """64 texels per pixel: lambda = 6 = the last level, the 1x1 average of the image."""
    level = random_level(64, 64, seed=11)
    W = H = 4
    mesh = uv_quad(1.0, 1.0, 2.0, 2.0, 0.0, 0.0, 1.0, 1.0)
    frame = render_unlit([(mesh, unlit_material(texture_from(level), texture_filter="trilinear"))],
                         W, H)
    assert (frame.face_id >= 0).sum() == 1
    np.testing.assert_allclose(frame.color[2, 1], level.reshape(-1, 3).mean(axis=0), atol=TOL)
    # non-square: 32 x 8 texels on one pixel, rho = max(32, 8): lambda = 5, the 1x1 level
    level = random_level(32, 8, seed=30)
    frame = render_unlit([(mesh, unlit_material(texture_from(level), texture_filter="trilinear"))],
                         W, H)
    np.testing.assert_allclose(frame.color[2, 1], level.reshape(-1, 3).mean(axis=0), atol=TOL)


def test_trilinear_follows_the_uv_transform():
    """uv_scale 2 on a 16-texel image drawn over 16 pixels: 2 texels per pixel -> level 1."""
    level = random_level(16, 16, seed=12)
    mesh = uv_quad(0, 0, 16, 16, 0, 0, 1, 1)
    frame = render_unlit([(mesh, unlit_material(texture_from(level), texture_filter="trilinear",
                                                uv_scale=(2.0, 2.0)))], 16, 16)
    xw, yw = pixel_centres(16, 16)
    expected = bilinear_ref(mip_chain(level)[1], 2 * xw / 16, 2 * yw / 16)
    np.testing.assert_allclose(frame.color, expected, atol=TOL)


# ============================================================== 4. perspective-correct (u, v)

N_ENC = 256


def encoding_level(n=N_ENC, alpha=None):
    """Texel (i, j) = ((i + 0.5)/n, (j + 0.5)/n, 0[, alpha]): each texel names itself."""
    j, i = np.mgrid[0:n, 0:n]
    chans = [(i + 0.5) / n, (j + 0.5) / n, np.zeros((n, n))]
    if alpha is not None:
        chans.append(alpha(i, j))
    return np.stack(chans, axis=-1)


def decode(color, n=N_ENC):
    """(i, j) of the texel an encoding_level render shows."""
    return (np.floor(color[..., 0] * n).astype(int), np.floor(color[..., 1] * n).astype(int))


PERSP = dict(eye=(0.0, -1.0, 1.0), target=(0.0, 2.5, 0.0), up=(0.0, 1.0, 0.0),
             fovy=math.radians(60))
CORNERS4 = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 8.0, 0.0], [-1.0, 8.0, 0.0]])
UVS4 = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])   # u = (x + 1)/2, v = y/8


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_perspective_correct_uv_matches_ray_plane_intersection(shading):
    W = H = 64
    mesh = lx.Mesh(CORNERS4, QUAD_FACES, normals=np.tile([0.0, 0.0, 1.0], (4, 1)), uvs=UVS4)
    cam = lx.Camera(near=0.1, far=50.0, **PERSP)
    frame = render_unlit([(mesh, unlit_material(texture_from(encoding_level()),
                                                texture_filter="nearest"))],
                         W, H, camera=cam, shading=shading)
    eye, d = camera_rays(PERSP["eye"], PERSP["target"], PERSP["up"], PERSP["fovy"], W, H)
    t = hit_plane(eye, d, (0, 0, 1), 0.0)
    P = eye + t[..., None] * d
    u, v = (P[..., 0] + 1) / 2, P[..., 1] / 8
    inside = (t > 0) & (u > 1e-3) & (u < 1 - 1e-3) & (v > 1e-3) & (v < 1 - 1e-3)
    safe = inside & safe_frac(u * N_ENC, 0.02) & safe_frac(v * N_ENC, 0.02)
    assert safe.sum() > 800
    assert (frame.face_id[inside] >= 0).all()
    gi, gj = decode(frame.color)
    wi, wj = np.floor(u * N_ENC).astype(int), np.floor(v * N_ENC).astype(int)
    bad = safe & ((gi != wi) | (gj != wj))
    assert not bad.any(), (f"{bad.sum()} pixels sample the wrong texel, e.g. at {np.argwhere(bad)[:3]}"
                           f": got {gi[bad][:3], gj[bad][:3]}, want {wi[bad][:3], wj[bad][:3]}")
    # and an affine (screen-linear) interpolation would be measurably wrong
    proj = project(PERSP["eye"], PERSP["target"], PERSP["up"], PERSP["fovy"], W, H, CORNERS4)
    xw, yw = pixel_centres(W, H)
    v_aff = np.full((H, W), np.nan)
    for f, tri in enumerate(QUAD_FACES):
        m = safe & (frame.face_id == f)
        lam = bary2(xw[m], yw[m], *proj[tri])
        v_aff[m] = lam @ UVS4[tri, 1]
    assert np.abs(v_aff[safe] - v[safe]).max() * N_ENC > 20         # > 20 texels off somewhere
    assert (np.floor(v_aff[safe] * N_ENC).astype(int) != gj[safe]).mean() > 0.5


def plane_uv_lod(cam, W, H, n, c, uv_of_P, tw, th, h=1e-4):
    """What a pixel centre sees on the plane n . p = c through camera cam = (eye, target, up,
    fovy): (u, v) = uv_of_P(point), lambda = log2 rho with rho the larger length of the
    screen derivatives of (u tw, v th) (central differences of the exact ray–plane (u, v)),
    the ray parameter t (= eye depth) and the point P."""
    def at(xw, yw):
        eye, d = camera_rays(*cam, W, H, xw=xw, yw=yw)
        t = hit_plane(eye, d, n, c)
        P = eye + t[..., None] * d
        u, v = uv_of_P(P)
        return u, v, t, P

    xw, yw = pixel_centres(W, H)
    u, v, t, P = at(xw, yw)
    ux1, vx1 = at(xw + h, yw)[:2]
    ux0, vx0 = at(xw - h, yw)[:2]
    uy1, vy1 = at(xw, yw + h)[:2]
    uy0, vy0 = at(xw, yw - h)[:2]
    dudx, dvdx = (ux1 - ux0) / (2 * h), (vx1 - vx0) / (2 * h)
    dudy, dvdy = (uy1 - uy0) / (2 * h), (vy1 - vy0) / (2 * h)
    rho = np.maximum(np.hypot(dudx * tw, dvdx * th), np.hypot(dudy * tw, dvdy * th))
    return u, v, np.log2(rho), t, P


PERSP_CAM = (PERSP["eye"], PERSP["target"], PERSP["up"], PERSP["fovy"])


def persp_quad_uv(P):
    return (P[..., 0] + 1) / 2, P[..., 1] / 8


def test_perspective_trilinear_lod_from_analytic_derivatives():
    """A receding plane with trilinear filtering: per pixel, lambda = log2 of the larger
    screen derivative of (u W, v H) of the point seen, then GL_LINEAR_MIPMAP_LINEAR."""
    W = H = 48
    level = random_level(32, 32, seed=13)
    mesh = lx.Mesh(CORNERS4, QUAD_FACES, normals=np.tile([0.0, 0.0, 1.0], (4, 1)), uvs=UVS4)
    cam = lx.Camera(near=0.1, far=50.0, **PERSP)
    frame = render_unlit([(mesh, unlit_material(texture_from(level), texture_filter="trilinear"))],
                         W, H, camera=cam)
    u, v, lam, t, P = plane_uv_lod(PERSP_CAM, W, H, (0, 0, 1), 0.0, persp_quad_uv, 32, 32)
    inside = (v > 0.01) & (v < 0.99) & (u > 0.01) & (u < 0.99) & (frame.face_id >= 0)
    assert inside.sum() > 500
    assert lam[inside].min() < 0 < 1 < lam[inside].max()        # magnified and minified parts
    expected = trilinear_ref(mip_chain(level), u[inside], v[inside], lam[inside])
    err = np.abs(frame.color[inside] - expected).max()
    assert err < 1e-4, f"max |colour - trilinear reference| = {err:.3g}"


@pytest.mark.parametrize("winding", ["front", "back"])
def test_perspective_trilinear_alpha_test_uses_the_same_filtered_alpha(winding):
    """Random alpha, trilinear, in perspective: a fragment is kept exactly where the
    GL_LINEAR_MIPMAP_LINEAR alpha of the analytic (u, v, lambda) is >= 0.5; also for the
    quad wound the other way, drawn as a back face with culling off."""
    W = H = 48
    rgba = np.concatenate([random_level(32, 32, seed=22), random_level(32, 32, seed=23, channels=1,
                                                                        lo=0.0, hi=1.0)], axis=-1)
    faces = QUAD_FACES if winding == "front" else [[0, 2, 1], [0, 3, 2]]
    mesh = lx.Mesh(CORNERS4, faces, normals=np.tile([0.0, 0.0, 1.0], (4, 1)), uvs=UVS4)
    cam = lx.Camera(near=0.1, far=50.0, **PERSP)
    frame = render_unlit([(mesh, unlit_material(texture_from(rgba), texture_filter="trilinear"))],
                         W, H, camera=cam, cull_backfaces=False)
    u, v, lam, t, P = plane_uv_lod(PERSP_CAM, W, H, (0, 0, 1), 0.0, persp_quad_uv, 32, 32)
    inside = (v > 0.01) & (v < 0.99) & (u > 0.01) & (u < 0.99) & (t > 0)
    expected = np.zeros((H, W, 4))
    expected[inside] = trilinear_ref(mip_chain(rgba), u[inside], v[inside], lam[inside])
    safe = inside & (np.abs(expected[..., 3] - 0.5) > 2e-3)
    want = expected[..., 3] >= 0.5
    assert (safe & want).sum() > 100 and (safe & ~want).sum() > 100
    got = frame.face_id >= 0
    bad = safe & (got != want)
    assert not bad.any(), (f"{bad.sum()} pixels disagree, e.g. {np.argwhere(bad)[:3]} with "
                           f"reference alpha {expected[bad][:3, 3]}")
    m = safe & want
    assert np.abs(frame.color[m] - expected[m][:, :3]).max() < 1e-4


# ============================================================== 5. modulate, separate specular

def eq26_parts(P, N, V, ka, kd, ks, n, ke, light_pos, Ip, att_k, Ia):
    """(base, extra) of eq. (26) for one point light: base = ka Ia + kd Ip (N.L) att,
    extra = ks Ip (R.V)^n att + emission (nothing from the light when N.L <= 0)."""
    P = np.asarray(P, float)
    N = _unit(np.broadcast_to(N, P.shape))
    V = _unit(np.broadcast_to(V, P.shape))
    to_light = np.asarray(light_pos, float) - P
    dist = np.linalg.norm(to_light, axis=-1)
    L = to_light / dist[..., None]
    att = 1.0 / (att_k[0] + att_k[1] * dist + att_k[2] * dist ** 2)
    ndl = _dot(N, L)
    R = 2 * N * ndl[..., None] - L
    spec = np.where(ndl > 0, np.maximum(_dot(R, V), 0.0) ** n, 0.0)
    diff = np.maximum(ndl, 0.0)
    ka, kd, ks, ke, Ip, Ia = (np.asarray(a, float) * np.ones(3) for a in (ka, kd, ks, ke, Ip, Ia))
    base = ka * Ia + kd * Ip * (diff * att)[..., None]
    extra = ke + ks * Ip * (spec * att)[..., None]
    return base, extra


EYE5, TARGET5, UP5, FOVY5 = (0.7, -4.0, 3.0), (0.0, 0.8, 0.0), (0.0, 1.0, 0.0), math.radians(50)
MAT5 = dict(ka=(0.3, 0.25, 0.2), kd=(0.5, 0.45, 0.6), ks=0.35, n=20.0, ke=(0.04, 0.02, 0.0))
LIGHT5 = dict(position=(0.5, 1.0, 1.5), intensity=1.2, attenuation=(0.8, 1.0, 0.0))
IA5 = 0.25


def render_lit_plane(level, mat=MAT5, light=LIGHT5, Ia=IA5, W=40, H=32, shading="phong"):
    """The z = 0 plane x, y in [-4, 4] with uv = ((x + 4)/8, (y + 4)/8), nearest filter."""
    pos = [[-4, -4, 0], [4, -4, 0], [4, 4, 0], [-4, 4, 0]]
    mesh = lx.Mesh(pos, QUAD_FACES, normals=np.tile([0.0, 0.0, 1.0], (4, 1)), uvs=UVS4)
    scene = lx.Scene(ambient=Ia)
    scene.add(mesh, lx.Material(ambient=mat["ka"], diffuse=mat["kd"], specular=mat["ks"],
                                shininess=mat["n"], emission=mat["ke"], texture=texture_from(level),
                                texture_filter="nearest"))
    scene.add_light(lx.PointLight(**light))
    cam = lx.Camera(eye=EYE5, target=TARGET5, up=UP5, fovy=FOVY5, near=0.1, far=100.0)
    frame = lx.render(scene, cam, width=W, height=H, shading=shading)
    eye, d = camera_rays(EYE5, TARGET5, UP5, FOVY5, W, H)
    t = hit_plane(eye, d, (0, 0, 1), 0.0)
    P = eye + t[..., None] * d
    u, v = (P[..., 0] + 4) / 8, (P[..., 1] + 4) / 8
    h, w = level.shape[:2]
    safe = ((t > 0) & (u > 0.001) & (u < 0.999) & (v > 0.001) & (v < 0.999)
            & safe_frac(u * w, 0.01) & safe_frac(v * h, 0.01))
    base, extra = eq26_parts(P, (0, 0, 1.0), eye - P, mat["ka"], mat["kd"], mat["ks"], mat["n"],
                             mat["ke"], light["position"], light["intensity"], light["attenuation"],
                             Ia)
    texel = nearest_ref(level, u, v)
    return frame, texel, base, extra, safe, P


def test_phong_texel_modulates_ambient_and_diffuse_only():
    level = random_level(8, 8, seed=14)
    frame, texel, base, extra, safe, _ = render_lit_plane(level)
    assert safe.sum() > 0.6 * safe.size
    expected = texel * base + extra
    assert expected[safe].max() < 1.0, "test set-up: keep unclamped values below 1"
    assert extra[safe].max() > 0.1                                # a real highlight is in view
    err = np.abs(frame.color[safe] - expected[safe]).max()
    assert err < TOL, f"max |colour - (texel base + extra)| = {err:.3g}"
    # the wrong combinations are measurably different
    assert np.abs(frame.color[safe] - texel[safe] * (base + extra)[safe]).max() > 0.05
    assert np.abs(frame.color[safe] - (base + extra)[safe]).max() > 0.05


def test_phong_textured_pixel_by_hand():
    """One pixel worked through with scalars only."""
    W, H = 40, 32
    col, row = 23, 11
    level = random_level(8, 8, seed=14)
    eye = np.array(EYE5)
    f = np.array(TARGET5) - eye
    f /= np.linalg.norm(f)
    s = np.cross(f, UP5)
    s /= np.linalg.norm(s)
    up = np.cross(s, f)
    xn = 2 * (col + 0.5) / W - 1
    yn = 2 * (H - row - 0.5) / H - 1
    th = math.tan(FOVY5 / 2)
    d = f + xn * th * (W / H) * s + yn * th * up
    P = eye - eye[2] / d[2] * d
    u, v = (P[0] + 4) / 8, (P[1] + 4) / 8
    i, j = math.floor(u * 8), math.floor(v * 8)
    assert 0 < u * 8 - i < 1 and 0 < v * 8 - j < 1
    tex = level[j, i]
    N = np.array([0.0, 0.0, 1.0])
    Lv = np.array(LIGHT5["position"]) - P
    dist = np.linalg.norm(Lv)
    L = Lv / dist
    V = (eye - P) / np.linalg.norm(eye - P)
    R = 2 * N * (N @ L) - L
    att = 1 / (0.8 + dist)
    ka, kd, ke = (np.array(MAT5[k]) for k in ("ka", "kd", "ke"))
    want = tex * (ka * IA5 + kd * 1.2 * (N @ L) * att) + 0.35 * 1.2 * max(R @ V, 0) ** 20 * att + ke
    frame = render_lit_plane(level)[0]
    np.testing.assert_allclose(frame.color[row, col], want, atol=TOL)


def test_specular_highlight_stays_white_on_a_dark_texel():
    dark = np.zeros((2, 2, 3))
    dark[:] = (0.12, 0.06, 0.0)
    mat = dict(ka=0.3, kd=0.6, ks=0.9, n=30.0, ke=0.0)
    light = dict(position=(0.0, 0.5, 1.2), intensity=2.0, attenuation=(0.5, 1.0, 0.0))
    frame, texel, base, extra, safe, _ = render_lit_plane(dark, mat=mat, light=light)
    expected = texel * base + extra
    assert expected[safe].max() < 1.0
    np.testing.assert_allclose(frame.color[safe], expected[safe], atol=TOL)
    r, c = np.unravel_index(np.argmax(np.where(safe, extra[..., 0], -1)), safe.shape)
    assert extra[r, c, 0] > 0.5
    peak = frame.color[r, c]
    assert peak[2] > 0.5                      # blue: the texel has none, the highlight is white
    assert np.ptp(peak - texel[r, c] * base[r, c]) < 1e-5         # the added part is grey/white
    # away from the highlight the surface is dark and has no blue at all
    dim = safe & (extra[..., 0] < 1e-7)
    assert dim.sum() > 50 and frame.color[dim][:, 2].max() < 1e-5


def _lit_ortho(shading):
    """32x32 pixel quad with an 8x8 texture (4 pixels per texel), a point light close above."""
    W = H = 32
    level = random_level(8, 8, seed=15)
    mesh = uv_quad(0, 0, W, H, 0, 0, 1, 1)
    mat = dict(ka=0.2, kd=0.7, ks=0.3, n=10.0, ke=(0.0, 0.03, 0.05))
    light = dict(position=(6.0, 25.0, 9.0), intensity=8.0, attenuation=(1.0, 1.0, 0.0))
    Ia = 0.3
    scene = lx.Scene(ambient=Ia)
    scene.add(mesh, lx.Material(ambient=mat["ka"], diffuse=mat["kd"], specular=mat["ks"],
                                shininess=mat["n"], emission=mat["ke"], texture=texture_from(level),
                                texture_filter="nearest"))
    scene.add_light(lx.PointLight(**light))
    frame = lx.render(scene, pixel_camera(W, H), width=W, height=H, shading=shading)
    parts = lambda P: eq26_parts(P, (0, 0, 1.0), (0, 0, 1.0), mat["ka"], mat["kd"], mat["ks"],  # noqa
                                 mat["n"], mat["ke"], light["position"], light["intensity"],
                                 light["attenuation"], Ia)
    xw, yw = pixel_centres(W, H)
    texel = nearest_ref(level, xw / W, yw / H)
    corners = np.array([[0, 0, 0], [W, 0, 0], [W, H, 0], [0, H, 0]], float)
    return frame, texel, parts, corners, xw, yw


def test_flat_shading_samples_the_texture_per_pixel():
    frame, texel, parts, corners, xw, yw = _lit_ortho("flat")
    assert set(np.unique(frame.face_id)) == {0, 1}
    expected = np.zeros(texel.shape)
    for f, tri in enumerate(QUAD_FACES):
        centroid = corners[tri].mean(axis=0)
        base, extra = parts(centroid)
        assert (base + extra).max() < 1.0
        m = frame.face_id == f
        expected[m] = texel[m] * base + extra
    np.testing.assert_allclose(frame.color, expected, atol=TOL)
    # adjacent pixels of one face differ where the texel changes (col 3 | col 4 in row 0)
    assert frame.face_id[0, 3] == frame.face_id[0, 4]
    assert np.abs(frame.color[0, 3] - frame.color[0, 4]).max() > 0.01


def test_gouraud_shading_samples_the_texture_per_pixel():
    frame, texel, parts, corners, xw, yw = _lit_ortho("gouraud")
    base_v, extra_v = parts(corners)
    assert (base_v + extra_v).max() < 1.0
    assert np.ptp(base_v[:, 0]) > 0.1                 # vertex colours really differ
    expected = np.zeros(texel.shape)
    for f, tri in enumerate(QUAD_FACES):
        m = frame.face_id == f
        lam = bary2(xw[m], yw[m], *corners[tri, :2])
        expected[m] = texel[m] * (lam @ base_v[tri]) + lam @ extra_v[tri]
    np.testing.assert_allclose(frame.color, expected, atol=TOL)
    assert frame.face_id[0, 3] == frame.face_id[0, 4]
    assert np.abs(frame.color[0, 3] - frame.color[0, 4]).max() > 0.01


def test_phong_ortho_textured_matches_per_pixel_model():
    frame, texel, parts, corners, xw, yw = _lit_ortho("phong")
    P = np.stack([xw, yw, np.zeros_like(xw)], axis=-1)
    base, extra = parts(P)
    np.testing.assert_allclose(frame.color, texel * base + extra, atol=TOL)


@pytest.mark.parametrize("shading", ["flat", "gouraud"])
def test_flat_and_gouraud_clamp_the_lit_colours_before_the_texel_multiplies(shading):
    """SPEC §4: flat / Gouraud colours are clamped to [0, 1] (per face / per vertex, as
    OpenGL clamps its primary and secondary colours) before interpolation; SPEC §5: the
    texel multiplies the ka + kd part, the specular part is added after."""
    W = H = 32
    level = random_level(8, 8, seed=31, lo=0.2, hi=0.6)
    mesh = uv_quad(0, 0, W, H, 0, 0, 1, 1)
    mat = dict(ka=0.2, kd=0.9, ks=0.15, n=4.0, ke=0.0)
    light = dict(position=(4.0, 28.0, 6.0), intensity=40.0, attenuation=(1.0, 1.0, 0.0))
    scene = lx.Scene(ambient=0.3)
    scene.add(mesh, lx.Material(ambient=mat["ka"], diffuse=mat["kd"], specular=mat["ks"],
                                shininess=mat["n"], texture=texture_from(level),
                                texture_filter="nearest"))
    scene.add_light(lx.PointLight(**light))
    frame = lx.render(scene, pixel_camera(W, H), width=W, height=H, shading=shading)
    xw, yw = pixel_centres(W, H)
    texel = nearest_ref(level, xw / W, yw / H)
    corners = np.array([[0, 0, 0], [W, 0, 0], [W, H, 0], [0, H, 0]], float)

    def parts(P):
        return eq26_parts(P, (0, 0, 1.0), (0, 0, 1.0), mat["ka"], mat["kd"], mat["ks"], mat["n"],
                          mat["ke"], light["position"], light["intensity"], light["attenuation"], 0.3)

    expected = np.zeros((H, W, 3))
    unclamped = np.zeros((H, W, 3))
    base_v, extra_v = parts(corners)
    for f, tri in enumerate(QUAD_FACES):
        m = frame.face_id == f
        if shading == "flat":
            b, e = parts(corners[tri].mean(axis=0))
            expected[m] = texel[m] * np.clip(b, 0, 1) + np.clip(e, 0, 1)
            unclamped[m] = texel[m] * b + e
        else:
            lam = bary2(xw[m], yw[m], *corners[tri, :2])
            expected[m] = texel[m] * (lam @ np.clip(base_v[tri], 0, 1)) + lam @ np.clip(extra_v[tri], 0, 1)
            unclamped[m] = texel[m] * (lam @ base_v[tri]) + lam @ extra_v[tri]
    expected = np.clip(expected, 0, 1)
    assert base_v.max() > 1.3 if shading == "gouraud" else True     # some vertex is over-bright
    assert np.abs(np.clip(unclamped, 0, 1) - expected).max() > 0.05   # clamping matters here
    np.testing.assert_allclose(frame.color, expected, atol=TOL)


# ============================================================== 6. alpha test

def alpha_scene(front_first, level, W=16, H=16, filt="nearest", back_width=12.0, wrap="repeat"):
    """A textured quad at z = 1 over the whole image in front of an untextured red quad at
    z = 0 covering x < back_width."""
    front = uv_quad(0, 0, W, H, 0, 0, 1, 1, z=1.0)
    back = uv_quad(0, 0, back_width, H, 0, 0, 1, 1, z=0.0)
    fm = unlit_material(texture_from(level), texture_filter=filt, texture_wrap=wrap)
    bm = lx.Material(diffuse=(1.0, 0.0, 0.0))
    items = [(front, fm), (back, bm)] if front_first else [(back, bm), (front, fm)]
    return render_unlit(items, W, H), (0, 1) if front_first else (2, 3)


@pytest.mark.parametrize("front_first", [True, False])
def test_alpha_below_half_cuts_out_and_half_is_kept(front_first):
    W = H = 16
    rng = np.random.default_rng(16)
    alphas = np.array([0.0, 0.25, 0.4999, 0.5, 0.5001, 0.75, 1.0, 0.49])
    a = rng.permutation(np.resize(alphas, 16)).reshape(4, 4)
    level = np.concatenate([random_level(4, 4, seed=17), a[..., None]], axis=-1)
    frame, front_faces = alpha_scene(front_first, level)
    xw, yw = pixel_centres(W, H)
    tex = nearest_ref(level, xw / W, yw / H)
    kept = tex[..., 3] >= 0.5
    assert kept.sum() > 40 and (~kept).sum() > 40
    on_front = np.isin(frame.face_id, front_faces)
    assert np.array_equal(on_front, kept), np.argwhere(on_front != kept)
    np.testing.assert_allclose(frame.color[kept], tex[kept][:, :3], atol=TOL)
    np.testing.assert_allclose(frame.depth[kept], ortho_depth(1.0), atol=1e-6)
    behind = ~kept & (xw < 12)
    hole = ~kept & (xw > 12)
    assert behind.sum() > 10 and hole.sum() > 5
    np.testing.assert_allclose(frame.color[behind], np.broadcast_to((1, 0, 0), (behind.sum(), 3)),
                               atol=TOL)
    np.testing.assert_allclose(frame.depth[behind], ortho_depth(0.0), atol=1e-6)
    assert not np.isin(frame.face_id[behind], front_faces).any()
    assert (frame.face_id[hole] == -1).all() and (frame.depth[hole] == 1.0).all()
    assert (frame.color[hole] == 0).all()
    # exactly 0.5 is kept, 0.4999 cut
    for value, keep in ((0.5, True), (0.4999, False), (0.49, False), (0.5001, True)):
        m = tex[..., 3] == value
        assert m.any() and (on_front[m] == keep).all(), value


def test_alpha_uint8_threshold():
    """uint8 alpha 128 (0.502) is kept, 127 (0.498) is cut."""
    W = H = 8
    top_first = np.full((1, 2, 4), 200, np.uint8)
    top_first[0, 0, 3] = 127
    top_first[0, 1, 3] = 128
    mesh = uv_quad(0, 0, W, H, 0, 0, 1, 1)
    frame = render_unlit([(mesh, unlit_material(lx.Texture(top_first), texture_filter="nearest"))],
                         W, H)
    assert (frame.face_id[:, :4] == -1).all()
    assert (frame.face_id[:, 4:] >= 0).all()


def test_alpha_test_uses_the_filtered_alpha():
    """Bilinear between alpha 0 and alpha 1: the filtered alpha decides (>= 0.5 kept)."""
    W, H = 16, 4
    level = np.zeros((1, 2, 4))
    level[0, 0] = (0.2, 0.4, 0.6, 0.0)
    level[0, 1] = (0.9, 0.7, 0.5, 0.8)
    mesh = uv_quad(0, 0, W, H, 0, 0, 1, 1)
    frame = render_unlit([(mesh, unlit_material(texture_from(level), texture_filter="bilinear",
                                                texture_wrap="clamp"))], W, H)
    xw, yw = pixel_centres(W, H)
    tex = bilinear_ref(level, xw / W, yw / H, "clamp")
    kept = tex[..., 3] >= 0.5
    assert 0 < kept[0].sum() < W
    assert np.array_equal(frame.face_id >= 0, kept)
    np.testing.assert_allclose(frame.color[kept], tex[kept][:, :3], atol=TOL)
    # the nearest-filtered alpha would cut a different set of pixels
    assert not np.array_equal(nearest_ref(level, xw / W, yw / H)[..., 3] >= 0.5, kept)


def test_alpha_cut_out_in_perspective_is_perspective_correct():
    """The alpha test's (u, v) must be the perspective-correct one too: the holes are where the
    analytic texel's alpha is 0."""
    W = H = 64
    alpha = lambda i, j: ((i // 32 + j // 16) % 2).astype(float)   # noqa: E731
    level = encoding_level(alpha=alpha)
    mesh = lx.Mesh(CORNERS4, QUAD_FACES, normals=np.tile([0.0, 0.0, 1.0], (4, 1)), uvs=UVS4)
    cam = lx.Camera(near=0.1, far=50.0, **PERSP)
    frame = render_unlit([(mesh, unlit_material(texture_from(level), texture_filter="nearest"))],
                         W, H, camera=cam)
    eye, d = camera_rays(PERSP["eye"], PERSP["target"], PERSP["up"], PERSP["fovy"], W, H)
    t = hit_plane(eye, d, (0, 0, 1), 0.0)
    P = eye + t[..., None] * d
    u, v = (P[..., 0] + 1) / 2, P[..., 1] / 8
    inside = (t > 0) & (u > 1e-3) & (u < 1 - 1e-3) & (v > 1e-3) & (v < 1 - 1e-3)
    safe = inside & safe_frac(u * N_ENC / 32, 0.01) & safe_frac(v * N_ENC / 16, 0.01) \
        & safe_frac(u * N_ENC, 0.02) & safe_frac(v * N_ENC, 0.02)
    want_kept = nearest_ref(level, u, v)[..., 3] >= 0.5
    got_kept = frame.face_id >= 0
    assert (safe & want_kept).sum() > 200 and (safe & ~want_kept).sum() > 200
    bad = safe & (got_kept != want_kept)
    assert not bad.any(), np.argwhere(bad)[:5]
    gi, gj = decode(frame.color)
    m = safe & want_kept
    assert np.array_equal(gi[m], np.floor(u[m] * N_ENC)) and np.array_equal(gj[m], np.floor(v[m] * N_ENC))


# ============================================================== 7. uv transform

UV_CASES = {
    "scale": dict(uv_scale=(3.0, 2.0)),
    "offset": dict(uv_offset=(0.3, -0.15625)),
    "rotation": dict(uv_rotation=0.4),
    "rotation_quarter": dict(uv_rotation=math.pi / 2),
    "all": dict(uv_scale=(1.5, 2.5), uv_rotation=-0.7, uv_offset=(0.2, 0.45)),
}


def uv_transform_ref(u, v, uv_scale=(1.0, 1.0), uv_offset=(0.0, 0.0), uv_rotation=0.0):
    """uv' = offset + R(rotation) diag(scale) uv."""
    su, sv = uv_scale
    c, s = math.cos(uv_rotation), math.sin(uv_rotation)
    x, y = su * u, sv * v
    return uv_offset[0] + c * x - s * y, uv_offset[1] + s * x + c * y


@pytest.mark.parametrize("case", sorted(UV_CASES))
@pytest.mark.parametrize("wrap", ["repeat", "mirror"])
def test_uv_transform_moves_the_texel_as_the_formula_says(case, wrap):
    W, H = 40, 32
    level = random_level(8, 4, seed=18)
    kw = UV_CASES[case]
    mesh = uv_quad(0, 0, W, H, 0, 0, 1, 1)
    frame = render_unlit([(mesh, unlit_material(texture_from(level), texture_filter="nearest",
                                                texture_wrap=wrap, **kw))], W, H)
    xw, yw = pixel_centres(W, H)
    u, v = uv_transform_ref(xw / W, yw / H, **kw)
    safe = safe_frac(u * 8, 1e-6) & safe_frac(v * 4, 1e-6)
    assert safe.mean() > 0.9
    expected = nearest_ref(level, u, v, wrap)
    err = np.abs(frame.color - expected)[safe].max()
    assert err < TOL, f"max error {err:.3g}"
    # sanity of the test: the untransformed mapping gives another picture
    assert np.abs(expected - nearest_ref(level, xw / W, yw / H, wrap)).max() > 0.05


def test_uv_rotation_is_applied_after_scale():
    """Non-uniform scale and a rotation: R·S, not S·R (the two give different pictures)."""
    W = H = 32
    level = random_level(8, 8, seed=19)
    kw = dict(uv_scale=(3.0, 1.0), uv_rotation=math.pi / 4)
    mesh = uv_quad(0, 0, W, H, 0, 0, 1, 1)
    frame = render_unlit([(mesh, unlit_material(texture_from(level), texture_filter="nearest", **kw))],
                         W, H)
    xw, yw = pixel_centres(W, H)
    u, v = uv_transform_ref(xw / W, yw / H, **kw)
    c = s = math.sqrt(0.5)
    u_sr, v_sr = 3.0 * (c * xw / W - s * yw / H), s * xw / W + c * yw / H     # S·R instead
    safe = safe_frac(u * 8, 1e-6) & safe_frac(v * 8, 1e-6)
    np.testing.assert_allclose(frame.color[safe], nearest_ref(level, u, v)[safe], atol=TOL)
    assert np.abs(frame.color - nearest_ref(level, u_sr, v_sr)).max() > 0.05


def test_uv_scale_tiles_with_repeat():
    """uv_scale (2, 2) with repeat: the picture repeats every half quad, in each direction."""
    W = H = 32
    level = random_level(4, 4, seed=20)
    mesh = uv_quad(0, 0, W, H, 0, 0, 1, 1)
    frame = render_unlit([(mesh, unlit_material(texture_from(level), texture_filter="nearest",
                                                uv_scale=(2.0, 2.0)))], W, H)
    c = frame.color
    np.testing.assert_allclose(c[:, :16], c[:, 16:], atol=TOL)
    np.testing.assert_allclose(c[:16], c[16:], atol=TOL)
    # one tile is the whole texture, 4 pixels per texel, top row of the image at the top
    np.testing.assert_allclose(c[16:, :16], np.repeat(np.repeat(level[::-1], 4, 0), 4, 1), atol=TOL)


def test_uv_offset_shifts_the_picture():
    """uv_offset (0.25, 0) with repeat: pixel x shows what pixel x + W/4 shows unshifted."""
    W = H = 32
    level = random_level(8, 8, seed=21)
    mesh = uv_quad(0, 0, W, H, 0, 0, 1, 1)

    def img(**kw):
        return render_unlit([(mesh, unlit_material(texture_from(level), texture_filter="nearest",
                                                   **kw))], W, H).color

    plain, shifted = img(), img(uv_offset=(0.25, 0.0))
    np.testing.assert_allclose(shifted[:, :24], plain[:, 8:], atol=TOL)
    np.testing.assert_allclose(shifted[:, 24:], plain[:, :8], atol=TOL)


# ============================================================== 8. near-plane clipping

NEAR8, FAR8, FOVY8 = 0.8, 100.0, math.radians(90)
CAM8 = ((0.3, 1.0, 0.0), (0.3, 0.0, -0.7), (0.0, 1.0, 0.0), FOVY8)
TILE8 = 4.0                                             # world units per texture repeat


def ground_quad(half, back=6.0):
    """The y = 0 ground, x in [-half, half], z from ``back`` (behind the eye) to -half, facing
    +y; u = x/4, v = -z/4."""
    pos = np.array([[-half, 0, back], [half, 0, back], [half, 0, -half], [-half, 0, -half]], float)
    uvs = np.stack([pos[:, 0] / TILE8, -pos[:, 2] / TILE8], axis=1)
    return lx.Mesh(pos, QUAD_FACES, normals=np.tile([0.0, 1.0, 0.0], (4, 1)), uvs=uvs)


def ground_uv(P):
    return P[..., 0] / TILE8, -P[..., 2] / TILE8


def render_ground(level, half, filt, W=64, H=48):
    cam = lx.Camera(eye=CAM8[0], target=CAM8[1], up=CAM8[2], fovy=FOVY8, near=NEAR8, far=FAR8)
    return render_unlit([(ground_quad(half), unlit_material(texture_from(level), texture_filter=filt))],
                        W, H, camera=cam)


# half 20: cut by the near plane only; half 5000: by the near and far planes and the guard band
@pytest.mark.parametrize("half", [20.0, 5000.0])
def test_near_clipped_textured_plane_samples_the_right_texels(half):
    """A ground quad reaching behind the camera is cut by the near plane; the texel every
    pixel shows (right down to the cut) is that of the ray–plane point, and the alpha
    test's holes are where they belong."""
    W, H = 64, 48
    alpha = lambda i, j: ((i // 64 + j // 64) % 2 == 0).astype(float)   # noqa: E731
    level = encoding_level(alpha=alpha)
    frame = render_ground(level, half, "nearest", W, H)
    u, v, lam, t, P = plane_uv_lod(CAM8, W, H, (0, 1, 0), 0.0, ground_uv, N_ENC, N_ENC)
    on_quad = (np.abs(P[..., 0]) < half - 0.1) & (P[..., 2] < 5.9) & (P[..., 2] > -half + 0.1)
    visible = (t > NEAR8) & (t < FAR8) & on_quad
    safe = (np.abs(t - NEAR8) > 1e-3) & (np.abs(t - FAR8) > 1e-1) & safe_frac(u * N_ENC, 0.02) \
        & safe_frac(v * N_ENC, 0.02) & safe_frac(u * 4, 0.002) & safe_frac(v * 4, 0.002)
    clipped = (t > 0) & (t < NEAR8 - 1e-3) & on_quad
    assert clipped.sum() > 100, "test set-up: part of the plane must be nearer than the near plane"
    kept = visible & (nearest_ref(level, u, v)[..., 3] >= 0.5)
    got = frame.face_id >= 0
    bad = safe & (got != kept)
    assert not bad.any(), np.argwhere(bad)[:5]
    assert not got[clipped & safe].any()
    near_cut = safe & kept & (t < 1.3 * NEAR8)
    assert near_cut.sum() > 20, near_cut.sum()
    gi, gj = decode(frame.color)
    wi = np.mod(np.floor(u * N_ENC), N_ENC).astype(int)
    wj = np.mod(np.floor(v * N_ENC), N_ENC).astype(int)
    m = safe & kept
    assert m.sum() > 500
    wrong = m & ((gi != wi) | (gj != wj))
    assert not wrong.any(), (f"{wrong.sum()} wrong texels, e.g. {np.argwhere(wrong)[:3]}; "
                             f"{(wrong & near_cut).sum()} of them near the cut")


@pytest.mark.parametrize("half", [20.0, 5000.0])
def test_near_clipped_plane_trilinear_and_its_alpha_test(half):
    """The same clipped ground, trilinear with random alpha: the colour and the holes follow
    the analytic (u, v) and lambda, also on the pieces the clipper made (whose source face
    has a vertex behind the eye)."""
    W, H = 64, 48
    rgba = np.concatenate([random_level(64, 64, seed=24), random_level(64, 64, seed=25, channels=1,
                                                                        lo=0.0, hi=1.0)], axis=-1)
    frame = render_ground(rgba, half, "trilinear", W, H)
    u, v, lam, t, P = plane_uv_lod(CAM8, W, H, (0, 1, 0), 0.0, ground_uv, 64, 64)
    on_quad = (np.abs(P[..., 0]) < half - 0.1) & (P[..., 2] < 5.9) & (P[..., 2] > -half + 0.1)
    visible = (t > NEAR8 + 1e-3) & (t < FAR8 - 1e-1) & on_quad
    expected = np.zeros((H, W, 4))
    expected[visible] = trilinear_ref(mip_chain(rgba), u[visible], v[visible], lam[visible])
    safe = visible & (np.abs(expected[..., 3] - 0.5) > 2e-3)
    want = expected[..., 3] >= 0.5
    assert (safe & want).sum() > 300 and (safe & ~want).sum() > 300
    assert (safe & want & (t < 1.3 * NEAR8)).sum() > 10
    assert lam[safe].min() < 0 and lam[safe].max() > 3
    got = frame.face_id >= 0
    bad = safe & (got != want)
    assert not bad.any(), (f"{bad.sum()} pixels disagree, e.g. {np.argwhere(bad)[:3]} with "
                           f"reference alpha {expected[bad][:3, 3]}")
    m = safe & want
    err = np.abs(frame.color[m] - expected[m][:, :3]).max()
    assert err < 1e-4, f"max |colour - trilinear reference| = {err:.3g}"


# ============================================================== more: several textures, graph, winding

def test_several_textures_and_materials_in_one_scene():
    """Quads side by side: texture A; an untextured material; texture B; texture A again
    through another material (other wrap and offset). Each shows its own texels."""
    W, H = 64, 16
    lvA = random_level(4, 4, seed=26)
    lvB = random_level(8, 2, seed=27)
    texA, texB = texture_from(lvA), texture_from(lvB)
    quads = [(0, 16), (16, 32), (32, 48), (48, 64)]
    uv = (-0.5, -0.5, 1.5, 1.5)
    mats = [unlit_material(texA, texture_filter="nearest", texture_wrap="repeat"),
            lx.Material(diffuse=(0.2, 0.6, 0.4)),
            unlit_material(texB, texture_filter="nearest", texture_wrap="clamp"),
            unlit_material(texA, texture_filter="nearest", texture_wrap="mirror",
                           uv_offset=(0.125, 0.0))]
    items = [(uv_quad(x0, 0, x1, H, *uv), m) for (x0, x1), m in zip(quads, mats)]
    frame = render_unlit(items, W, H)
    xw, yw = pixel_centres(W, H)
    expected = np.zeros((H, W, 3))
    for k, ((x0, x1), lvl, wrap, off) in enumerate(zip(quads, (lvA, None, lvB, lvA),
                                                     ("repeat", None, "clamp", "mirror"),
                                                     (0.0, 0.0, 0.0, 0.125))):
        m = (xw > x0) & (xw < x1)
        u, v = quad_uv_at(xw[m], yw[m], x0, 0, x1, H, *uv)
        expected[m] = (0.2, 0.6, 0.4) if lvl is None else nearest_ref(lvl, u + off, v, wrap)
    np.testing.assert_allclose(frame.color, expected, atol=TOL)


def test_texture_follows_the_node_transform():
    """(u, v) belong to the mesh: a quad rotated a quarter turn about the image centre by its
    node shows the texture rotated with it."""
    W = H = 32
    level = random_level(8, 8, seed=28)
    c = W / 2
    R = np.array([[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], float)  # Rz(90 deg)
    Tc = np.eye(4)
    Tc[:2, 3] = c
    Tm = np.eye(4)
    Tm[:2, 3] = -c
    M = Tc @ R @ Tm
    scene = lx.Scene(ambient=1.0)
    scene.add(uv_quad(0, 0, W, H, 0, 0, 1, 1),
              unlit_material(texture_from(level), texture_filter="nearest"), transform=M)
    frame = lx.render(scene, pixel_camera(W, H), width=W, height=H)
    xw, yw = pixel_centres(W, H)
    # the mesh point seen at (x, y) is M^-1 (x, y): rotate back by -90 deg about the centre
    qx, qy = c + (yw - c), c - (xw - c)
    np.testing.assert_allclose(frame.color, nearest_ref(level, qx / W, qy / H), atol=TOL)


def test_back_faces_drawn_with_culling_off_sample_and_cut_out_correctly():
    """A quad wound clockwise as seen (a back face): culled by default; with culling off it
    is drawn with its own (u, v), alpha test included (the rasterizer swaps its corners)."""
    W = H = 24
    alpha = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 0.7], [0.3, 1.0, 0.0]])
    rgba = np.concatenate([random_level(3, 3, seed=29), alpha[..., None]], axis=-1)
    pos = [[0, 0, 0], [W, 0, 0], [W, H, 0], [0, H, 0]]
    uvs = [[0, 0], [1, 0], [1, 1], [0, 1]]
    mesh = lx.Mesh(pos, [[0, 2, 1], [0, 3, 2]], normals=np.tile([0.0, 0.0, 1.0], (4, 1)), uvs=uvs)
    item = [(mesh, unlit_material(texture_from(rgba), texture_filter="nearest"))]
    assert (render_unlit(item, W, H).face_id == -1).all()
    frame = render_unlit(item, W, H, cull_backfaces=False)
    xw, yw = pixel_centres(W, H)
    tex = nearest_ref(rgba, xw / W, yw / H)
    kept = tex[..., 3] >= 0.5
    assert np.array_equal(frame.face_id >= 0, kept)
    np.testing.assert_allclose(frame.color[kept], tex[kept][:, :3], atol=TOL)


def test_greyscale_texture_is_replicated_to_rgb():
    W = H = 8
    grey = np.array([[0.1, 0.9], [0.4, 0.6]])          # top row first
    mesh = uv_quad(0, 0, W, H, 0, 0, 1, 1)
    frame = render_unlit([(mesh, unlit_material(lx.Texture(grey), texture_filter="nearest"))], W, H)
    np.testing.assert_allclose(frame.color[0, 0], (0.1, 0.1, 0.1), atol=TOL)
    np.testing.assert_allclose(frame.color[0, 7], (0.9, 0.9, 0.9), atol=TOL)
    np.testing.assert_allclose(frame.color[7, 0], (0.4, 0.4, 0.4), atol=TOL)
    np.testing.assert_allclose(frame.color[7, 7], (0.6, 0.6, 0.6), atol=TOL)


def test_rgba_png_cuts_out_its_transparent_pixels(tmp_path):
    W = H = 8
    img = np.zeros((2, 2, 4), np.uint8)
    img[..., :3] = [[[200, 10, 30], [40, 250, 60]], [[70, 80, 90], [100, 110, 120]]]
    img[..., 3] = [[255, 0], [255, 255]]               # top-right transparent
    path = tmp_path / "holes.png"
    Image.fromarray(img, mode="RGBA").save(path)
    mesh = uv_quad(0, 0, W, H, 0, 0, 1, 1)
    frame = render_unlit([(mesh, unlit_material(lx.Texture.load(path), texture_filter="nearest"))],
                         W, H)
    assert (frame.face_id[:4, 4:] == -1).all()
    assert (frame.face_id[:4, :4] >= 0).all() and (frame.face_id[4:] >= 0).all()
    np.testing.assert_allclose(frame.color[0, 0], np.array([200, 10, 30]) / 255, atol=TOL)
    np.testing.assert_allclose(frame.color[7, 7], np.array([100, 110, 120]) / 255, atol=TOL)


# ============================================================== 9. bad input

BAD_MATERIALS = [
    (dict(texture="foo"), r"texture"),
    (dict(texture=np.zeros((4, 4, 3))), r"texture"),
    (dict(texture_wrap="wrap"), r"texture_wrap.*'wrap'"),
    (dict(texture_wrap=("repeat", "bogus")), r"texture_wrap.*'bogus'"),
    (dict(texture_wrap=("repeat",)), r"texture_wrap"),
    (dict(texture_wrap=("repeat", "clamp", "mirror")), r"texture_wrap"),
    (dict(texture_filter="linear"), r"texture_filter.*'linear'"),
    (dict(texture_filter="mipmap"), r"texture_filter.*'mipmap'"),
    (dict(texture_filter=None), r"texture_filter"),
    # not strings at all: still a LuxelError naming the argument, not a TypeError
    (dict(texture_wrap=None), r"texture_wrap"),
    (dict(texture_wrap=3), r"texture_wrap"),
    (dict(texture_wrap=("repeat", ["clamp"])), r"texture_wrap"),
    (dict(texture_filter=["nearest"]), r"texture_filter"),
    (dict(uv_scale=(1.0, 2.0, 3.0)), r"uv_scale"),
    (dict(uv_scale=(np.nan, 1.0)), r"uv_scale"),
    (dict(uv_offset=(np.inf, 0.0)), r"uv_offset"),
    (dict(uv_rotation="a"), r"uv_rotation"),
]


def _one_line(exc):
    msg = str(exc.value)
    assert "\n" not in msg and msg.strip(), repr(msg)
    return msg


def _kw_id(kw):
    (key, value), = kw.items()
    return f"{key}={value!r}"[:40]


@pytest.mark.parametrize("kw,match", BAD_MATERIALS, ids=[_kw_id(kw) for kw, _ in BAD_MATERIALS])
def test_bad_material_texture_arguments(kw, match):
    with pytest.raises(lx.LuxelError, match=match) as exc:
        lx.Material(**kw)
    _one_line(exc)


BAD_TEXTURES = {
    "two_channels": (np.zeros((4, 4, 2)), r"shape"),
    "five_channels": (np.zeros((4, 4, 5)), r"shape"),
    "1d": (np.zeros(16), r"shape"),
    "4d": (np.zeros((2, 2, 2, 3)), r"shape"),
    "empty": (np.zeros((0, 4, 3)), r"empty"),
    "nan": (np.where(np.eye(4)[..., None] > 0, np.nan, 0.5) * np.ones((4, 4, 3)), r"NaN|non-finite"),
    "inf": (np.full((2, 2, 3), np.inf), r"inf|non-finite"),
    "out_of_range": (np.full((2, 2, 3), 1.5), r"\[0, 1\]"),
    "negative": (np.full((2, 2, 3), -0.1), r"\[0, 1\]"),
    "strings": (np.full((2, 2, 3), "a"), r"dtype"),
}


@pytest.mark.parametrize("name", sorted(BAD_TEXTURES))
def test_bad_texture_arrays(name):
    array, match = BAD_TEXTURES[name]
    with pytest.raises(lx.LuxelError, match=match) as exc:
        lx.Texture(array)
    _one_line(exc)


def test_texture_load_missing_file(tmp_path):
    path = tmp_path / "no_such_texture.png"
    with pytest.raises(lx.LuxelError, match="no_such_texture.png") as exc:
        lx.Texture.load(path)
    msg = _one_line(exc)
    assert "no such file" in msg.lower() or "not found" in msg.lower() or "does not exist" in msg.lower()


def test_texture_load_not_an_image(tmp_path):
    path = tmp_path / "junk.png"
    path.write_text("this is not a PNG\n")
    with pytest.raises(lx.LuxelError, match="junk.png") as exc:
        lx.Texture.load(path)
    _one_line(exc)


def test_texture_load_a_folder(tmp_path):
    with pytest.raises(lx.LuxelError, match="folder|directory") as exc:
        lx.Texture.load(tmp_path)
    _one_line(exc)


def test_texture_load_not_a_path():
    with pytest.raises(lx.LuxelError, match="path|file") as exc:
        lx.Texture.load(None)
    _one_line(exc)


def test_flatten_packs_a_set_of_textures_once():
    """The kernels' packed texels (every mip level copied into one array) are built once
    per set of textures, not per frame, and again when a material's texture changes."""
    from luxel.shading.textures import pack_textures
    checker, photo = lx.Texture.checker(2), lx.Texture(np.full((4, 8, 3), 0.25))
    photo_alpha = lx.Texture(np.dstack([np.ones((4, 4, 3)), np.full((4, 4), 0.25)]))
    material = lx.Material(texture=checker)
    scene = lx.Scene()
    scene.add(lx.primitives.plane(), material)
    first = scene.flatten().packed_textures
    assert scene.flatten().packed_textures is first
    for got, want in zip(first[:3], pack_textures([checker])):
        assert np.array_equal(got, want)
    assert first[3].tolist() == [False]
    for texture, alpha in ((photo, False), (photo_alpha, True)):
        material.texture = texture
        packed = scene.flatten().packed_textures
        assert packed is not first and np.array_equal(packed[0], pack_textures([texture])[0])
        assert packed[3].tolist() == [alpha]
    material.texture = None
    assert len(scene.flatten().textures) == 0 and scene.flatten().packed_textures[3].tolist() == [False]
    # a DrawList built by hand packs its own textures
    import dataclasses
    material.texture = photo
    draw = scene.flatten()
    fields = {f.name: getattr(draw, f.name) for f in dataclasses.fields(draw)
              if f.name != "packed_textures"}
    by_hand = lx.DrawList(**fields).packed_textures
    assert by_hand is not draw.packed_textures
    for got, want in zip(by_hand, draw.packed_textures):
        assert np.array_equal(got, want)
