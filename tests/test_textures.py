"""Textures and sampling (luxel.shading.textures), SPEC §5.

Expected values are written out by hand or computed here with plain NumPy, never with
the module's own functions. Texel (i, j): i from the left, j from the BOTTOM; test
images are built from a function of (i, j) and handed to Texture top row first, as
Pillow / NumPy images are.
"""

from __future__ import annotations

import io
import math
import os
import textwrap

import numpy as np
import pytest
from PIL import Image

from helpers.nojit import with_and_without_jit
from luxel.errors import LuxelError
from luxel.shading import textures as T
from luxel.shading.textures import (FILTER_BILINEAR, FILTER_NEAREST, FILTER_TRILINEAR, MAX_LEVELS,
                                    WRAP_CLAMP, WRAP_MIRROR, WRAP_REPEAT, Texture, pack_textures)

WRAPS = {"repeat": WRAP_REPEAT, "clamp": WRAP_CLAMP, "mirror": WRAP_MIRROR}


def grid_image(W, H):
    """Float RGBA image, top row first, whose texel (i, j) is (i/8, j/8, (i + W j)/(W H), 1)."""
    img = np.zeros((H, W, 4))
    for j in range(H):
        for i in range(W):
            img[H - 1 - j, i] = (i / 8, j / 8, (i + W * j) / (W * H), 1.0)
    return img


def texel(W, H, i, j):
    """The colour grid_image gives texel (i, j) (already-wrapped indices)."""
    return np.array([i / 8, j / 8, (i + W * j) / (W * H), 1.0])


def packed(*textures):
    return pack_textures(list(textures))


def sample(tex_arrays, filt, ws, wt, u, v, d=(0.0, 0.0, 0.0, 0.0), tex=0):
    texels, table, n_levels = tex_arrays
    return np.array(T.sample(texels, table, n_levels, tex, filt, ws, wt, u, v, *d))


# ----------------------------------------------------------------------------- wrap

# Index -7 .. 7 on an axis of 3 texels, written out by hand from the GL definitions.
WRAP_TABLE_3 = {
    WRAP_REPEAT: [2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1],
    WRAP_CLAMP: [0, 0, 0, 0, 0, 0, 0, 0, 1, 2, 2, 2, 2, 2, 2],
    WRAP_MIRROR: [0, 0, 1, 2, 2, 1, 0, 0, 1, 2, 2, 1, 0, 0, 1],
}
# Index -9 .. 9 on an axis of 4 texels.
WRAP_TABLE_4 = {
    WRAP_REPEAT: [3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1],
    WRAP_CLAMP: [0] * 9 + [0, 1, 2, 3] + [3] * 6,
    WRAP_MIRROR: [0, 0, 1, 2, 3, 3, 2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0, 0, 1],
}


@pytest.mark.parametrize("mode", [WRAP_REPEAT, WRAP_CLAMP, WRAP_MIRROR])
def test_wrap_matches_hand_tables(mode):
    assert [T.wrap(i, 3, mode) for i in range(-7, 8)] == WRAP_TABLE_3[mode]
    assert [T.wrap(i, 4, mode) for i in range(-9, 10)] == WRAP_TABLE_4[mode]
    assert [T.wrap(i, 1, mode) for i in range(-5, 6)] == [0] * 11


@pytest.mark.parametrize("mode", [WRAP_REPEAT, WRAP_CLAMP, WRAP_MIRROR])
def test_wrap_pair_is_two_wraps(mode):
    for size in (1, 2, 3, 4, 5, 8, 12, 16):  # powers of two wrap by a mask, the others by %
        for i in range(-3 * size - 2, 3 * size + 2):
            assert T.wrap_pair(i, size, mode) == (T.wrap(i, size, mode), T.wrap(i + 1, size, mode))


def test_wrap_registries():
    assert T.WRAP_MODES == {"repeat": 0, "clamp": 1, "mirror": 2}
    assert T.FILTERS == {"nearest": 0, "bilinear": 1, "trilinear": 2}
    assert MAX_LEVELS == 16


# -------------------------------------------------------------------------- nearest

W4, H2 = 4, 2


