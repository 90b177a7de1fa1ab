"""Frame: what a render returns, and how it becomes a file (SPEC §1, colour).

Colour to bytes is a parallel kernel (`encode_linear`, `encode_srgb`): round(255 · clamp(c, 0, 1)) in
float32, as NumPy computes it, or the sRGB encoding through a table of its 256 steps, so
a frame never needs per-pixel float64 temporaries. PNG files are written in bands of
rows (filtered, then compressed with zlib as they come: `write_png`) when they are large,
so writing a big frame holds one band of bytes, not a copy of the image; smaller images
and other formats go through Pillow. `save_png_bands` writes a frame rendered in bands
(lx.render_bands) as its bands come.

Every file is written atomically (`atomic_write`, luxel.atomic: a temporary file beside
the target, renamed over it).
"""

import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit
from PIL import Image

# the atomic writer, by the names it had here (luxel.sequence, the scene writer, tests)
from .atomic import (ABANDONED_SECONDS, STALE_SECONDS, TEMPORARY,  # noqa: F401
                     atomic_path, atomic_write, remove_stale_temporaries)
from . import stopping
from ._numba.schedule import run_parts
from .errors import LuxelError


def linear_to_srgb(c):
    """The sRGB transfer function (IEC 61966-2-1) on linear values in [0, 1]."""
    c = np.clip(c, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)


def reference_uint8(color, srgb=False):
    """round(255 · clamp(c, 0, 1)), sRGB-encoded first when ``srgb``, in NumPy: the
    definition the compiled `to_uint8` reproduces byte for byte (on float32 colour)."""
    c = linear_to_srgb(color) if srgb else np.clip(color, 0.0, 1.0)
    return np.rint(c * 255.0).astype(np.uint8)


# ------------------------------------------------------------ colour to bytes

#: A float32 is looked up by its bits >> _SHIFT (sign, exponent and top 9 mantissa bits):
#: 262,144 buckets, each of which holds at most one sRGB step in [0, 1].
_SHIFT = 14
_ONE_BITS = 0x3F800000          # the bits of 1.0f


def _srgb_codes(bits):
    """reference_uint8(·, srgb=True) of the float32 values with these bits."""
    with np.errstate(invalid="ignore"):
        return reference_uint8(np.asarray(bits, np.uint32).view(np.float32), srgb=True)


def _srgb_tables():
    """(bucket -> the code of its smallest value, uint8 (2^18,); code k -> the smallest
    float32 whose code is >= k, float32 (257,), NaN past 255 so that no value reaches it),
    from the NumPy definition itself. The steps are found by bisection over float32 bit
    patterns in [0, 1] (the encoding is monotonic there); negative values and NaN give 0,
    values above 1 give 255."""
    lo = np.zeros(256, np.int64)                     # code(lo) < k <= code(hi)
    hi = np.full(256, _ONE_BITS, np.int64)
    while (hi - lo > 1).any():
        mid = (lo + hi) // 2
        up = _srgb_codes(mid) >= np.arange(256)
        hi, lo = np.where(up, mid, hi), np.where(up, lo, mid)
    steps = np.full(257, np.nan, np.float32)
    steps[:256] = hi.astype(np.uint32).view(np.float32)
    steps[0] = 0.0
    first = np.arange(1 << (32 - _SHIFT), dtype=np.uint32) << _SHIFT
    buckets = np.zeros(len(first), np.uint8)       # NaN, negative: 0
    inside = first < _ONE_BITS
    buckets[inside] = _srgb_codes(first[inside])
    buckets[(first >= _ONE_BITS) & (first < 0x7F800001)] = 255         # > 1, up to +inf
    # each bucket in [0, 1) holds at most one step: its last value's code is at most one more
    last = first[inside] | np.uint32((1 << _SHIFT) - 1)
    assert (_srgb_codes(last).astype(np.int64) - buckets[inside] <= 1).all()
    return buckets, steps


_TABLES = []


def srgb_tables():
    """(bucket -> the code of its smallest value, uint8 (2^18,); bucket -> the step to the
    next code, float32 (2^18,): steps[code + 1] of _srgb_tables, looked up by the bucket
    itself, so that encode_srgb's two loads do not wait on each other)."""
    if not _TABLES:
        buckets, steps = _srgb_tables()
        _TABLES.append((buckets, steps[buckets.astype(np.int64) + 1]))
    return _TABLES[0]


