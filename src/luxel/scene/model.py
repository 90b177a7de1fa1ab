"""A mesh file as a whole scene, with its own materials: `Scene.load_model(path)`.

What a quick-look viewer does with a model file (``luxel render model.glb``, ``luxel info
model.obj``): each geometry of the file (an OBJ group by material, a glTF primitive) is one
node, in the file's world space, with a luxel `Material` made from the file's own:

- OBJ's MTL: ``Kd`` is the diffuse colour (ka follows kd, as in every luxel material),
  ``Ks`` the specular colour, ``Ns`` the shininess, ``map_Kd`` the texture (its image file,
  relative to the MTL, through `Texture.load`); the texel multiplies Kd, as the MTL format
  says. Keys the MTL leaves out keep `Material`'s defaults. Other keys (Ka, Ke, d, illum,
  bump maps) are not used.
- glTF's ``pbrMetallicRoughness``: ``baseColorFactor`` is the diffuse colour and
  ``baseColorTexture`` the texture (trimesh holds the factor as 8-bit RGBA, so it is read
  to 1/255). Metallic, roughness and the other maps are not used; the surface gets no
  highlight.
- A geometry without a material (PLY, STL, OFF; an OBJ without MTL) gets ``Material()``.

Geometries that share a material share one luxel Material. The scene gets a default pair
of directional lights, a key from the upper left front and a dimmer fill from the right
(`KEY_AND_FILL`), and no camera: ``luxel render`` and ``luxel info`` use their automatic
one (`luxel.scene.framing.auto_camera`), which frames the scene's bounding box.
"""

import numpy as np

from ..errors import LuxelError
from ..shading.textures import Texture, _pillow_to_array
from .lights import DirectionalLight
from .materials import Material

__all__ = ["KEY_AND_FILL", "load_model"]

#: The lights a model gets: (direction of travel, intensity). The key comes from the upper
#: left front (where the automatic camera is), the fill, dimmer, from the right.
KEY_AND_FILL = (((0.6, -0.8, -0.7), (0.85, 0.85, 0.85)),
                ((-1.0, -0.2, -0.5), (0.35, 0.35, 0.35)))
#: The ambient intensity of a model's scene (Ia, eq. 20).
AMBIENT = (0.15, 0.15, 0.15)


def load_model(path, scene_type):
    """A `scene_type` (Scene) holding the mesh file at `path` with its own materials, and
    the KEY_AND_FILL lights; see the module docstring. LuxelError (one line, starting with
    the path) for any problem with the file."""
    from ..geometry.io import load_parts

    label, file, parts = load_parts(path, materials=True)
    scene = scene_type(ambient=AMBIENT)
    for direction, intensity in KEY_AND_FILL:
        scene.add_light(DirectionalLight(direction=direction, intensity=intensity))
    made = {}                                 # id(trimesh material) -> luxel Material
    for node, mesh, geometry in parts:
        source = getattr(getattr(geometry, "visual", None), "material", None)
        if source is None:
            material = None
        elif id(source) in made:
            material = made[id(source)]
        else:
            try:
                material = made[id(source)] = _material(source, file)
            except LuxelError as e:
                raise LuxelError(f"{label}: material {getattr(source, 'name', None)!r}: "
                                 f"{e}") from None
        mesh.name = node
        mesh.source = None                    # one part of the file, not the file
        scene.add(mesh, material, name=node)
    return scene


def _material(source, file):
    """A luxel Material for a trimesh SimpleMaterial (OBJ's MTL) or PBRMaterial (glTF)."""
    kwargs = {}
    if hasattr(source, "baseColorFactor") or hasattr(source, "baseColorTexture"):
        factor = getattr(source, "baseColorFactor", None)
        if factor is not None:
            kwargs["diffuse"] = np.asarray(factor, dtype=np.float64)[:3] / 255.0
        image = getattr(source, "baseColorTexture", None)
    else:
        mtl = getattr(source, "kwargs", None) or {}           # the MTL's own numbers
        for key, name in (("kd", "diffuse"), ("ks", "specular")):
            if key in mtl:
                kwargs[name] = mtl[key]
        if "ns" in mtl:
            kwargs["shininess"] = mtl["ns"]
        image = getattr(source, "image", None)
    if image is not None:
        kwargs["texture"] = _texture(image, file, getattr(source, "name", None))
    return Material(**kwargs)


def _texture(image, file, name):
    """A Texture from a material's PIL image: read again from its file when the MTL names
    one that exists (so the Texture's source is that file), else from the image itself."""
    named = (getattr(image, "info", None) or {}).get("file_path")
    if named:
        path = file.parent / named
        if path.is_file():
            return Texture.load(path)
    image.load()
    return Texture(_pillow_to_array(image), name=name or "texture")
