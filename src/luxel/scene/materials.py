"""Materials: the reflectances of the illumination model (SPEC §3) and their texture (SPEC §5)."""

import numpy as np

from .. import _check
from .. import transforms as T
from ..errors import LuxelError
from ..shading import illumination as il
from ..shading import textures as tx
from .fields import Field, table


def _choice(name, value, options):
    if not isinstance(value, str) or value not in options:
        raise LuxelError(f"Material: unknown {name} {value!r}; choose one of "
                         + ", ".join(repr(m) for m in options))
    return value


def _wrap_modes(value):
    """"repeat" | "clamp" | "mirror" for both s and t, or a pair (s, t)."""
    if isinstance(value, str):
        value = (value, value)
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        raise LuxelError(f"Material: texture_wrap must be a mode or a pair (s, t), got {value!r}")
    return tuple(_choice("texture_wrap", mode, tx.WRAP_MODES) for mode in value)


class Material:
    """ka, kd, ks, n and emission, per RGB channel (SPEC §3, eq. 20-26), and an optional texture.

    ``ambient`` (ka) defaults to ``diffuse`` (kd), as the notes say is common. Colours
    take three numbers or one grey level.

    A ``texture`` (``lx.Texture``) multiplies ka and kd by the texel colour (OpenGL's
    modulate); emission and the specular term are added after, untextured (SPEC §5).
    Texels with alpha below 0.5 are cut out. ``texture_wrap`` is "repeat", "clamp" or
    "mirror" (or a pair for s and t), ``texture_filter`` "nearest", "bilinear" or
    "trilinear" (mipmapped). The mesh's (u, v) are first mapped by
    uv' = uv_offset + R(uv_rotation) · diag(uv_scale) · uv, for tiling.

    For the ray tracer (SPEC §6): ``reflectivity`` kr and ``transparency`` kt weight the
    mirror and refracted rays per channel, and ``ior`` is the index of refraction inside
    the object (η = 1/ior entering, ior leaving). The rasterizer ignores all three.

    ``name``: what the material is called (a scene file's reader sets its key in
    ``materials:``); None for an unnamed one. It plays no part in rendering or equality.
    """

    def __init__(self, ambient=None, diffuse=(0.8, 0.8, 0.8), specular=(0.0, 0.0, 0.0),
                 shininess=32.0, emission=(0.0, 0.0, 0.0), texture=None, texture_wrap="repeat",
                 texture_filter="trilinear", uv_scale=(1.0, 1.0), uv_offset=(0.0, 0.0),
                 uv_rotation=0.0, reflectivity=(0.0, 0.0, 0.0), transparency=(0.0, 0.0, 0.0),
                 ior=1.0, name=None):
        self.name = name
        self.diffuse = _check.colour("Material", "diffuse", diffuse)
        self.ambient = self.diffuse if ambient is None else _check.colour("Material", "ambient", ambient)
        self.specular = _check.colour("Material", "specular", specular)
        self.shininess = _check.number("Material", "shininess", shininess,
                                       **Material.FIELDS["shininess"].check())
        self.emission = _check.colour("Material", "emission", emission)
        if texture is not None and not isinstance(texture, tx.Texture):
            raise LuxelError(f"Material: texture must be a luxel Texture (lx.Texture.load(path)), "
                             f"got {type(texture).__name__}")
        self.texture = texture
        self.texture_wrap = _wrap_modes(texture_wrap)
        self.texture_filter = _choice("texture_filter", texture_filter, tx.FILTERS)
        if np.ndim(uv_scale) == 0:
            uv_scale = (uv_scale, uv_scale)
        self.uv_scale = _check.vector("Material", "uv_scale", uv_scale, size=2)
        self.uv_offset = _check.vector("Material", "uv_offset", uv_offset, size=2)
        self.uv_rotation = _check.number("Material", "uv_rotation", uv_rotation)
        self.reflectivity = _check.colour("Material", "reflectivity", reflectivity)
        self.transparency = _check.colour("Material", "transparency", transparency)
        self.ior = _check.number("Material", "ior", ior, **Material.FIELDS["ior"].check())

    # The ray tracer's keys (SPEC §6) and the texture's are written only when they differ
    # from the defaults, and `luxel info` shows kr and kt only when they are not zero.
    FIELDS = table(
        __init__,
        Field("ambient", "colour", "ka (eq. 20); default: the diffuse colour"),
        Field("diffuse", "colour", "kd (eq. 21-22); the texel colour multiplies ka and kd"),
        Field("specular", "colour", "ks (eq. 24-25)"),
        Field("shininess", "number", "n, the specular exponent (eq. 24-25)", {"ge": 0}),
        Field("emission", "colour", "ke, added untextured"),
        Field("texture", "name", "a name from `textures:` (SPEC §5)", written="changed"),
        Field("texture_wrap", "wrap", "how (u, v) outside [0, 1] wrap, for s and t",
              written="changed", shown=False),
        Field("texture_filter", "filter", "how the texture is sampled (trilinear: mipmapped)",
              written="changed", shown=False),
        Field("uv_scale", "pair_or_number", "uv' = uv_offset + R(uv_rotation) S(uv_scale) uv",
              written="changed", shown=False),
        Field("uv_offset", "pair", "see uv_scale", written="changed", shown=False),
        Field("uv_rotation_degrees", "number", "see uv_scale", unit="degrees",
              written="changed", shown=False),
        Field("reflectivity", "colour", "kr, the mirror ray's weight (the ray tracer's)",
              written="changed"),
        Field("transparency", "colour", "kt, the refracted ray's weight (the ray tracer's)",
              written="changed"),
        Field("ior", "number", "the index of refraction inside the object (the ray "
              "tracer's)", {"gt": 0}, written="changed", shown=False))

    @property
    def uv_matrix(self):
        """The 3x3 2D homogeneous map of (u, v): T(offset) R(rotation) S(scale), eq. (1)-(7)."""
        return (T.translate2d(*self.uv_offset) @ T.rotate2d(self.uv_rotation)
                @ T.scale2d(*self.uv_scale))

    def pack(self, texture_index=-1):
        """The float64[MATERIAL_SIZE] row the kernels read (layout in shading.illumination);
        ``texture_index`` is this material's texture in the renderer's packed texture list."""
        row = np.zeros(il.MATERIAL_SIZE)
        row[il.MAT_KA:il.MAT_KA + 3] = self.ambient
        row[il.MAT_KD:il.MAT_KD + 3] = self.diffuse
        row[il.MAT_KS:il.MAT_KS + 3] = self.specular
        row[il.MAT_EMISSION:il.MAT_EMISSION + 3] = self.emission
        row[il.MAT_SHININESS] = self.shininess
        row[il.MAT_TEXTURE] = texture_index if self.texture is not None else -1
        row[il.MAT_WRAP_S] = tx.WRAP_MODES[self.texture_wrap[0]]
        row[il.MAT_WRAP_T] = tx.WRAP_MODES[self.texture_wrap[1]]
        row[il.MAT_FILTER] = tx.FILTERS[self.texture_filter]
        row[il.MAT_UV:il.MAT_UV + 6] = self.uv_matrix[:2].ravel()
        row[il.MAT_REFLECTIVITY:il.MAT_REFLECTIVITY + 3] = self.reflectivity
        row[il.MAT_TRANSPARENCY:il.MAT_TRANSPARENCY + 3] = self.transparency
        row[il.MAT_IOR] = self.ior
        return row

    def __repr__(self):
        f = lambda a: "(" + ", ".join(f"{x:g}" for x in a) + ")"  # noqa: E731
        texture = f", texture={self.texture.name!r}" if self.texture is not None else ""
        return (f"Material(ambient={f(self.ambient)}, diffuse={f(self.diffuse)}, "
                f"specular={f(self.specular)}, shininess={self.shininess:g}, "
                f"emission={f(self.emission)}{texture})")

    def __eq__(self, other):
        return (isinstance(other, Material) and self.texture is other.texture
                and np.array_equal(self.pack(), other.pack()))

    def __hash__(self):
        return hash((self.pack().tobytes(), id(self.texture)))


DEFAULT_MATERIAL = Material()