@njit(cache=True, nogil=True)
def encode_linear(first_row, end_row, color, first, out):
    """out[r] = round(255 · clamp(color[first + r], 0, 1)) in float32 arithmetic, as NumPy
    computes it (rows of W·C values; NaN gives 0, as NumPy's cast does here), for rows
    first_row ... end_row − 1 of out (run_parts runs the parts at once). Rounding half to
    even is (x + 1.5 · 2^23) - 1.5 · 2^23, exact for 0 <= x <= 255 in float32."""
    for r in range(first_row, end_row):
        src, dst = color[first + r], out[r]
        for i in range(dst.shape[0]):
            c = src[i]
            c = c if c > np.float32(0.0) else np.float32(0.0)
            c = c if c < np.float32(1.0) else np.float32(1.0)
            x = (c * np.float32(255.0) + np.float32(12582912.0)) - np.float32(12582912.0)
            dst[i] = np.uint8(np.int32(x))


@njit(cache=True, nogil=True)
def encode_srgb(first_row, end_row, color, bits, first, out, buckets, next_step):
    """out[r] = the sRGB code of color[first + r]: the code of the value's bucket (its
    bits >> _SHIFT), one more when the value reaches the bucket's next step (srgb_tables);
    rows first_row ... end_row − 1 of out."""
    for r in range(first_row, end_row):
        src, key, dst = color[first + r], bits[first + r], out[r]
        for i in range(dst.shape[0]):
            b = key[i] >> _SHIFT
            dst[i] = buckets[b] + np.uint8(src[i] >= next_step[b])


def _compiled_input(color):
    return (isinstance(color, np.ndarray) and color.dtype == np.float32 and color.ndim == 3
            and color.flags.c_contiguous)


def to_uint8(color, srgb=False, rows=None, out=None):
    """round(255 · clamp(c, 0, 1)), optionally sRGB-encoded first (off by default, SPEC §1),
    as uint8 of the same shape: for float32 (H, W, C) colour by the compiled kernel, equal
    byte for byte to `reference_uint8`. rows=(first, end): only those rows (into ``out``)."""
    if not _compiled_input(color):
        c = np.asarray(color)
        return reference_uint8(c if rows is None else c[rows[0]:rows[1]], srgb)
    first, end = (0, len(color)) if rows is None else rows
    if out is None:
        out = np.empty((end - first,) + color.shape[1:], np.uint8)
    flat = color.reshape(len(color), -1)
    rows = out.reshape(len(out), -1)
    if srgb:
        run_parts(encode_srgb, len(rows), flat, flat.view(np.uint32), first, rows,
                  *srgb_tables())
    else:
        run_parts(encode_linear, len(rows), flat, first, rows)
    return out


# ------------------------------------------------------------ PNG, in bands

#: Rows per band when writing a PNG: a band's bytes, filtered bytes and zlib input.
BAND_ROWS = 256
#: PNGs of at least this many pixels are written in bands (`write_png`); smaller ones by
#: Pillow, whose copy of the image (4 bytes a pixel) is then at most 32 MB.
BANDED_PIXELS = 1 << 23


@njit(cache=True, inline="always")
def _paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    if pa <= pb and pa <= pc:
        return a
    return b if pb <= pc else c


