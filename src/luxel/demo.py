"""The notes' story at a glance: one object, flat vs Gouraud vs Phong shading (SPEC §4).

``demo_scene()`` builds the scene: one moderately coarse sphere (24 slices x 12
stacks, so the facets are large enough to see) lit by a warm key light and a cool
fill light, both point lights with the notes' attenuation 1/(d + d0) (eq. 22, 25),
over a small ambient term (eq. 20) — the whole model of eq. (26).

``render_demo()`` renders it three times and puts the panels side by side, each
labelled, with a caption line under them:

- flat: one colour per triangle, so the facets show;
- Gouraud: colours computed at the vertices and interpolated, so the shading is smooth
  but the small, sharp highlights are smeared into star shapes or missed between
  vertices;
- Phong: normals interpolated and the model evaluated per pixel, so the highlights are
  round and crisp.

    from luxel.demo import render_demo
    from luxel.image import save_image
    save_image(render_demo(width=480, height=480), "demo.png")
"""

import math

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from . import transforms as T
from .errors import LuxelError
from .geometry import primitives
from .render import render
from .scene.camera import Camera
from .scene.lights import PointLight
from .scene.materials import Material
from .scene.scene import Scene

#: The three shading modes of the strip, left to right, with their labels.
PANELS = (("flat", "flat"), ("gouraud", "Gouraud"), ("phong", "Phong"))

#: Default size of EACH panel, in pixels.
DEFAULT_WIDTH = 480
DEFAULT_HEIGHT = 480

SPECULAR_NAMES = {"phong": "Phong specular (R·V)^n", "blinn": "Blinn-Phong specular (N·H)^n"}

_BACKGROUND = (0.07, 0.075, 0.09)           # the scene's background, linear RGB
_BAND = (24, 25, 30)                        # label band behind the text, 8-bit
_LABEL_INK = (235, 235, 235)
_CAPTION_INK = (165, 168, 178)
_RULE = (60, 62, 70)                        # thin lines between panels in the band


def demo_scene():
    """(scene, camera): a 24 x 12 sphere under a warm key light and a cool fill light.

    The material is a saturated diffuse with a white, fairly sharp specular
    (shininess 80): its highlights are a few degrees wide, narrower than the sphere's
    15° facets — exactly what separates Gouraud from Phong. Intensities are set for
    the 1/(d + d0) attenuation so that the lit side is bright but not clipped.
    """
    scene = Scene(ambient=(0.10, 0.10, 0.12), background=_BACKGROUND)
    # Tilt the sphere towards the camera (the northern cap's triangle fan shows in flat
    # shading) and turn it a little, so the two highlights fall on different spots of the
    # triangles: one near a vertex, one between vertices.
    transform = T.rotate_y(math.radians(7.0)) @ T.rotate_x(math.radians(24.0))
    scene.add(primitives.sphere(1.0, 24, 12),
              Material(diffuse=(0.70, 0.25, 0.18), specular=(0.9, 0.9, 0.9), shininess=60.0),
              transform=transform, name="sphere")
    # Key: warm, upper left, in front. Fill: cool, right, a little low.
    scene.add_light(PointLight(position=(-3.2, 3.6, 4.4), intensity=(7.6, 6.6, 5.3), d0=1.0))
    scene.add_light(PointLight(position=(4.2, -0.6, 3.2), intensity=(1.9, 2.7, 4.9), d0=1.0))
    camera = Camera(eye=(0.0, 0.0, 3.5), target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0),
                    fovy=math.radians(40.0), near=0.5, far=20.0)
    return scene, camera