@pytest.fixture(scope="module")
def grid():
    return packed(Texture(grid_image(W4, H2)))


def test_nearest_at_texel_centres(grid):
    for j in range(H2):
        for i in range(W4):
            got = sample(grid, FILTER_NEAREST, WRAP_REPEAT, WRAP_REPEAT, (i + 0.5) / W4, (j + 0.5) / H2)
            np.testing.assert_array_equal(got, texel(W4, H2, i, j).astype(np.float32))


def test_nearest_on_texel_boundaries_uses_floor(grid):
    # u = i/W lies on the boundary between texels i-1 and i: floor(u W) = i.
    for i, u in [(0, 0.0), (1, 0.25), (2, 0.5), (3, 0.75)]:
        got = sample(grid, FILTER_NEAREST, WRAP_CLAMP, WRAP_CLAMP, u, 0.25)
        np.testing.assert_allclose(got, texel(W4, H2, i, 0), atol=1e-7)
    got = sample(grid, FILTER_NEAREST, WRAP_CLAMP, WRAP_CLAMP, 0.125, 0.5)     # v H = 1 -> row 1
    np.testing.assert_allclose(got, texel(W4, H2, 0, 1), atol=1e-7)


# u -> texel column for each wrap mode (W = 4), by hand: x = u W, i = floor(x), then wrap.
NEAREST_OUTSIDE = [
    # u       repeat clamp mirror
    (1.0,     0,     3,    3),     # i = 4
    (1.125,   0,     3,    3),     # i = 4
    (1.25,    1,     3,    2),     # i = 5
    (1.875,   3,     3,    0),     # i = 7
    (2.125,   0,     3,    0),     # i = 8
    (-0.25,   3,     0,    0),     # i = -1
    (-0.3,    2,     0,    1),     # i = -2
    (-1.0,    0,     0,    3),     # i = -4
]


@pytest.mark.parametrize("u, rep, clamp, mirror", NEAREST_OUTSIDE)
def test_nearest_outside_unit_square(grid, u, rep, clamp, mirror):
    for mode, i in ((WRAP_REPEAT, rep), (WRAP_CLAMP, clamp), (WRAP_MIRROR, mirror)):
        got = sample(grid, FILTER_NEAREST, mode, WRAP_CLAMP, u, 0.25)
        np.testing.assert_allclose(got, texel(W4, H2, i, 0), atol=1e-7, err_msg=f"mode {mode}")
    tall = packed(Texture(grid_image(2, 4)))    # the same along v, on a 4-high image
    for mode, j in ((WRAP_REPEAT, rep), (WRAP_CLAMP, clamp), (WRAP_MIRROR, mirror)):
        got = sample(tall, FILTER_NEAREST, WRAP_CLAMP, mode, 0.25, u)
        np.testing.assert_allclose(got, texel(2, 4, 0, j), atol=1e-7, err_msg=f"mode {mode}")


def test_v_zero_is_the_bottom_row():
    img = np.zeros((2, 2, 3), np.uint8)
    img[0] = (255, 0, 0)      # top row red
    img[1] = (0, 0, 255)      # bottom row blue
    t = Texture(img)
    np.testing.assert_array_equal(t.levels[0][0, :, :3], [[0, 0, 1], [0, 0, 1]])   # row 0 = bottom
    p = packed(t)
    blue, red = [0, 0, 1, 1], [1, 0, 0, 1]
    for filt in (FILTER_NEAREST, FILTER_BILINEAR, FILTER_TRILINEAR):
        np.testing.assert_allclose(sample(p, filt, WRAP_CLAMP, WRAP_CLAMP, 0.5, 0.05), blue, atol=1e-7)
        np.testing.assert_allclose(sample(p, filt, WRAP_CLAMP, WRAP_CLAMP, 0.5, 0.95), red, atol=1e-7)


# ------------------------------------------------------------------------- bilinear

def test_bilinear_at_texel_centre_is_the_texel(grid):
    for mode in WRAPS.values():
        for j in range(H2):
            for i in range(W4):
                got = sample(grid, FILTER_BILINEAR, mode, mode, (i + 0.5) / W4, (j + 0.5) / H2)
                np.testing.assert_array_equal(got, texel(W4, H2, i, j).astype(np.float32))


