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

import gc as _gc
import os as _os
import signal as _signal
import sys as _sys


def _stop_while_importing(signum, frame):
    """SIGINT while the ``luxel`` program imports numpy, Numba and its kernels: nothing is
    made yet, so exit 130 at once, as a stop later does, without the traceback of a
    KeyboardInterrupt raised somewhere in numpy's import."""
    _os.write(2, b"luxel: interrupted\n")
    _os._exit(128 + signum)


_stop_while_importing.replaces = _signal.default_int_handler  # for luxel.stopping.install

# Only for the luxel program (its script, or ``python -m luxel``, which imports this package
# while sys.argv[0] is still "-m"), and only over Python's own handler, until
# luxel.stopping's handlers take over as its command starts.
_program = _sys.argv[:1] == ["-m"] or _os.path.basename(_sys.argv[0] if _sys.argv else "") == "luxel"
_quiet = _program and _signal.getsignal(_signal.SIGINT) is _signal.default_int_handler
if _quiet:
    _signal.signal(_signal.SIGINT, _stop_while_importing)

from ._numba.jitcache import invalidate_stale_kernels  # noqa: E402

invalidate_stale_kernels()  # before any kernel runs: Numba loads cached code lazily

# Importing numpy, Numba and luxel's kernels makes a few hundred thousand objects that
# all live on, so the cyclic garbage collector's passes over them while they are being
# made are wasted start-up time: it is paused for these imports (as Mercurial's
# util.nogc does around bulk allocation) and restored as it was.
_collecting = _gc.isenabled()
_gc.disable()
try:
    from . import data, transforms
    from .errors import LuxelError
    from .explain import Explanation, LightTerms, explain
    from .geometry import Mesh, primitives
    from .image import Frame
    from .render import render, render_bands
    from .scene.camera import Camera, OrthographicCamera
    from .scene.lights import (LIGHT_TYPES, AreaLight, DirectionalLight, Light, PointLight,
                               SpotLight)
    from .scene.materials import Material
    from .scene.scene import DrawList, Node, Scene
    from .animation import Animation, Track
    from .shading.textures import Texture
finally:
    if _collecting:
        _gc.enable()
    del _collecting, _program, _quiet

__version__ = "0.1.0"


def show(scene, camera=None, width=640, height=480, **render_options):
    """The interactive viewer in a Jupyter notebook (luxel.view.widget.show): a live
    widget with the controls of ``luxel view``, or a still image and a hint without
    anywidget."""
    from .view.widget import show as show_widget  # starlette etc. load only when asked

    return show_widget(scene, camera, width, height, **render_options)


__all__ = [
    "Animation", "AreaLight", "Camera", "DirectionalLight", "DrawList", "Explanation", "Frame", "LIGHT_TYPES",
    "Light", "LightTerms", "LuxelError", "Material", "Mesh", "Node", "OrthographicCamera",
    "PointLight", "Scene", "SpotLight", "Texture", "Track", "data", "explain", "primitives",
    "render", "render_bands", "show", "transforms",
]
