"""Textures and OpenGL 2.1 texture sampling, SPEC §5.

A `Texture` holds an image and its mipmap chain; `pack_textures` lays any number of
textures out as two flat arrays that the Numba kernels index; `sample` is the one
function the renderers call per fragment or per ray hit.

Coordinates (SPEC §5): (u, v) in [0, 1]², v = 0 at the image's BOTTOM row. Texel
(i, j) of a W x H level, i from the left and j from the bottom, has its centre at
((i + 0.5)/W, (j + 0.5)/H). Every level is stored with row 0 at the bottom, so texel
(i, j) is row j, column i.

Filters follow the GL 2.1 specification (§3.8.8–3.8.9):
- nearest: texel (floor(u W), floor(v H));
- bilinear: the four texels (i0, j0), (i0 + 1, j0), (i0, j0 + 1), (i0 + 1, j0 + 1) with
  i0 = floor(u W − 0.5), j0 = floor(v H − 0.5), weighted by α = frac(u W − 0.5),
  β = frac(v H − 0.5);
- trilinear (GL_LINEAR_MIPMAP_LINEAR): λ = log2 ρ; λ <= 0 is magnification (bilinear on
  level 0), otherwise bilinear on levels floor(λ) and floor(λ) + 1 (both clamped to the
  last level), blended by frac(λ).

Wrap modes act on integer texel indices, after the filter has chosen them, as the GL
4.x specification tabulates them ("texel location wrap mode application"); for
in-range-of-use coordinates they agree with GL 2.1's coordinate-space wording:
- repeat: i mod size (a true modulo, so −1 -> size − 1);
- clamp (GL_CLAMP_TO_EDGE): clamp(i, 0, size − 1);
- mirror (GL_MIRRORED_REPEAT): (size − 1) − mirror((i mod 2 size) − size) with
  mirror(a) = a if a >= 0 else −(1 + a); so ..., 1, 0 | 0, 1, ..., size−1 | size−1, ...

Mipmaps (SPEC §5): level k+1 has sizes max(1, floor(size / 2)) and is the box average
of level k. For an odd size the last column (the right edge) or last row (the top edge,
rows being bottom-first) that has no partner is dropped, as Mesa's software mipmap
generator does (main/mipmap.c, do_row); when one side is already 1, the average is over
the 2 texels along the other side only (a 2x1 or 1x2 box). The chain always ends at 1x1.

Packed layout (`pack_textures`): ``texels`` float32 (N, 4) RGBA; ``table`` int64
(n_textures, MAX_LEVELS, 3) with rows (offset, width, height) per level; ``n_levels``
int64 (n_textures,). Level l of texture t is ``texels[offset : offset + w*h]`` reshaped
(h, w) row-major, row 0 at the bottom. Rows past a texture's last level repeat its
last level, so a stray level index still reads valid memory.

Every sampling function below is allocation-free (tuples only) and runs both compiled
and as plain Python with ``NUMBA_DISABLE_JIT=1``. They return float (r, g, b, a).
"""

import math
import os
from pathlib import Path

import numpy as np
from numba import njit

from ..errors import LuxelError
from ..scene.fields import Field, table

# Wrap modes (per texture axis s = u, t = v).
WRAP_REPEAT = 0
WRAP_CLAMP = 1
WRAP_MIRROR = 2
WRAP_MODES = {"repeat": WRAP_REPEAT, "clamp": WRAP_CLAMP, "mirror": WRAP_MIRROR}

# Filters.
FILTER_NEAREST = 0
FILTER_BILINEAR = 1
FILTER_TRILINEAR = 2
FILTERS = {"nearest": FILTER_NEAREST, "bilinear": FILTER_BILINEAR, "trilinear": FILTER_TRILINEAR}

MAX_SIZE = 16384    # texels per side, GL_MAX_TEXTURE_SIZE of current GPUs
MAX_LEVELS = 16     # floor(log2(16384)) + 1 = 15 levels at most; one spare