@njit(cache=True, inline="always")
def _filtered(kind, row, up, i, bpp):
    """Byte i of ``row`` under PNG filter ``kind`` (0 None, 1 Sub, 2 Up, 3 Average,
    4 Paeth): x minus its prediction from a (left), b (up), c (up-left); ``up`` is the
    row above."""
    x = np.int32(row[i])
    if kind == 0:
        return x
    b = np.int32(up[i])
    if kind == 2:
        return (x - b) & 255
    a = np.int32(row[i - bpp]) if i >= bpp else np.int32(0)
    if kind == 1:
        return (x - a) & 255
    if kind == 3:
        return (x - (a + b) // 2) & 255
    c = np.int32(up[i - bpp]) if i >= bpp else np.int32(0)
    return (x - _paeth(a, b, c)) & 255


def filter_rows(rows, previous, bpp, out):
    """PNG scanlines out (R, N + 1): a filter byte, then the filtered bytes, for rows (R, N)
    of bytes; ``previous`` (N,) is the row above the first (zeros at the top), bpp the
    bytes per pixel. Each row takes the filter whose output has the least sum of
    |signed byte|, the heuristic libpng and Pillow use. Rows in parallel (run_parts)."""
    run_parts(_filter_rows, len(rows), rows, previous, bpp, out)


@njit(cache=True, nogil=True)
def _filter_rows(first_row, end_row, rows, previous, bpp, out):
    N = rows.shape[1]
    for r in range(first_row, end_row):
        row = rows[r]
        up = rows[r - 1] if r > 0 else previous
        best, best_cost = 0, -1
        for kind in range(5):
            cost = 0
            for i in range(N):
                v = _filtered(kind, row, up, i, bpp)
                cost += v if v < 128 else 256 - v
            if best_cost < 0 or cost < best_cost:
                best, best_cost = kind, cost
        line = out[r]
        line[0] = best
        for i in range(N):
            line[i + 1] = _filtered(best, row, up, i, bpp)


def _chunk(fh, kind, data):
    fh.write(len(data).to_bytes(4, "big") + kind)
    fh.write(data)
    fh.write(zlib.crc32(data, zlib.crc32(kind)).to_bytes(4, "big"))


def write_png(fh, height, width, channels, band, level=6):
    """A PNG (8 bits per channel, RGB or RGBA) to the binary file ``fh``; ``band(first,
    end)`` gives rows [first, end) as uint8 (end - first, width, channels). Rows are
    filtered and compressed band by band, so memory holds one band at a time."""
    write_png_blocks(fh, height, width, channels,
                     (band(first, min(first + BAND_ROWS, height))
                      for first in range(0, height, BAND_ROWS)), level)


def write_png_blocks(fh, height, width, channels, blocks, level=6):
    """write_png from ``blocks``: an iterable of uint8 (rows, width, channels) arrays, the
    image's rows from the top in order (any number of rows each, ``height`` in all), each
    filtered and compressed BAND_ROWS rows at a time as it comes."""
    if channels not in (3, 4):
        raise LuxelError(f"PNG: expected 3 (RGB) or 4 (RGBA) channels, got {channels}")
    fh.write(b"\x89PNG\r\n\x1a\n")
    colour_type = 2 if channels == 3 else 6
    _chunk(fh, b"IHDR", width.to_bytes(4, "big") + height.to_bytes(4, "big")
           + bytes([8, colour_type, 0, 0, 0]))
    squeeze = zlib.compressobj(level)
    previous = np.zeros(width * channels, np.uint8)
    written = 0
    for block in blocks:
        block = np.asarray(block)
        if block.dtype != np.uint8 or block.shape[1:] != (width, channels) \
                or written + len(block) > height:
            raise LuxelError(f"PNG: a band of {block.dtype} {block.shape} does not fit a "
                             f"{width}x{height} image of {channels} channels")
        for first in range(0, len(block), BAND_ROWS):
            rows = np.ascontiguousarray(block[first:first + BAND_ROWS]).reshape(-1, width * channels)
            lines = np.empty((len(rows), width * channels + 1), np.uint8)
            filter_rows(rows, previous, channels, lines)
            previous = rows[-1].copy()
            data = squeeze.compress(lines)
            if data:
                _chunk(fh, b"IDAT", data)
        written += len(block)
    if written != height:
        raise LuxelError(f"PNG: the bands held {written} rows of the image's {height}")
    _chunk(fh, b"IDAT", squeeze.flush())
    _chunk(fh, b"IEND", b"")


# ------------------------------------------------------------ writing files

def image_format(suffix):
    """Pillow's format name for a file extension (".png" -> "PNG"), or None when no
    installed plugin writes it. Loads only Pillow's common plugins (PNG, JPEG, BMP, GIF,
    PPM) unless the extension is another one, as ``Image.save`` does itself: importing
    every plugin slows start-up (docs/performance.md)."""
    ext = suffix.lower()
    Image.preinit()
    if ext not in Image.EXTENSION:
        Image.init()
    return Image.EXTENSION.get(ext)


def _check_target(path):
    path = Path(path)
    if not path.suffix:
        raise LuxelError(f"{path}: no file extension, so no image format (use .png, .jpg, ...)")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise LuxelError(f"{path}: folder {folder} does not exist")
    return path


def _load_kernels():
    """Call the encoding kernels once on a pixel, so that this process has loaded (or
    compiled) them before a long write: Numba loading a kernel must not be interrupted
    either (llvmlite's objects are left half made, and freed twice)."""
    one = np.zeros((1, 1, 3), np.float32)
    to_uint8(one)
    to_uint8(one, srgb=True)
    filter_rows(np.zeros((1, 3), np.uint8), np.zeros(3, np.uint8), 3, np.empty((1, 4), np.uint8))


def _save(path, height, width, channels, band, whole):
    """Write an image atomically: a large PNG in bands (``band(first, end)``), anything
    else through Pillow (``whole()``: the uint8 array)."""
    path = _check_target(path)
    fmt = image_format(path.suffix) or path.suffix[1:].upper()

    def write(fh):
        if fmt == "PNG" and height * width >= BANDED_PIXELS:
            with stopping.held():
                _load_kernels()
            return write_png(fh, height, width, channels, band)
        try:
            with stopping.held():
                Image.fromarray(whole()).save(fh, format=fmt)
        except (KeyError, ValueError) as exc:
            raise LuxelError(f"{path}: cannot write this image format ({exc})") from None

    atomic_write(path, write)


def save_png_bands(path, height, width, blocks, channels=3):
    """Write a PNG atomically from ``blocks``, the image's rows from the top as uint8
    (rows, width, channels) arrays (write_png_blocks): a frame rendered in bands
    (lx.render_bands) is encoded as its bands come, never held whole. ``blocks`` is
    consumed inside the write, so an error or a signal while it renders leaves no file."""
    path = _check_target(path)
    if (image_format(path.suffix) or "") != "PNG":
        raise LuxelError(f"{path}: a frame rendered in bands is written as PNG (.png)")
    atomic_write(path, lambda fh: write_png_blocks(fh, height, width, channels, blocks))


def save_image(pixels, path):
    """Write a uint8 (H, W, 3) array atomically: a temporary file beside ``path``, then a rename,
    so a failure never leaves half an image. The format follows the file extension."""
    pixels = np.asarray(pixels)
    if pixels.dtype != np.uint8 or pixels.ndim != 3 or pixels.shape[2] not in (3, 4):
        raise LuxelError(f"save_image: expected uint8 (H, W, 3) or (H, W, 4) pixels, got "
                         f"{pixels.dtype} {pixels.shape}")
    h, w, c = pixels.shape
    _save(path, h, w, c, lambda first, end: pixels[first:end], lambda: pixels)


def figure_pixels(fig, dpi=100):
    """A matplotlib Figure drawn as uint8 (h, w, 3) pixels, for save_image."""
    import io
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    buf.seek(0)
    with Image.open(buf) as im:
        return np.asarray(im.convert("RGB"))


@dataclass
class Frame:
    """A rendered image and its buffers.

    color: float32 (H, W, 3), linear RGB in [0, 1] (clamped, as a fixed-point framebuffer);
    depth: float32 (H, W), window depth in [0, 1], 1.0 where nothing was drawn;
    face_id: int32 (H, W), index of the visible triangle in the scene's DrawList, −1 on
    the background; coverage: int32 (H, W), how many triangles covered each pixel
    before the depth test (overdraw), or None when the renderer has no such notion;
    renderer and shading: what made it ("raster" and its shading mode, or "raytrace"),
    when known.
    """

    color: np.ndarray
    depth: np.ndarray
    face_id: np.ndarray
    coverage: np.ndarray = None
    renderer: str = None
    shading: str = None

    def __repr__(self):
        """One line: size, renderer, shading and the colour's range (never the arrays)."""
        how = ", ".join(x for x in (self.renderer, self.shading) if x)
        if self.color.size:
            value = f"color {float(self.color.min()):.3g}..{float(self.color.max()):.3g}"
        else:
            value = "empty"
        covered = int((self.face_id != -1).sum()) if self.face_id is not None else 0
        return (f"Frame({self.width}x{self.height}{', ' + how if how else ''}, {value}, "
                f"{covered} pixels covered)")

    @property
    def width(self):
        return self.color.shape[1]

    @property
    def height(self):
        return self.color.shape[0]

    def to_uint8(self, srgb=False):
        """uint8 (H, W, 3): round(255 · clamp(c, 0, 1)), sRGB-encoded when ``srgb``."""
        return to_uint8(self.color, srgb)

    def to_image(self, srgb=False):
        """The colour as a Pillow image."""
        return Image.fromarray(self.to_uint8(srgb))

    def save(self, path, srgb=False):
        """Write the colour to ``path`` (format from the extension), atomically; a large PNG
        is converted and written band by band (no full copy of the image in bytes)."""
        h, w, c = self.color.shape
        _save(path, h, w, c, lambda first, end: to_uint8(self.color, srgb, rows=(first, end)),
              lambda: self.to_uint8(srgb))

    def _repr_png_(self):  # pictures in notebooks
        import io
        buf = io.BytesIO()
        self.to_image().save(buf, format="PNG")
        return buf.getvalue()
