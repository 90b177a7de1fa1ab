"""luxel: a classical CPU rendering pipeline from first principles.

The maths is SPEC.md's: homogeneous transformations (§2), the elementary
illumination model (§3), flat / Gouraud / Phong shading (§4).

    import luxel as lx
    scene = lx.Scene(ambient=(0.2, 0.2, 0.2))
    scene.add(lx.primitives.sphere(), lx.Material(diffuse=(0.8, 0.2, 0.2), specular=1, shininess=32))
    scene.add_light(lx.PointLight(position=(3, 4, 5), intensity=(1, 1, 1), d0=1.0))
    frame = lx.render(scene, lx.Camera(eye=(0, 0, 4)), width=640, height=480, shading="phong")
    frame.save("out.png")
"""

from ._jitcache import invalidate_stale_kernels

invalidate_stale_kernels()  # before any kernel runs: Numba loads cached code lazily

from . import transforms  # noqa: E402
from .errors import LuxelError  # noqa: E402
from .geometry import Mesh, primitives  # noqa: E402
from .image import Frame  # noqa: E402
from .render import render  # noqa: E402
from .scene.camera import Camera, OrthographicCamera  # noqa: E402
from .scene.lights import LIGHT_TYPES, DirectionalLight, Light, PointLight, SpotLight  # noqa: E402
from .scene.materials import Material  # noqa: E402
from .scene.scene import DrawList, Node, Scene  # noqa: E402
from .shading.textures import Texture  # noqa: E402

__version__ = "0.1.0"

__all__ = [
    "Camera", "DirectionalLight", "DrawList", "Frame", "LIGHT_TYPES", "Light", "LuxelError",
    "Material", "Mesh", "Node", "OrthographicCamera", "PointLight", "Scene", "SpotLight",
    "Texture", "primitives", "render", "transforms",
]