# Texel coordinates are clamped to ±2^31 before the floor, so an infinite or huge
# (u, v) still gives a valid integer index (the result is meaningless but in range);
# NaN is read as texel 0.
_COORD_LIMIT = 2147483648.0


# ----------------------------------------------------------------------------------
# Sampling kernels
# ----------------------------------------------------------------------------------

@njit(cache=True)
def _clamp_coord(x):
    """A texel-space coordinate made safe to floor: NaN -> 0, clamped to ±2^31."""
    if not (x == x):
        return 0.0
    if x > _COORD_LIMIT:
        return _COORD_LIMIT
    if x < -_COORD_LIMIT:
        return -_COORD_LIMIT
    return x


@njit(cache=True)
def wrap(i, size, mode):
    """The wrapped texel index of integer index ``i`` on an axis of ``size`` texels (SPEC §5).

    mode WRAP_REPEAT: i mod size (GL_REPEAT); WRAP_CLAMP: clamp(i, 0, size − 1)
    (GL_CLAMP_TO_EDGE); WRAP_MIRROR: (size − 1) − mirror((i mod 2 size) − size),
    mirror(a) = a if a >= 0 else −(1 + a) (GL_MIRRORED_REPEAT). Unknown modes clamp.
    """
    # (A power-of-two size, as mip levels mostly are, wraps with a mask: an integer
    # division costs tens of cycles, and a trilinear sample needs four.)
    if mode == WRAP_REPEAT:
        if size & (size - 1) == 0:
            return i & (size - 1)
        r = i % size
        if r < 0:
            r += size
        return r
    if mode == WRAP_MIRROR:
        n = 2 * size
        if n & (n - 1) == 0:
            r = i & (n - 1)
        else:
            r = i % n
            if r < 0:
                r += n
        a = r - size
        if a < 0:
            a = -(1 + a)
        return size - 1 - a
    if i < 0:
        return 0
    if i >= size:
        return size - 1
    return i


@njit(cache=True)
def wrap_pair(i, size, mode):
    """(wrap(i), wrap(i + 1)): the two columns (or rows) of a bilinear footprint, with one
    integer division for GL_REPEAT, not two (a bilinear sample made eight, a trilinear
    sixteen, and they were most of its time)."""
    r = wrap(i, size, mode)
    if mode == WRAP_REPEAT:
        return r, r + 1 if r + 1 < size else 0
    return r, wrap(i + 1, size, mode)


@njit(cache=True, inline="always")
def _texel(texels, k):
    """Row k of the packed texels as (r, g, b, a) floats."""
    return (float(texels[k, 0]), float(texels[k, 1]), float(texels[k, 2]), float(texels[k, 3]))


@njit(cache=True, inline="always")
def _level(table, tex, level):
    """(offset, width, height) of level ``level`` of texture ``tex`` in the packed texels."""
    return table[tex, level, 0], table[tex, level, 1], table[tex, level, 2]


@njit(cache=True)
def sample_nearest(texels, offset, w, h, u, v, wrap_s, wrap_t):
    """GL_NEAREST on one level (texels[offset:], w x h): texel (floor(u W), floor(v H)),
    each index wrapped (`wrap`, per axis; SPEC §5)."""
    i = int(math.floor(_clamp_coord(u * w)))
    j = int(math.floor(_clamp_coord(v * h)))
    return _texel(texels, offset + wrap(j, h, wrap_t) * w + wrap(i, w, wrap_s))