def test_bilinear_between_two_and_four_texels(grid):
    t = lambda i, j: texel(W4, H2, i, j).astype(np.float32).astype(np.float64)
    # halfway between (1, 0) and (2, 0): u = 2/4, v at row 0's centre
    got = sample(grid, FILTER_BILINEAR, WRAP_REPEAT, WRAP_REPEAT, 0.5, 0.25)
    np.testing.assert_allclose(got, (t(1, 0) + t(2, 0)) / 2, atol=1e-7)
    # halfway between rows 0 and 1 at column 3's centre
    got = sample(grid, FILTER_BILINEAR, WRAP_REPEAT, WRAP_REPEAT, 0.875, 0.5)
    np.testing.assert_allclose(got, (t(3, 0) + t(3, 1)) / 2, atol=1e-7)
    # centre of the four texels (1..2, 0..1)
    got = sample(grid, FILTER_BILINEAR, WRAP_REPEAT, WRAP_REPEAT, 0.5, 0.5)
    np.testing.assert_allclose(got, (t(1, 0) + t(2, 0) + t(1, 1) + t(2, 1)) / 4, atol=1e-7)
    # uneven weights: x = u W - 0.5 = 1.25, y = v H - 0.5 = 0.75 -> α = 0.25, β = 0.75
    got = sample(grid, FILTER_BILINEAR, WRAP_REPEAT, WRAP_REPEAT, 1.75 / 4, 1.25 / 2)
    want = (0.75 * 0.25 * t(1, 0) + 0.25 * 0.25 * t(2, 0)
            + 0.75 * 0.75 * t(1, 1) + 0.25 * 0.75 * t(2, 1))
    np.testing.assert_allclose(got, want, atol=1e-7)


# (u, neighbour pair, weight of the 2nd) per mode, W = 4, v at row 0's centre.
BILINEAR_BORDER = [
    # u = 0: x = -0.5 -> i0 = -1, i1 = 0, α = 0.5
    (0.0, {"repeat": (3, 0), "clamp": (0, 0), "mirror": (0, 0)}),
    # u = 1: x = 3.5 -> i0 = 3, i1 = 4
    (1.0, {"repeat": (3, 0), "clamp": (3, 3), "mirror": (3, 3)}),
    # u = 1.25: x = 4.5 -> i0 = 4, i1 = 5
    (1.25, {"repeat": (0, 1), "clamp": (3, 3), "mirror": (3, 2)}),
    # u = -0.25: x = -1.5 -> i0 = -2, i1 = -1
    (-0.25, {"repeat": (2, 3), "clamp": (0, 0), "mirror": (1, 0)}),
]


@pytest.mark.parametrize("u, pairs", BILINEAR_BORDER)
def test_bilinear_border_neighbours_follow_wrap(grid, u, pairs):
    for name, (i0, i1) in pairs.items():
        got = sample(grid, FILTER_BILINEAR, WRAPS[name], WRAP_CLAMP, u, 0.25)
        want = (texel(W4, H2, i0, 0) + texel(W4, H2, i1, 0)) / 2
        np.testing.assert_allclose(got, want, atol=1e-7, err_msg=name)


def test_bilinear_border_along_v(grid):
    # v = 0: y = -0.5 -> rows -1 and 0; H = 2 so repeat pairs row 1 with row 0.
    want_repeat = (texel(W4, H2, 1, 1) + texel(W4, H2, 1, 0)) / 2
    np.testing.assert_allclose(sample(grid, FILTER_BILINEAR, WRAP_CLAMP, WRAP_REPEAT, 0.375, 0.0),
                               want_repeat, atol=1e-7)
    for mode in (WRAP_CLAMP, WRAP_MIRROR):
        np.testing.assert_allclose(sample(grid, FILTER_BILINEAR, WRAP_CLAMP, mode, 0.375, 0.0),
                                   texel(W4, H2, 1, 0), atol=1e-7)


def test_non_finite_coordinates_stay_in_range(grid):
    for u in (math.inf, -math.inf, math.nan, 1e300, -1e300):
        for mode in WRAPS.values():
            for filt in (FILTER_NEAREST, FILTER_BILINEAR):
                got = sample(grid, filt, mode, mode, u, 0.25)
                assert got.shape == (4,) and np.isfinite(got).all()


