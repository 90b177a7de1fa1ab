"""Light sources: point (with the notes' 1/(d + d0)), directional and spot (SPEC §3), and
area lights for the ray tracer's soft shadows.

Each light packs into one float row whose first entry is its type code, so the
kernels take any mix of lights as one array. ``LIGHT_TYPES`` maps the names scene
files use to the classes.
"""

import math

import numpy as np

from .. import _check
from ..errors import LuxelError
from ..shading import illumination as il
from .fields import Field, table


class Light:
    """Base class: ``intensity`` is Ip per RGB channel."""

    kind = None

    def pack(self):
        row = np.zeros(il.LIGHT_SIZE)
        row[il.LIGHT_TYPE] = self.kind
        row[il.LIGHT_INTENSITY:il.LIGHT_INTENSITY + 3] = self.intensity
        row[il.LIGHT_ATTENUATION:il.LIGHT_ATTENUATION + 3] = (1.0, 0.0, 0.0)
        return row

    def __eq__(self, other):
        return type(self) is type(other) and np.array_equal(self.pack(), other.pack())

    def __hash__(self):
        return hash(self.pack().tobytes())


def _attenuation(owner, d0, attenuation):
    """(kc, kl, kq) from either the notes' d0 or OpenGL's general triple."""
    if attenuation is None:
        return np.array([_check.number(owner, "d0", d0, **PointLight.FIELDS["d0"].check()),
                         1.0, 0.0])
    k = _check.vector(owner, "attenuation", attenuation)
    if np.any(k < 0) or k[0] <= 0:
        raise LuxelError(f"{owner}: attenuation (kc, kl, kq) needs kc > 0 and kl, kq >= 0, "
                         f"got {tuple(attenuation)}")
    return k


class PointLight(Light):
    """A point light at ``position``; Ip falls off as 1/(d + d0), eq. (22)(25).

    ``attenuation=(kc, kl, kq)`` gives OpenGL's 1/(kc + kl d + kq d²) instead
    (the notes' model is kc = d0, kl = 1, kq = 0).
    """

    kind = il.POINT

    def __init__(self, position=(0.0, 0.0, 0.0), intensity=(1.0, 1.0, 1.0), d0=1.0, attenuation=None):
        self.position = _check.vector("PointLight", "position", position)
        self.intensity = _check.colour("PointLight", "intensity", intensity)
        self.attenuation = _attenuation("PointLight", d0, attenuation)

    FIELDS = table(
        __init__,
        Field("position", "vector", "where the light is", required=True),
        Field("intensity", "colour", "Ip, per RGB channel (eq. 21-26)"),
        Field("d0", "number", "fall-off 1/(d + d0) with the distance d (eq. 22, 25)", {"gt": 0}),
        Field("attenuation", "triple", "(kc, kl, kq): OpenGL's 1/(kc + kl d + kq d²), "
              "instead of d0 (kc > 0)"))

    @property
    def d0(self):
        return self.attenuation[0]

    def pack(self):
        row = super().pack()
        row[il.LIGHT_POSITION:il.LIGHT_POSITION + 3] = self.position
        row[il.LIGHT_ATTENUATION:il.LIGHT_ATTENUATION + 3] = self.attenuation
        return row

    def __repr__(self):
        return (f"PointLight(position={tuple(self.position.tolist())}, intensity={tuple(self.intensity.tolist())}, "
                f"attenuation={tuple(self.attenuation.tolist())})")


class DirectionalLight(Light):
    """A light at infinity shining along ``direction``; no attenuation."""

    kind = il.DIRECTIONAL

    def __init__(self, direction=(0.0, -1.0, 0.0), intensity=(1.0, 1.0, 1.0)):
        self.direction = _check.unit("DirectionalLight", "direction", direction)
        self.intensity = _check.colour("DirectionalLight", "intensity", intensity)

    FIELDS = table(
        __init__,
        Field("direction", "unit", "the direction the light shines along", required=True),
        PointLight.FIELDS["intensity"])

    def pack(self):
        row = super().pack()
        row[il.LIGHT_DIRECTION:il.LIGHT_DIRECTION + 3] = self.direction
        return row

    def __repr__(self):
        return f"DirectionalLight(direction={tuple(self.direction.tolist())}, intensity={tuple(self.intensity.tolist())})"