@njit(cache=True)
def sample_bilinear(texels, offset, w, h, u, v, wrap_s, wrap_t):
    """GL_LINEAR on one level (texels[offset:], w x h): the 4 texels around
    (u W − 0.5, v H − 0.5) (SPEC §5).

    With x = u W − 0.5, y = v H − 0.5, i0 = floor(x), j0 = floor(y), α = x − i0,
    β = y − j0: (1−α)(1−β) τ(i0, j0) + α(1−β) τ(i0+1, j0) + (1−α)β τ(i0, j0+1)
    + αβ τ(i0+1, j0+1), each index wrapped on its own (GL 2.1 eq. 3.25).
    """
    x = _clamp_coord(u * w - 0.5)
    y = _clamp_coord(v * h - 0.5)
    fx = math.floor(x)
    fy = math.floor(y)
    a = x - fx
    b = y - fy
    i0, i1 = wrap_pair(int(fx), w, wrap_s)
    j0, j1 = wrap_pair(int(fy), h, wrap_t)
    r00, g00, b00, a00 = _texel(texels, offset + j0 * w + i0)
    r10, g10, b10, a10 = _texel(texels, offset + j0 * w + i1)
    r01, g01, b01, a01 = _texel(texels, offset + j1 * w + i0)
    r11, g11, b11, a11 = _texel(texels, offset + j1 * w + i1)
    w00 = (1.0 - a) * (1.0 - b)
    w10 = a * (1.0 - b)
    w01 = (1.0 - a) * b
    w11 = a * b
    return (w00 * r00 + w10 * r10 + w01 * r01 + w11 * r11,
            w00 * g00 + w10 * g10 + w01 * g01 + w11 * g11,
            w00 * b00 + w10 * b10 + w01 * b01 + w11 * b11,
            w00 * a00 + w10 * a10 + w01 * a01 + w11 * a11)


@njit(cache=True)
def level_of_detail(table, tex, dudx, dvdx, dudy, dvdy):
    """λ = log2 ρ, ρ = max(|(∂u/∂x W, ∂v/∂x H)|, |(∂u/∂y W, ∂v/∂y H)|) (SPEC §5, GL 2.1 eq. 3.21).

    W, H are level 0's sizes; the derivatives are of (u, v) per pixel. Returns −inf when
    ρ is 0 (or NaN): no minification at all.
    """
    w = float(table[tex, 0, 1])
    h = float(table[tex, 0, 2])
    ax = dudx * w
    ay = dvdx * h
    bx = dudy * w
    by = dvdy * h
    rho = max(math.sqrt(ax * ax + ay * ay), math.sqrt(bx * bx + by * by))
    if not (rho > 0.0):
        return -math.inf
    return math.log2(rho)


@njit(cache=True)
def sample(texels, table, n_levels, tex, filt, wrap_s, wrap_t, u, v, dudx, dvdx, dudy, dvdy):
    """Texture ``tex`` at (u, v) with filter ``filt`` and wrap modes ``wrap_s``, ``wrap_t``.

    The one entry point of the renderers (SPEC §5). FILTER_NEAREST and FILTER_BILINEAR
    read level 0 and ignore the derivatives. FILTER_TRILINEAR (GL_LINEAR_MIPMAP_LINEAR):
    λ = level_of_detail(...); λ <= 0 -> bilinear on level 0 (magnification); else
    bilinear on levels d1 = floor(λ) and d2 = d1 + 1, both clamped to the last level,
    mixed as (1 − frac λ) τ1 + frac λ τ2.
    texels: float32 (N, 4); table: int64 (n, MAX_LEVELS, 3); n_levels: int64 (n,).
    Returns (r, g, b, a).
    """
    # A level goes to the filters as its (offset, width, height), not as the table: Numba
    # passes each array to a call as 7-11 machine words, and handing the table down two
    # more calls per fragment made a nearest-filtered frame markedly slower
    # (docs/performance.md).
    if filt == FILTER_NEAREST:
        return sample_nearest(texels, *_level(table, tex, 0), u, v, wrap_s, wrap_t)
    if filt != FILTER_TRILINEAR:
        return sample_bilinear(texels, *_level(table, tex, 0), u, v, wrap_s, wrap_t)
    lam = level_of_detail(table, tex, dudx, dvdx, dudy, dvdy)
    if not (lam > 0.0):
        return sample_bilinear(texels, *_level(table, tex, 0), u, v, wrap_s, wrap_t)
    last = n_levels[tex] - 1
    if lam >= last:
        return sample_bilinear(texels, *_level(table, tex, last), u, v, wrap_s, wrap_t)
    fl = math.floor(lam)
    f = lam - fl
    d1 = int(fl)
    d2 = d1 + 1
    if d2 > last:
        d2 = last
    r1, g1, b1, a1 = sample_bilinear(texels, *_level(table, tex, d1), u, v, wrap_s, wrap_t)
    r2, g2, b2, a2 = sample_bilinear(texels, *_level(table, tex, d2), u, v, wrap_s, wrap_t)
    return (r1 + f * (r2 - r1), g1 + f * (g2 - g1), b1 + f * (b2 - b1), a1 + f * (a2 - a1))


