"""Frame: what a render returns, and how it becomes a file (SPEC §1, colour)."""

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from .errors import LuxelError


def linear_to_srgb(c):
    """The sRGB transfer function (IEC 61966-2-1) on linear values in [0, 1]."""
    c = np.clip(c, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)


def to_uint8(color, srgb=False):
    """round(255 · clamp(c, 0, 1)), optionally sRGB-encoded first (off by default, SPEC §1)."""
    c = linear_to_srgb(color) if srgb else np.clip(color, 0.0, 1.0)
    return np.rint(c * 255.0).astype(np.uint8)


def image_format(suffix):
    """Pillow's format name for a file extension (".png" -> "PNG"), or None when no
    installed plugin writes it. Loads only Pillow's common plugins (PNG, JPEG, BMP, GIF,
    PPM) unless the extension is another one, as ``Image.save`` does itself: importing
    every plugin costs tens of milliseconds of start-up."""
    ext = suffix.lower()
    Image.preinit()
    if ext not in Image.EXTENSION:
        Image.init()
    return Image.EXTENSION.get(ext)


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def save_image(pixels, path):
    """Write a uint8 (H, W, 3) array atomically: a temporary file beside ``path``, then a rename,
    so a failure never leaves half an image. The format follows the file extension."""
    path = Path(path)
    if not path.suffix:
        raise LuxelError(f"{path}: no file extension, so no image format (use .png, .jpg, ...)")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise LuxelError(f"{path}: folder {folder} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as fh:
            try:
                Image.fromarray(pixels).save(fh, format=image_format(path.suffix)
                                             or path.suffix[1:].upper())
            except (KeyError, ValueError) as exc:
                raise LuxelError(f"{path}: cannot write this image format ({exc})") from None
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


@dataclass
class Frame:
    """A rendered image and its buffers.

    color: float32 (H, W, 3), linear RGB in [0, 1] (clamped, as a fixed-point framebuffer);
    depth: float32 (H, W), window depth in [0, 1], 1.0 where nothing was drawn;
    face_id: int32 (H, W), index of the visible triangle in the scene's DrawList, −1 on
    the background; coverage: int32 (H, W), how many triangles covered each pixel
    before the depth test (overdraw), or None when the renderer has no such notion.
    """

    color: np.ndarray
    depth: np.ndarray
    face_id: np.ndarray
    coverage: np.ndarray = None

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
        """Write the colour to ``path`` (format from the extension), atomically."""
        save_image(self.to_uint8(srgb), path)

    def _repr_png_(self):  # pictures in notebooks
        import io
        buf = io.BytesIO()
        self.to_image().save(buf, format="PNG")
        return buf.getvalue()