def _check_panel_size(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise LuxelError(f"demo: {name} must be a whole number of pixels >= 1, got {value!r}")
    return int(value)


def render_panel(shading="phong", width=DEFAULT_WIDTH, height=DEFAULT_HEIGHT, specular="phong",
                 srgb=False):
    """The demo scene under one shading mode, as uint8 (height, width, 3), no labels."""
    scene, camera = demo_scene()
    width = _check_panel_size("width", width)
    height = _check_panel_size("height", height)
    frame = render(scene, camera, width=width, height=height, shading=shading, specular=specular)
    return frame.to_uint8(srgb=srgb)


# ----------------------------------------------------------------- labelling
def _font(size):
    """(font, scalable): Pillow's default font at ``size`` px (Pillow >= 10.1 with FreeType),
    else its fixed bitmap font."""
    try:
        return ImageFont.load_default(size=size), True
    except (TypeError, ValueError, OSError, ImportError, AttributeError):
        return ImageFont.load_default(), False


def _text_size(draw, text, font):
    left, top, right, bottom = draw.textbbox((0, 0), text, font=font)
    return right - left, bottom - top


def _plain(text):
    """ASCII stand-ins for the fixed bitmap font."""
    return text.replace("·", "-")


def _fitting_font(draw, text, size, max_width, min_size=6):
    """The largest default font <= ``size`` in which ``text`` fits ``max_width``; (font, text)."""
    font, scalable = _font(size)
    if not scalable:
        return font, _plain(text)
    while size > min_size and _text_size(draw, text, font)[0] > max_width:
        size -= 1
        font, _ = _font(size)
    return font, text


def _sizes(height):
    """(label font px, caption font px, band height px) for panels ``height`` px tall."""
    label = max(10, round(height * 0.055))
    caption = max(8, round(label * 0.72))
    pad = max(3, round(label * 0.4))
    band = pad + round(label * 1.25) + max(2, pad // 2) + round(caption * 1.3) + pad
    return label, caption, pad, band


def strip_size(width=DEFAULT_WIDTH, height=DEFAULT_HEIGHT):
    """(strip width, strip height) in pixels of ``render_demo`` for panels of width x height:
    three panels side by side plus the label band under them."""
    width = _check_panel_size("width", width)
    height = _check_panel_size("height", height)
    return 3 * width, height + _sizes(height)[3]


def caption(specular="phong", srgb=False, lights=2):
    """The caption line under the strip."""
    # Only characters Pillow's default font (Aileron) has: no em dash, no ×.
    parts = ["luxel", "eq. (26)", f"{lights} point lights, 1/(d + d0)",
             SPECULAR_NAMES.get(specular, specular)]
    return " · ".join(parts + (["sRGB output"] if srgb else []))


def compose_strip(panels, labels, caption_text):
    """Panels (uint8 (H, W, 3) each, same size) side by side, each label centred under its
    panel and ``caption_text`` centred under all: uint8 (H + band, n W, 3)."""
    h, w = panels[0].shape[:2]
    label_px, caption_px, pad, band = _sizes(h)
    canvas = Image.new("RGB", (w * len(panels), h + band), _BAND)
    for i, panel in enumerate(panels):
        canvas.paste(Image.fromarray(panel), (i * w, 0))
    draw = ImageDraw.Draw(canvas)
    label_top = h + pad
    for i in range(1, len(panels)):               # short rules between the labels
        draw.line([(i * w, h), (i * w, label_top + round(label_px * 1.25))], fill=_RULE, width=1)
    for i, label in enumerate(labels):
        font, text = _fitting_font(draw, label, label_px, w - 4)
        tw, _ = _text_size(draw, text, font)
        left, top, _, _ = draw.textbbox((0, 0), text, font=font)
        draw.text((i * w + (w - tw) / 2 - left, label_top - top), text, font=font, fill=_LABEL_INK)
    font, text = _fitting_font(draw, caption_text, caption_px, canvas.width - 2 * pad)
    tw, th = _text_size(draw, text, font)
    left, top, _, _ = draw.textbbox((0, 0), text, font=font)
    caption_top = h + band - pad - round(caption_px * 1.3) + (round(caption_px * 1.3) - th) / 2
    draw.text(((canvas.width - tw) / 2 - left, caption_top - top), text, font=font, fill=_CAPTION_INK)
    return np.asarray(canvas, dtype=np.uint8).copy()


def render_demo(width=DEFAULT_WIDTH, height=DEFAULT_HEIGHT, specular="phong", srgb=False,
                progress=None):
    """The demo strip: flat | Gouraud | Phong, labelled, as uint8 (H, W, 3).

    ``width`` and ``height`` are the size of EACH panel (default 480 x 480); the strip is
    ``strip_size(width, height)``: 3 x width wide and height plus a label band tall.
    ``specular``: "phong" (R·V)^n, eq. (24), or "blinn" (N·H)^n. ``srgb``: encode the
    output as sRGB (off by default, as classic OpenGL). ``progress``: optional callable
    ``progress(done, total, what)``, called before each panel is rendered (``what`` is
    the panel's label) and once at the end with ``done == total``.
    """
    width = _check_panel_size("width", width)
    height = _check_panel_size("height", height)
    total = len(PANELS)
    panels = []
    for done, (mode, label) in enumerate(PANELS):
        if progress is not None:
            progress(done, total, label)
        panels.append(render_panel(mode, width, height, specular, srgb))
    scene, _ = demo_scene()
    strip = compose_strip(panels, [label for _, label in PANELS],
                          caption(specular, srgb, lights=len(scene.lights)))
    if progress is not None:
        progress(total, total, "done")
    return strip