class SpotLight(PointLight):
    """A point light limited to a cone, as OpenGL's spot: Ip · (cos φ)^exponent inside the cut-off.

    ``cutoff`` is the cone's half angle in radians (0, π/2]; φ is the angle between
    the spot ``direction`` and the ray from the light to the point.
    """

    kind = il.SPOT

    def __init__(self, position=(0.0, 0.0, 0.0), direction=(0.0, -1.0, 0.0), intensity=(1.0, 1.0, 1.0),
                 cutoff=math.radians(30.0), exponent=0.0, d0=1.0, attenuation=None):
        super().__init__(position, intensity, d0, attenuation)
        self.direction = _check.unit("SpotLight", "direction", direction)
        self.cutoff = _check.number("SpotLight", "cutoff", cutoff,
                                    **SpotLight.FIELDS["cutoff_degrees"].check())
        self.exponent = _check.number("SpotLight", "exponent", exponent,
                                      **SpotLight.FIELDS["exponent"].check())

    FIELDS = table(
        __init__,
        PointLight.FIELDS["position"],
        Field("direction", "unit", "the cone's axis", required=True),
        PointLight.FIELDS["intensity"],
        Field("cutoff_degrees", "number", "the cone's half angle", {"gt": 0, "le": 90},
              unit="degrees"),
        Field("exponent", "number", "Ip (cos φ)^exponent inside the cone", {"ge": 0, "le": 128}),
        PointLight.FIELDS["d0"],
        PointLight.FIELDS["attenuation"])

    def pack(self):
        row = super().pack()
        row[il.LIGHT_DIRECTION:il.LIGHT_DIRECTION + 3] = self.direction
        row[il.LIGHT_SPOT_COS] = math.cos(self.cutoff)
        row[il.LIGHT_SPOT_EXPONENT] = self.exponent
        return row

    def __repr__(self):
        return (f"SpotLight(position={tuple(self.position.tolist())}, direction={tuple(self.direction.tolist())}, "
                f"intensity={tuple(self.intensity.tolist())}, cutoff={self.cutoff:g}, exponent={self.exponent:g})")


class AreaLight(PointLight):
    """A rectangle of light with centre ``position`` and edges ``u`` and ``v`` (world
    vectors, each a whole side), for soft shadows in the ray tracer.

    As POV-Ray's ``area_light`` (without ``area_illumination``), it lights a point as the
    point light at its centre does, eq. (26) with 1/(d + d0) or ``attenuation``; only its
    shadow is spread: the light's visibility from a point is the mean over ``samples`` x
    ``samples`` points of the rectangle — the centres of a grid of cells, the ray tracer's
    pixel strata — of each one's shadow ray. Half-lit points form the penumbra. The
    rasterizer's shadow maps see it from its centre (a hard shadow).
    """

    kind = il.AREA
    MAX_SAMPLES = 32  # 1024 shadow rays per light per hit

    def __init__(self, position=(0.0, 0.0, 0.0), u=(1.0, 0.0, 0.0), v=(0.0, 0.0, 1.0),
                 intensity=(1.0, 1.0, 1.0), samples=4, d0=1.0, attenuation=None):
        super().__init__(position, intensity, d0, attenuation)
        self.u = _check.vector("AreaLight", "u", u)
        self.v = _check.vector("AreaLight", "v", v)
        self.samples = _check.count("AreaLight", "samples", samples,
                                    **AreaLight.FIELDS["samples"].check())

    FIELDS = table(
        __init__,
        Field("position", "vector", "the rectangle's centre", required=True),
        Field("u", "vector", "one edge of the rectangle (its whole length)"),
        Field("v", "vector", "the other edge"),
        PointLight.FIELDS["intensity"],
        Field("samples", "count", "the shadow is sampled at samples x samples points",
              {"ge": 1, "le": 32}),
        PointLight.FIELDS["d0"],
        PointLight.FIELDS["attenuation"])

    def pack(self):
        row = super().pack()
        row[il.LIGHT_AREA_U:il.LIGHT_AREA_U + 3] = self.u
        row[il.LIGHT_AREA_V:il.LIGHT_AREA_V + 3] = self.v
        row[il.LIGHT_AREA_SAMPLES] = self.samples
        return row

    def sample_points(self):
        """The (samples², 3) points its shadow rays go to (illumination.area_point)."""
        row = self.pack()
        return np.array([il.area_point(row, k) for k in range(self.samples ** 2)])

    def __repr__(self):
        return (f"AreaLight(position={tuple(self.position.tolist())}, u={tuple(self.u.tolist())}, v={tuple(self.v.tolist())}, "
                f"intensity={tuple(self.intensity.tolist())}, samples={self.samples}, "
                f"attenuation={tuple(self.attenuation.tolist())})")


LIGHT_TYPES = {"point": PointLight, "directional": DirectionalLight, "spot": SpotLight,
               "area": AreaLight}


def pack_lights(lights):
    """float64[n_lights, LIGHT_SIZE] for the kernels (shape (0, LIGHT_SIZE) with no lights)."""
    if not lights:
        return np.zeros((0, il.LIGHT_SIZE))
    return np.stack([light.pack() for light in lights])
