"""The scene format's old module name: `luxel.scene.io` is the scene-file package (its
docstring is the format's description, repeated here)."""

from . import io as _io
from .io import (MAX_NESTING, MAX_SCENE_BYTES, MAX_VERTEX_INDEX, load_scene,  # noqa: F401
                 max_scene_bytes, save_scene)
from .io.arrays import _Arrays  # noqa: F401
from .io.schema import _SceneSpec  # noqa: F401

__doc__ = _io.__doc__            # what `luxel.scene.files` documented: the format
__all__ = ["load_scene", "save_scene"]
