"""Materials: the reflectances of the illumination model (SPEC §3)."""

from dataclasses import dataclass, field

import numpy as np

from .. import _check
from ..shading import illumination as il


@dataclass(frozen=True, init=False)
class Material:
    """ka, kd, ks, n and emission, per RGB channel (SPEC §3, eq. 20-26).

    ``ambient`` (ka) defaults to ``diffuse`` (kd), as the notes say is common. Colours
    take three numbers or one grey level.
    """

    ambient: np.ndarray = field(repr=False)
    diffuse: np.ndarray = field(repr=False)
    specular: np.ndarray = field(repr=False)
    shininess: float
    emission: np.ndarray = field(repr=False)

    def __init__(self, ambient=None, diffuse=(0.8, 0.8, 0.8), specular=(0.0, 0.0, 0.0),
                 shininess=32.0, emission=(0.0, 0.0, 0.0)):
        kd = _check.colour("Material", "diffuse", diffuse)
        ka = kd if ambient is None else _check.colour("Material", "ambient", ambient)
        set_ = object.__setattr__
        set_(self, "diffuse", kd)
        set_(self, "ambient", ka)
        set_(self, "specular", _check.colour("Material", "specular", specular))
        set_(self, "shininess", _check.number("Material", "shininess", shininess, low=0.0))
        set_(self, "emission", _check.colour("Material", "emission", emission))

    def pack(self):
        """The float64[MATERIAL_SIZE] row the kernels read (layout in shading.illumination)."""
        row = np.zeros(il.MATERIAL_SIZE)
        row[il.MAT_KA:il.MAT_KA + 3] = self.ambient
        row[il.MAT_KD:il.MAT_KD + 3] = self.diffuse
        row[il.MAT_KS:il.MAT_KS + 3] = self.specular
        row[il.MAT_EMISSION:il.MAT_EMISSION + 3] = self.emission
        row[il.MAT_SHININESS] = self.shininess
        return row

    def __repr__(self):
        f = lambda a: "(" + ", ".join(f"{x:g}" for x in a) + ")"  # noqa: E731
        return (f"Material(ambient={f(self.ambient)}, diffuse={f(self.diffuse)}, "
                f"specular={f(self.specular)}, shininess={self.shininess:g}, "
                f"emission={f(self.emission)})")

    def __eq__(self, other):
        return isinstance(other, Material) and np.array_equal(self.pack(), other.pack())

    def __hash__(self):
        return hash(self.pack().tobytes())


DEFAULT_MATERIAL = Material()
