"""Which camera a scene is seen through: one of its own (`pick_camera`), or for a scene with
none the automatic camera `luxel render` makes (`auto_camera`), which frames the world
bounding box of everything drawn (`world_bounds`)."""

import difflib
import math

import numpy as np

from ..errors import LuxelError
from .camera import Camera
from ..transforms import transform_points

#: The field of view and viewing direction of the camera `auto_camera` makes for a scene
#: file with no camera: from the front (+z), a little to the right and above.
AUTO_FOVY_DEGREES = 40.0
AUTO_DIRECTION = (0.45, 0.5, 1.0)


def world_bounds(drawn):
    """(min, max) of every vertex of ``drawn`` — (node, world matrix, ...) tuples of nodes
    with a mesh, as `Scene.nodes` gives them — in world space; None when nothing is drawn."""
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for node, M, *_ in drawn:
        p = transform_points(M, node.mesh.positions)
        lo = np.minimum(lo, p.min(axis=0))
        hi = np.maximum(hi, p.max(axis=0))
    return None if not drawn else (lo, hi)


def auto_camera(scene):
    """The camera ``luxel render`` uses for a scene file that has none: a perspective
    camera (fovy AUTO_FOVY_DEGREES) looking at the centre of the scene's world bounding
    box from the front, a little right and above (AUTO_DIRECTION), far enough away that
    the box's bounding sphere fits the picture's height. None when nothing is drawn."""
    bounds = world_bounds(scene.nodes())
    if bounds is None:
        return None
    lo, hi = bounds
    centre = (lo + hi) / 2
    radius = float(np.linalg.norm(hi - lo)) / 2
    if not radius > 0:
        radius = 1.0
    fovy = math.radians(AUTO_FOVY_DEGREES)
    distance = 1.1 * radius / math.sin(fovy / 2)
    direction = np.asarray(AUTO_DIRECTION, dtype=float)
    eye = centre + distance * direction / np.linalg.norm(direction)
    near = max(distance - 1.5 * radius, distance * 1e-3)
    return Camera(eye=eye, target=centre, up=(0, 1, 0), fovy=fovy, near=near,
                  far=distance + 2 * radius)


def pick_camera(scene, label, name=None):
    """(name, camera): ``scene.cameras[name]``, by default the first one; for a scene
    with no camera, ("auto", auto_camera(scene)). LuxelError when `name` is unknown (with
    the available names and a did-you-mean), or when there is no camera and nothing to
    frame."""
    cameras = scene.cameras
    if name is not None:
        if name in cameras:
            return name, cameras[name]
        if not cameras:
            raise LuxelError(f"{label}: no camera {name!r}: the file defines no cameras "
                             f"(without --camera, luxel frames the whole scene)")
        names = list(cameras)
        match = difflib.get_close_matches(name, names, n=1, cutoff=0.6)
        hint = f"; did you mean {match[0]!r}?" if match else ""
        raise LuxelError(f"{label}: no camera {name!r}{hint} (cameras in the file: "
                         f"{', '.join(names)})")
    if cameras:
        first = next(iter(cameras))
        return first, cameras[first]
    camera = auto_camera(scene)
    if camera is None:
        raise LuxelError(f"{label}: no camera, and no meshes to frame one around "
                         f"(add a 'camera:' section)")
    return "auto", camera