# -------------------------------------------------------------------------- mipmaps

def box_average(level):
    """Reference 2x2 box filter, written with loops (both sides even)."""
    h, w = level.shape[:2]
    out = np.zeros((h // 2, w // 2, level.shape[2]))
    for j in range(h // 2):
        for i in range(w // 2):
            out[j, i] = (level[2 * j, 2 * i] + level[2 * j, 2 * i + 1]
                         + level[2 * j + 1, 2 * i] + level[2 * j + 1, 2 * i + 1]) / 4
    return out


def test_mip_level_one_is_the_box_average():
    rng = np.random.default_rng(1)
    img = rng.random((8, 8, 4))
    t = Texture(img)
    bottom_first = img[::-1].astype(np.float32).astype(np.float64)
    assert [lv.shape for lv in t.levels] == [(8, 8, 4), (4, 4, 4), (2, 2, 4), (1, 1, 4)]
    assert all(lv.dtype == np.float32 for lv in t.levels)
    np.testing.assert_array_equal(t.levels[0], bottom_first.astype(np.float32))
    np.testing.assert_allclose(t.levels[1], box_average(bottom_first), atol=1e-6)
    np.testing.assert_allclose(t.levels[2], box_average(box_average(bottom_first)), atol=1e-6)
    np.testing.assert_allclose(t.levels[3][0, 0], bottom_first.reshape(-1, 4).mean(axis=0), atol=1e-6)
    assert t.levels is t.levels   # built once, cached


@pytest.mark.parametrize("W, H, sizes", [
    (5, 3, [(5, 3), (2, 1), (1, 1)]),
    (16, 5, [(16, 5), (8, 2), (4, 1), (2, 1), (1, 1)]),
    (7, 1, [(7, 1), (3, 1), (1, 1)]),
    (1, 9, [(1, 9), (1, 4), (1, 2), (1, 1)]),
    (1, 1, [(1, 1)]),
    (6, 6, [(6, 6), (3, 3), (1, 1)]),
])
def test_mip_chain_sizes_floor_halved_down_to_1x1(W, H, sizes):
    t = Texture(np.zeros((H, W, 3)))
    assert [(lv.shape[1], lv.shape[0]) for lv in t.levels] == sizes
    assert t.n_levels == len(sizes)


def test_mip_odd_size_drops_the_unpartnered_column_and_row():
    rng = np.random.default_rng(2)
    img = rng.random((3, 5, 3))                         # 5 wide, 3 high, top row first
    b = img[::-1].astype(np.float32).astype(np.float64)  # row 0 = bottom
    t = Texture(img)
    l1, l2 = t.levels[1], t.levels[2]
    # level 1 is 2 x 1: texel i averages rows 0-1 (bottom two), columns 2i, 2i+1;
    # column 4 (right edge) and row 2 (the top row) have no partner and are dropped.
    for i in range(2):
        want = b[0:2, 2 * i:2 * i + 2].reshape(-1, 3).mean(axis=0)
        np.testing.assert_allclose(l1[0, i, :3], want, atol=1e-6)
    # level 2 (1 x 1) from a 2 x 1 level: the average of its two texels.
    np.testing.assert_allclose(l2[0, 0, :3], (l1[0, 0, :3].astype(float) + l1[0, 1, :3]) / 2, atol=1e-6)
    np.testing.assert_array_equal(l1[..., 3], 1.0)


# ----------------------------------------------------------------- level of detail

def test_level_of_detail():
    p16 = packed(Texture(np.zeros((16, 16, 3))), Texture(np.zeros((4, 16, 3))))
    table = p16[1]
    lod = lambda tex, *d: T.level_of_detail(table, tex, *d)
    assert lod(0, 1 / 16, 0.0, 0.0, 1 / 16) == 0.0        # one texel per pixel
    assert lod(0, 4 / 16, 0.0, 0.0, 4 / 16) == 2.0        # four texels per pixel
    assert lod(0, 0.0, 0.0, 0.0, 4 / 16) == 2.0           # only along y
    assert lod(0, 2 / 16, 0.0, 8 / 16, 0.0) == 3.0        # the larger of the two lengths
    assert lod(0, -4 / 16, 0.0, 0.0, 0.0) == 2.0          # sign does not matter
    assert math.isclose(lod(0, 1 / 16, 1 / 16, 0.0, 0.0), 0.5)   # |(1, 1)| = sqrt 2
    assert lod(1, 0.0, 1 / 4, 0.0, 0.0) == 0.0            # 16 x 4: v scales by H = 4
    assert lod(1, 0.0, 2 / 4, 1 / 16, 0.0) == 1.0
    assert lod(0, 0.0, 0.0, 0.0, 0.0) < -100              # no minification


# ------------------------------------------------------------------------ trilinear

def ref_bilinear_clamp(level, u, v):
    """Reference GL_LINEAR with clamp-to-edge on a bottom-first (h, w, 4) array."""
    h, w = level.shape[:2]
    x, y = u * w - 0.5, v * h - 0.5
    i0, j0 = math.floor(x), math.floor(y)
    a, b = x - i0, y - j0
    c = lambda i, j: level[min(max(j, 0), h - 1), min(max(i, 0), w - 1)].astype(np.float64)
    return ((1 - a) * (1 - b) * c(i0, j0) + a * (1 - b) * c(i0 + 1, j0)
            + (1 - a) * b * c(i0, j0 + 1) + a * b * c(i0 + 1, j0 + 1))


def test_trilinear_blends_levels_by_fraction_of_lambda():
    rng = np.random.default_rng(3)
    img = rng.random((4, 4, 3))
    b = np.ones((4, 4, 4))
    b[..., :3] = img[::-1].astype(np.float32)
    L = [b, box_average(b), box_average(box_average(b))]            # 4x4, 2x2, 1x1 by hand
    p = packed(Texture(img))
    u, v = 0.375, 0.625
    s = [ref_bilinear_clamp(lv, u, v) for lv in L]
    assert not np.allclose(s[0], s[1]) and not np.allclose(s[1], s[2])

    def tri(lam):
        d = 2.0 ** lam / 4                                        # ρ = 2^λ along x
        return sample(p, FILTER_TRILINEAR, WRAP_CLAMP, WRAP_CLAMP, u, v, (d, 0.0, 0.0, 0.0))

    np.testing.assert_allclose(tri(-1.0), s[0], atol=1e-6)       # magnification: level 0
    np.testing.assert_allclose(tri(0.0), s[0], atol=1e-6)
    np.testing.assert_allclose(tri(0.25), 0.75 * s[0] + 0.25 * s[1], atol=1e-6)
    np.testing.assert_allclose(tri(1.0), s[1], atol=1e-6)
    np.testing.assert_allclose(tri(1.5), 0.5 * s[1] + 0.5 * s[2], atol=1e-6)
    np.testing.assert_allclose(tri(2.0), s[2], atol=1e-6)       # last level
    np.testing.assert_allclose(tri(7.0), s[2], atol=1e-6)       # beyond it: clamped
    zero = sample(p, FILTER_TRILINEAR, WRAP_CLAMP, WRAP_CLAMP, u, v)
    np.testing.assert_allclose(zero, s[0], atol=1e-6)           # ρ = 0
    # nearest and bilinear ignore the derivatives and read level 0
    np.testing.assert_allclose(sample(p, FILTER_BILINEAR, WRAP_CLAMP, WRAP_CLAMP, u, v, (1.0, 0, 0, 1.0)),
                               s[0], atol=1e-6)


# ------------------------------------------------------------------- Texture input

def test_texture_from_arrays():
    grey = np.array([[0, 255], [51, 102]], np.uint8)              # top row 0, 255
    t = Texture(grey, name="g")
    assert (t.width, t.height, t.name, t.path, t.source, t.has_alpha) == (2, 2, "g", None, None, False)
    np.testing.assert_allclose(t.levels[0][1, 1], [1, 1, 1, 1])   # top-right texel, j = 1
    np.testing.assert_allclose(t.levels[0][0, 0], [0.2, 0.2, 0.2, 1], atol=1e-7)
    rgba = np.ones((2, 3, 4))
    assert Texture(rgba).has_alpha is False
    rgba[0, 0, 3] = 0.5
    assert Texture(rgba).has_alpha is True


@pytest.mark.parametrize("array, words", [
    (np.zeros((2, 2, 2)), "shape"),
    (np.zeros((2, 2, 3, 1)), "shape"),
    (np.zeros((0, 3, 3)), "empty"),
    (np.zeros((2, 2, 3), np.int32), "dtype"),
    (np.full((2, 2, 3), 1.5), "[0, 1]"),
    (np.full((2, 2, 3), np.nan), "finite"),
    (np.zeros((16385, 1)), "16384"),
])
def test_texture_rejects_bad_arrays(array, words):
    with pytest.raises(LuxelError) as info:
        Texture(array)
    assert words in str(info.value) and "\n" not in str(info.value)


def test_checker():
    t = Texture.checker(squares=4, colors=((1, 0, 0), (0, 0, 1)), texels_per_square=2)
    assert (t.width, t.height, t.has_alpha) == (8, 8, False)
    lv = t.levels[0]
    red, blue = [1, 0, 0, 1], [0, 0, 1, 1]
    np.testing.assert_array_equal(lv[0, 0], red)      # texel (0, 0), bottom-left
    np.testing.assert_array_equal(lv[1, 1], red)
    np.testing.assert_array_equal(lv[0, 2], blue)     # (2, 0): next square to the right
    np.testing.assert_array_equal(lv[2, 0], blue)     # (0, 2): next square up
    np.testing.assert_array_equal(lv[2, 2], red)
    np.testing.assert_array_equal(lv[7, 7], red)      # squares even: top-right same as bottom-left
    assert t.source == {"checker": {"squares": 4, "colors": [[1, 0, 0], [0, 0, 1]], "texels_per_square": 2}}
    for bad in ({"squares": 0}, {"texels_per_square": 2.5}, {"colors": ((1, 1, 1),)},
                {"colors": ((2, 0, 0), (0, 0, 0))}, {"squares": 4096, "texels_per_square": 8}):
        with pytest.raises(LuxelError):
            Texture.checker(**bad)


# ------------------------------------------------------------------------- loading

def test_load_png_rgb(tmp_path):
    img = np.zeros((2, 3, 3), np.uint8)
    img[0] = [[255, 0, 0], [0, 255, 0], [0, 0, 255]]   # top row
    img[1] = [[10, 20, 30], [40, 50, 60], [70, 80, 90]]
    path = tmp_path / "wall.png"
    Image.fromarray(img).save(path)
    t = Texture.load(path)
    assert (t.width, t.height, t.name, t.has_alpha) == (3, 2, "wall", False)
    assert t.path == str(path) and t.source == {"file": str(path)}
    np.testing.assert_allclose(t.levels[0][..., :3], img[::-1] / 255, atol=1e-7)
    np.testing.assert_array_equal(t.levels[0][..., 3], 1.0)


def test_load_jpeg(tmp_path):
    img = np.zeros((16, 16, 3), np.uint8)
    img[:8] = (230, 30, 30)      # top half red
    img[8:] = (30, 30, 230)      # bottom half blue
    path = tmp_path / "photo.jpg"
    Image.fromarray(img).save(path, quality=95)
    t = Texture.load(path)
    assert (t.width, t.height, t.name) == (16, 16, "photo")
    p = packed(t)
    np.testing.assert_allclose(sample(p, FILTER_NEAREST, WRAP_CLAMP, WRAP_CLAMP, 0.5, 0.1)[:3],
                               np.array([30, 30, 230]) / 255, atol=0.04)
    np.testing.assert_allclose(sample(p, FILTER_NEAREST, WRAP_CLAMP, WRAP_CLAMP, 0.5, 0.9)[:3],
                               np.array([230, 30, 30]) / 255, atol=0.04)


def test_load_palette_png(tmp_path):
    pal = Image.new("P", (2, 2))
    pal.putpalette([255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 0] + [0] * (256 * 3 - 12))
    pal.putdata([0, 1, 2, 3])                  # top row: 0 1, bottom row: 2 3
    path = tmp_path / "pal.png"
    pal.save(path)
    t = Texture.load(path)
    assert t.has_alpha is False
    lv = t.levels[0]
    np.testing.assert_array_equal(lv[1, 0], [1, 0, 0, 1])   # top-left
    np.testing.assert_array_equal(lv[1, 1], [0, 1, 0, 1])
    np.testing.assert_array_equal(lv[0, 0], [0, 0, 1, 1])   # bottom-left
    np.testing.assert_array_equal(lv[0, 1], [1, 1, 0, 1])
    # palette index 1 transparent -> alpha 0 there
    path2 = tmp_path / "pal_t.png"
    pal.save(path2, transparency=1)
    t2 = Texture.load(path2)
    assert t2.has_alpha is True
    np.testing.assert_array_equal(t2.levels[0][..., 3], [[1, 1], [1, 0]])


def test_load_greyscale_pngs(tmp_path):
    grey = np.array([[0, 128], [255, 64]], np.uint8)
    path = tmp_path / "grey.png"
    Image.fromarray(grey, mode="L").save(path)
    t = Texture.load(path)
    assert t.has_alpha is False
    np.testing.assert_allclose(t.levels[0][..., :3], np.repeat(grey[::-1, :, None], 3, 2) / 255, atol=1e-7)
    deep = np.array([[0, 65535], [32768, 1000]], np.uint16)
    path16 = tmp_path / "grey16.png"
    Image.fromarray(deep).save(path16)
    t16 = Texture.load(path16)
    np.testing.assert_allclose(t16.levels[0][..., 0], deep[::-1] / 65535, atol=1e-6)
    la = Image.fromarray(np.dstack([grey, np.full((2, 2), 255, np.uint8)]), mode="LA")
    path_la = tmp_path / "la.png"
    la.save(path_la)
    np.testing.assert_allclose(Texture.load(path_la).levels[0][..., 1], grey[::-1] / 255, atol=1e-7)


def test_load_rgba_png_sets_has_alpha(tmp_path):
    img = np.full((2, 2, 4), 255, np.uint8)
    path = tmp_path / "opaque.png"
    Image.fromarray(img, mode="RGBA").save(path)
    assert Texture.load(path).has_alpha is False
    img[0, 1, 3] = 128
    path = tmp_path / "cutout.png"
    Image.fromarray(img, mode="RGBA").save(path)
    t = Texture.load(path)
    assert t.has_alpha is True
    assert t.levels[0][1, 1, 3] == np.float32(128 / 255)     # top-right texel


def test_load_errors_are_one_line_and_name_the_path(tmp_path):
    missing = tmp_path / "nope.png"
    with pytest.raises(LuxelError, match="no such file") as info:
        Texture.load(missing)
    assert str(missing) in str(info.value) and "\n" not in str(info.value)

    garbage = tmp_path / "garbage.png"
    garbage.write_bytes(b"this is not an image\n" * 10)
    with pytest.raises(LuxelError, match="not an image Pillow can read") as info:
        Texture.load(garbage)
    assert str(garbage) in str(info.value) and "\n" not in str(info.value)

    buf = io.BytesIO()
    Image.fromarray(np.zeros((64, 64, 3), np.uint8) + 7).save(buf, format="PNG")
    truncated = tmp_path / "truncated.png"
    truncated.write_bytes(buf.getvalue()[: len(buf.getvalue()) // 2])
    with pytest.raises(LuxelError, match="not an image Pillow can read") as info:
        Texture.load(truncated)
    assert str(truncated) in str(info.value) and "\n" not in str(info.value)

    with pytest.raises(LuxelError) as info:
        Texture.load(tmp_path)
    assert str(tmp_path) in str(info.value)


# -------------------------------------------------------------------------- packing

def test_pack_textures_layout():
    a = Texture(grid_image(4, 2))
    b = Texture(np.full((1, 1, 3), 0.5))
    texels, table, n_levels = pack_textures([a, b])
    assert texels.dtype == np.float32 and texels.shape == (8 + 2 + 1 + 1, 4)
    assert table.dtype == np.int64 and table.shape == (2, MAX_LEVELS, 3)
    assert n_levels.dtype == np.int64 and list(n_levels) == [3, 1]
    assert table[0, :3].tolist() == [[0, 4, 2], [8, 2, 1], [10, 1, 1]]
    assert table[1, 0].tolist() == [11, 1, 1]
    for t, tex in enumerate((a, b)):
        for l, level in enumerate(tex.levels):
            off, w, h = table[t, l]
            np.testing.assert_array_equal(texels[off:off + w * h].reshape(h, w, 4), level)
    # texel (i, j) of level 0 of a sits at offset j W + i
    np.testing.assert_allclose(texels[1 * 4 + 3], texel(4, 2, 3, 1), atol=1e-7)
    # rows past the last level stay valid (they repeat the last one)
    assert (table[0, 3:] == table[0, 2]).all() and (table[1, 1:] == table[1, 0]).all()


def test_pack_no_textures():
    texels, table, n_levels = pack_textures([])
    assert texels.shape == (1, 4) and texels.dtype == np.float32
    assert table.shape == (1, MAX_LEVELS, 3) and table.dtype == np.int64
    assert n_levels.shape == (1,) and n_levels.dtype == np.int64
    with pytest.raises(LuxelError, match=r"textures\[0\]"):
        pack_textures(["wall.png"])


# ------------------------------------------------------------- JIT vs plain Python

SAMPLES_SCRIPT = textwrap.dedent("""
    import sys
    import numpy as np
    from luxel.shading import textures as T

    def run(out):
        rng = np.random.default_rng(7)
        texs = [T.Texture(rng.random((5, 7, 4))), T.Texture(rng.random((8, 8, 3))),
                T.Texture.checker(4, texels_per_square=2)]
        texels, table, n_levels = T.pack_textures(texs)
        rows = []
        us = np.linspace(-1.3, 2.2, 23)
        vs = np.linspace(-0.7, 1.9, 17)
        ds = [(0.0, 0.0, 0.0, 0.0), (0.02, 0.01, -0.03, 0.05), (0.3, 0.0, 0.0, 0.2), (2.0, 1.0, 0.0, 3.0)]
        for tex in range(3):
            for filt in range(3):
                for ws in range(3):
                    for wt in range(3):
                        for u in us:
                            for v in vs[::3]:
                                for d in ds:
                                    rows.append(T.sample(texels, table, n_levels, tex, filt, ws, wt,
                                                         float(u), float(v), *d))
        for d in ds:
            rows.append((T.level_of_detail(table, 1, *d), 0.0, 0.0, 0.0))
        rows.append(tuple(float(T.wrap(i, 5, m)) for i, m in ((-11, 0), (-11, 1), (-11, 2), (13, 2))))
        np.save(out, np.array(rows, dtype=np.float64))

    if __name__ == "__main__":
        run(sys.argv[1])
""")


def test_plain_python_matches_jit(tmp_path):
    a, b = with_and_without_jit(SAMPLES_SCRIPT, tmp_path, "samples", timeout=300)
    if os.environ.get("NUMBA_DISABLE_JIT", "0") == "0":
        assert hasattr(T.sample, "py_func")          # this process really runs the compiled kernels
    assert a.shape == b.shape and a.shape[0] > 3000
    np.testing.assert_allclose(a, b, atol=1e-12, rtol=0)


def test_sample_callable_from_a_jitted_kernel(grid):
    from numba import njit

    @njit
    def shade(texels, table, n_levels, us):
        acc = 0.0
        for k in range(us.shape[0]):
            r, g, b, a = T.sample(texels, table, n_levels, 0, k % 3, k % 3, 0, us[k], 0.3,
                                  0.01, 0.0, 0.0, 0.01)
            acc += r + g + b + a
        return acc

    texels, table, n_levels = grid
    us = np.linspace(-1, 2, 30)
    want = sum(sum(T.sample(texels, table, n_levels, 0, k % 3, k % 3, 0, float(us[k]), 0.3,
                            0.01, 0.0, 0.0, 0.01)) for k in range(30))
    assert math.isclose(shade(texels, table, n_levels, us), want, rel_tol=1e-12)