# ----------------------------------------------------------------------------------
# Texture objects
# ----------------------------------------------------------------------------------

def _downsample(level):
    """Level k+1 from level k (float32 (h, w, 4), row 0 at the bottom); see the module notes.

    Sizes max(1, floor(size / 2)); an odd last column / row without a partner is dropped
    (Mesa's do_row); a side of 1 stays 1 and is not averaged.
    """
    a = level.astype(np.float64)
    h, w = a.shape[:2]
    if w > 1:
        n = 2 * (w // 2)
        a = 0.5 * (a[:, 0:n:2] + a[:, 1:n:2])
    if h > 1:
        n = 2 * (h // 2)
        a = 0.5 * (a[0:n:2] + a[1:n:2])
    return np.ascontiguousarray(a, dtype=np.float32)


def _rgba_from_array(array, who):
    """(H, W[, 1|3|4]) uint8 or float [0, 1], row 0 at the top -> float32 (H, W, 4), row 0 at the bottom."""
    try:
        a = np.asarray(array)
    except Exception as exc:  # ragged lists and the like
        raise LuxelError(f"{who}: cannot read the image as an array ({exc})".replace("\n", " ")) from None
    if a.ndim == 3 and a.shape[2] in (1, 3, 4):
        channels = a.shape[2]
    elif a.ndim == 2:
        channels = 1
        a = a[:, :, None]
    else:
        raise LuxelError(f"{who}: image must have shape (H, W), (H, W, 3) or (H, W, 4), got {a.shape}")
    h, w = a.shape[:2]
    if h == 0 or w == 0:
        raise LuxelError(f"{who}: image is empty, shape {a.shape}")
    if h > MAX_SIZE or w > MAX_SIZE:
        raise LuxelError(f"{who}: image is {w} x {h} texels, more than {MAX_SIZE} per side")
    if a.dtype == np.uint8:
        f = a.astype(np.float32) / np.float32(255.0)
    elif np.issubdtype(a.dtype, np.floating):
        f = a.astype(np.float32)
        if not np.isfinite(f).all():
            raise LuxelError(f"{who}: image has non-finite values (NaN or inf)")
        lo, hi = float(f.min()), float(f.max())
        if lo < 0.0 or hi > 1.0:
            raise LuxelError(f"{who}: float image values must lie in [0, 1], got [{lo:g}, {hi:g}]")
    else:
        raise LuxelError(f"{who}: image dtype must be uint8 (0..255) or float (0..1), got {a.dtype}")
    rgba = np.ones((h, w, 4), dtype=np.float32)
    if channels == 1:
        rgba[:, :, :3] = f
    else:
        rgba[:, :, :channels] = f
    return np.ascontiguousarray(rgba[::-1]), channels


def _pillow_to_array(img):
    """A Pillow image as an array Texture accepts, converting every mode sensibly."""
    mode = img.mode
    if mode in ("RGB", "RGBA", "L"):
        pass
    elif mode == "1":
        img = img.convert("L")
    elif mode == "P":
        has_transparency = "transparency" in img.info or getattr(img.palette, "mode", "") == "RGBA"
        img = img.convert("RGBA" if has_transparency else "RGB")
    elif mode in ("LA", "La", "PA", "RGBa", "RGBX"):
        img = img.convert("RGBA") if mode != "RGBX" else img.convert("RGB")
    elif mode.startswith("I") or mode == "F":
        # 16-bit ("I;16", "I;16B", ...) or 32-bit integer greyscale; float greyscale.
        a = np.asarray(img, dtype=np.float64)
        if mode != "F":
            a = a / 65535.0
        return np.clip(a, 0.0, 1.0)
    else:  # CMYK, YCbCr, LAB, HSV, ...
        img = img.convert("RGB")
    return np.asarray(img, dtype=np.uint8)


class Texture:
    """An image to map onto surfaces (SPEC §5), with its mipmap chain.

    array: (H, W), (H, W, 3) or (H, W, 4) (also (H, W, 1)), uint8 (divided by 255) or
    float in [0, 1]; row 0 of the array is the TOP row of the image, as Pillow and NumPy
    images are. Greyscale is replicated to RGB; a missing alpha is 1.

    Attributes: width, height, has_alpha (4 channels and some alpha < 1), name, path
    (the file it was loaded from, or None), source (how a scene file recreates it),
    levels (the mipmap chain, built on first access).
    """

    def __init__(self, array, name=None):
        who = "Texture" if name is None else f"Texture {name!r}"
        rgba, channels = _rgba_from_array(array, who)
        self._level0 = rgba
        self._levels = None
        self.height, self.width = rgba.shape[:2]
        self.has_alpha = bool(channels == 4 and (rgba[:, :, 3] < 1.0).any())
        self.name = name
        self.path = None
        self.source = None

    @classmethod
    def load(cls, path):
        """Read an image file with Pillow (PNG, JPEG, anything it reads); name = the file stem."""
        from PIL import Image

        if not isinstance(path, (str, os.PathLike)) or not str(path):
            raise LuxelError(f"Texture.load: path must be a file name, got {path!r}")
        p = Path(path)
        if not p.exists():
            raise LuxelError(f"{path}: no such file")
        if p.is_dir():
            raise LuxelError(f"{path}: is a folder, not an image file")
        if not p.is_file():            # a FIFO or a device: opening it could wait forever
            raise LuxelError(f"{path}: not a regular file")
        try:
            with Image.open(p) as img:
                w, h = img.size
                if w > MAX_SIZE or h > MAX_SIZE:
                    raise LuxelError(f"{path}: image is {w} x {h} texels, more than {MAX_SIZE} per side")
                img.load()
                array = _pillow_to_array(img)
        except LuxelError:
            raise
        except Exception as exc:  # UnidentifiedImageError, truncated files, decoder errors
            reason = " ".join(str(exc).split()) or type(exc).__name__
            raise LuxelError(f"{path}: not an image Pillow can read ({reason})") from None
        try:
            tex = cls(array, name=p.stem)
        except LuxelError as exc:
            raise LuxelError(f"{path}: {exc}") from None
        tex.path = str(path)
        tex.source = {"file": str(path)}
        return tex

    @classmethod
    def checker(cls, squares=8, colors=((1, 1, 1), (0, 0, 0)), texels_per_square=8):
        """A squares x squares checkerboard, each square texels_per_square texels wide.

        Texel (0, 0) (bottom-left) has colors[0]; squares alternate colors[0], colors[1].
        colors: two RGB (or two RGBA) tuples in [0, 1].
        """
        for key, value in (("squares", squares), ("texels_per_square", texels_per_square)):
            f = CHECKER_FIELDS[key]
            if (isinstance(value, bool) or not isinstance(value, (int, np.integer))
                    or not f.admits(value)):
                raise LuxelError(f"Texture.checker: {key} must be a whole number "
                                 f"{f.range_text()}, got {value!r}")
        size = int(squares) * int(texels_per_square)
        if size > MAX_SIZE:
            raise LuxelError(f"Texture.checker: {squares} squares x {texels_per_square} texels = {size} "
                             f"texels per side, more than {MAX_SIZE}")
        try:
            c = np.asarray(colors, dtype=np.float64)
        except Exception:
            c = None
        if c is None or c.ndim != 2 or c.shape[0] != 2 or c.shape[1] not in (3, 4):
            raise LuxelError(f"Texture.checker: colors must be two RGB or two RGBA tuples, got {colors!r}")
        if not np.isfinite(c).all() or c.min() < 0.0 or c.max() > 1.0:
            raise LuxelError(f"Texture.checker: colors must lie in [0, 1], got {colors!r}")
        idx = np.arange(size) // int(texels_per_square)
        parity = (idx[:, None] + idx[None, :]) % 2        # [j, i], j from the bottom
        image = c[parity][::-1]                            # row 0 at the top, as Texture takes it
        tex = cls(image, name="checker")
        tex.source = {"checker": {"squares": int(squares),
                                  "colors": [[float(x) for x in col] for col in c],
                                  "texels_per_square": int(texels_per_square)}}
        return tex

    @property
    def levels(self):
        """The mipmap chain: float32 (h, w, 4) RGBA arrays, level 0 first, row 0 at the bottom."""
        if self._levels is None:
            levels = [self._level0]
            while levels[-1].shape[0] > 1 or levels[-1].shape[1] > 1:
                levels.append(_downsample(levels[-1]))
            for level in levels:
                level.setflags(write=False)
            self._levels = levels
        return self._levels

    @property
    def n_levels(self):
        """floor(log2(max(W, H))) + 1, the length of `levels`."""
        return max(self.width, self.height).bit_length()

    def __repr__(self):
        label = "" if self.name is None else f"{self.name!r}, "
        return f"Texture({label}{self.width}x{self.height}{', alpha' if self.has_alpha else ''})"


#: `Texture.checker`'s parameters (`luxel.scene.fields`): the keys of a scene file's
#: ``checker:``, which Texture.checker and the file's schema check and
#: docs/scene-format.md lists (the size's limit, squares x texels_per_square <= MAX_SIZE,
#: spans two fields and is the constructor's).
CHECKER_FIELDS = table(
    Texture.checker,
    Field("squares", "count", "squares along each side", bounds={"ge": 1}),
    Field("colors", "colours2", "the two colours; the bottom-left square has the first"),
    Field("texels_per_square", "count", "each square's width in texels", bounds={"ge": 1}))


def pack_textures(textures):
    """Pack textures for the kernels -> (texels float32 (N, 4), table int64 (n, MAX_LEVELS, 3), n_levels int64 (n,)).

    table[t, l] = (offset, width, height) of level l of texture t: its texels are
    texels[offset : offset + width*height], reshaped (height, width) row-major, row 0 at
    the bottom. Rows l >= n_levels[t] repeat the last level. With no textures:
    (zeros((1, 4)), zeros((1, MAX_LEVELS, 3)), zeros(1)), so Numba always gets non-empty
    arrays of the right types.
    """
    textures = list(textures)
    if not textures:
        return (np.zeros((1, 4), np.float32), np.zeros((1, MAX_LEVELS, 3), np.int64),
                np.zeros(1, np.int64))
    table = np.zeros((len(textures), MAX_LEVELS, 3), np.int64)
    n_levels = np.zeros(len(textures), np.int64)
    chunks = []
    offset = 0
    for t, tex in enumerate(textures):
        if not isinstance(tex, Texture):
            raise LuxelError(f"pack_textures: textures[{t}] must be a luxel Texture, got {type(tex).__name__}")
        levels = tex.levels
        if len(levels) > MAX_LEVELS:  # cannot happen below MAX_SIZE; kept as a guard
            raise LuxelError(f"pack_textures: textures[{t}] has {len(levels)} levels, more than {MAX_LEVELS}")
        for l, level in enumerate(levels):
            h, w = level.shape[:2]
            table[t, l] = (offset, w, h)
            chunks.append(level.reshape(-1, 4))
            offset += w * h
        table[t, len(levels):] = table[t, len(levels) - 1]
        n_levels[t] = len(levels)
    texels = np.ascontiguousarray(np.concatenate(chunks), dtype=np.float32)
    return texels, table, n_levels
