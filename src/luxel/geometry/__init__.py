"""Geometry: the indexed triangle `Mesh` and the `primitives` that build them."""

from luxel.geometry.mesh import Mesh
from luxel.geometry import primitives

__all__ = ["Mesh", "primitives"]
