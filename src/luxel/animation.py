"""Animation: keyframed tracks over a scene, and the scene at a frame.

A ``Track`` animates one property of one object of a scene through keys (frame, value):

    ======================================  =========================================
    object                                  properties (value)
    ======================================  =========================================
    Node                                    translate (3), rotate (an angle in
                                            radians, about the track's ``axis``),
                                            scale (3, or one number)
    Camera / OrthographicCamera             eye, target, up (3); fovy (radians) /
                                            height
    PointLight, SpotLight, DirectionalLight position, direction (3, as the light
                                            has them), intensity (a colour)
    Material                                ambient, diffuse, specular, emission
                                            (colours), shininess
    ======================================  =========================================

Between keys a value is interpolated ``linear``-ly or ``smooth``-ly: a cubic Hermite
spline whose tangents are Catmull-Rom's, m_k = (p_{k+1} − p_{k−1}) / (t_{k+1} − t_{k−1})
(non-uniform keys: slopes per frame), and at the two ends the slope of the parabola
through the three end keys (``hermite_tangents``).
Before the first key a track holds its first value, after the last its last. Vectors
and colours are interpolated per component (a camera's ``up`` too; Camera refuses an
up that ends parallel to the view).

**Rotations** are angles about the track's fixed axis, interpolated as numbers — not by
quaternion slerp — so a track may turn a node through any number of turns (0 → 720°
spins twice; slerp would see no motion) and ``smooth`` eases the angle.

A node's animated transform acts **after** its own transforms (in its parent's space):
M(f) = T(translate(f)) · R(axis, rotate(f), about) · S(scale(f)) · M_node, with
translate 0, rotate 0, scale 1 for a channel that has no track.

``Animation(frames, fps, tracks)`` holds the tracks of a scene (``scene.animation``,
read from a file's ``animation:`` section: luxel.scene.io.animation); ``scene.at(frame)`` is the scene
at a frame (0 ≤ frame < frames): a new Scene whose animated nodes, cameras, lights and
materials are new objects with the frame's values, sharing everything else (meshes,
textures, unanimated objects) with the original, which is never modified.
"""

import copy
import difflib
import math

import numpy as np

from . import _check
from . import transforms as T
from .errors import LuxelError
from .scene.camera import Camera, OrthographicCamera
from .scene.lights import DirectionalLight, Light, PointLight, SpotLight
from .scene.materials import Material
from .scene.scene import Node, Scene

__all__ = ["Animation", "Track", "INTERPOLATIONS", "scene_at", "render_frame"]

INTERPOLATIONS = ("linear", "smooth")
DEFAULT_FPS = 24.0


# ============================================================== what can be animated

def _vector(owner, name, v):
    return _check.vector(owner, name, v)


def _factors(owner, name, v):
    f = _check.vector(owner, name, (v, v, v) if np.ndim(v) == 0 else v)
    if not np.all(f):
        raise LuxelError(f"{owner}: {name} factors must be non-zero, got {v!r}")
    return f


def _angle(owner, name, v):
    return _check.number(owner, name, v)


def _fovy(owner, name, v):
    return _check.number(owner, name, v, low=0.0, high=math.pi, low_open=True, high_open=True)


def _positive(owner, name, v):
    return _check.number(owner, name, v, low=0.0, low_open=True)


def _shininess(owner, name, v):
    return _check.number(owner, name, v, low=0.0)


def _properties(obj):
    """{property: check(owner, name, value) -> the value as the object stores it} for
    what ``obj`` can animate; None for an object of no animatable type."""
    if isinstance(obj, Node):
        return {"translate": _vector, "rotate": _angle, "scale": _factors}
    if isinstance(obj, OrthographicCamera):
        return {"eye": _vector, "target": _vector, "up": _vector, "height": _positive}
    if isinstance(obj, Camera):
        return {"eye": _vector, "target": _vector, "up": _vector, "fovy": _fovy}
    if isinstance(obj, Light):
        props = {"intensity": _check.colour}
        if isinstance(obj, PointLight):            # and SpotLight
            props["position"] = _vector
        if isinstance(obj, (DirectionalLight, SpotLight)):
            props["direction"] = _check.unit
        return props
    if isinstance(obj, Material):
        return {"ambient": _check.colour, "diffuse": _check.colour, "specular": _check.colour,
                "emission": _check.colour, "shininess": _shininess}
    return None


def properties(obj):
    """The names of the properties a Track can animate on ``obj`` (empty when none)."""
    return tuple(_properties(obj) or ())


# ============================================================== tracks

def hermite_tangents(frames, values):
    """The tangents (slopes per frame) of keys at ``frames`` (K,) with ``values`` (K, D):
    Catmull-Rom's central differences inside; at the two ends the slope of the parabola
    through the three end keys (second-order accurate, as the central difference is: an
    orbit keyed on a circle stays round to its ends), the chord for two keys, zero for one."""
    m = np.zeros_like(values)
    if len(frames) == 2:
        m[:] = (values[1] - values[0]) / (frames[1] - frames[0])
    elif len(frames) > 2:
        m[1:-1] = (values[2:] - values[:-2]) / (frames[2:] - frames[:-2])[:, None]
        for end, (a, b, c) in ((0, (0, 1, 2)), (-1, (-1, -2, -3))):
            h1, h2 = frames[b] - frames[a], frames[c] - frames[b]     # signed: the same
            m[end] = (-(2 * h1 + h2) / (h1 * (h1 + h2)) * values[a]   # formula at both ends
                      + (h1 + h2) / (h1 * h2) * values[b] - h1 / (h2 * (h1 + h2)) * values[c])
    return m


def interpolate(frames, values, frame, smooth=False, tangents=None):
    """The value (D,) at ``frame`` of keys (frames (K,) increasing, values (K, D)): held
    before the first key and after the last, linear or cubic Hermite between (the
    tangents default to hermite_tangents). At a key it is exactly the key's value."""
    if frame <= frames[0]:
        return values[0].copy()
    if frame >= frames[-1]:
        return values[-1].copy()
    i = int(np.searchsorted(frames, frame, side="right")) - 1
    t0, t1 = frames[i], frames[i + 1]
    s = (frame - t0) / (t1 - t0)
    p0, p1 = values[i], values[i + 1]
    if not smooth:
        return (1.0 - s) * p0 + s * p1
    m = hermite_tangents(frames, values) if tangents is None else tangents
    s2, s3 = s * s, s * s * s
    h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, 3 * s2 - 2 * s3, s3 - s2
    dt = t1 - t0
    return h00 * p0 + h10 * dt * m[i] + h01 * p1 + h11 * dt * m[i + 1]


class Track:
    """One animated property: ``target`` (a Node, Camera, light or Material of the scene),
    ``prop`` (a name from ``properties(target)``), ``keys`` [(frame, value), ...] with
    frames increasing (values as the property takes them: radians for ``rotate`` and
    ``fovy``), ``interpolation`` "linear" | "smooth"; a ``rotate`` track needs ``axis``
    (3,) and may give ``about`` (3,), the point the axis passes through. ``label`` names
    the track in error messages (a scene file gives its target string)."""

    def __init__(self, target, prop, keys, interpolation="linear", axis=None, about=None,
                 label=None):
        checks = _properties(target)
        if checks is None:
            raise LuxelError(f"Track: cannot animate a {type(target).__name__} (a Node, "
                             f"Camera, light or Material can be)")
        self.label = label or f"{type(target).__name__}.{prop}"
        owner = f"Track({self.label})"
        if prop not in checks:
            match = difflib.get_close_matches(str(prop), list(checks), n=1, cutoff=0.6)
            hint = f"; did you mean {match[0]!r}?" if match else ""
            raise LuxelError(f"{owner}: a {type(target).__name__} has no animatable property "
                             f"{prop!r}{hint} (it has: {', '.join(checks)})")
        if not isinstance(interpolation, str) or interpolation not in INTERPOLATIONS:
            raise LuxelError(f"{owner}: unknown interpolation {interpolation!r}; choose one "
                             f"of {', '.join(INTERPOLATIONS)}")
        self.target, self.prop, self.interpolation = target, prop, interpolation
        self.check = checks[prop]
        if prop == "rotate":
            if axis is None:
                raise LuxelError(f"{owner}: a rotate track needs an axis")
            self.axis = _check.unit(owner, "axis", axis)
            self.about = None if about is None else _check.vector(owner, "about", about)
        elif axis is not None or about is not None:
            raise LuxelError(f"{owner}: axis and about belong to rotate tracks only")
        else:
            self.axis = self.about = None
        keys = list(keys)
        if not keys:
            raise LuxelError(f"{owner}: a track needs at least one key")
        frames, values = [], []
        for j, key in enumerate(keys):
            try:
                frame, value = key
            except (TypeError, ValueError):
                raise LuxelError(f"{owner}: keys[{j}] must be a pair (frame, value), "
                                 f"got {key!r}") from None
            frame = _check.number(owner, f"keys[{j}] frame", frame, low=0.0)
            if frames and frame <= frames[-1]:
                raise LuxelError(f"{owner}: keys out of order: keys[{j}] is at frame "
                                 f"{frame:g}, not after frame {frames[-1]:g}")
            frames.append(frame)
            values.append(np.atleast_1d(np.asarray(self.check(owner, f"keys[{j}] value", value),
                                                   dtype=np.float64)))
        self.frames = np.array(frames)
        self.values = np.stack(values)
        self.tangents = hermite_tangents(self.frames, self.values)

    def value(self, frame):
        """The property's value at ``frame`` (checked as the property's constructor would)."""
        v = interpolate(self.frames, self.values, float(frame),
                        self.interpolation == "smooth", self.tangents)
        return self.check(f"Track({self.label}) at frame {frame}", self.prop,
                          v[0] if len(v) == 1 else v)

    def __repr__(self):
        return (f"Track({self.label}, {len(self.frames)} keys, frames {self.frames[0]:g}.."
                f"{self.frames[-1]:g}, {self.interpolation})")


class Animation:
    """``frames`` (frames 0..frames−1), ``fps`` (frames per second, for video) and the
    ``tracks``; every key must lie in the frames, and no two tracks may animate the same
    property of the same object."""

    def __init__(self, frames, fps=DEFAULT_FPS, tracks=()):
        if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 1:
            raise LuxelError(f"Animation: frames must be a whole number >= 1, got {frames!r}")
        self.frames = int(frames)
        self.fps = _check.number("Animation", "fps", fps, low=0.0, low_open=True)
        self.tracks = list(tracks)
        seen = {}
        for i, track in enumerate(self.tracks):
            if not isinstance(track, Track):
                raise LuxelError(f"Animation: tracks[{i}] must be a Track, "
                                 f"got {type(track).__name__}")
            last = track.frames[-1]
            if last > self.frames - 1:
                raise LuxelError(f"Animation: tracks[{i}] ({track.label}) has a key at frame "
                                 f"{last:g}, outside the animation's frames 0 to "
                                 f"{self.frames - 1}")
            key = (id(track.target), track.prop)
            if key in seen:
                raise LuxelError(f"Animation: tracks[{i}] animates {track.label} again "
                                 f"(tracks[{seen[key]}] does already)")
            seen[key] = i

    def check_frame(self, frame, owner="Scene.at"):
        """``frame`` as an int, or LuxelError when it is no frame of this animation."""
        return check_frame(frame, self.frames, owner)

    def __repr__(self):
        return f"Animation({self.frames} frames at {self.fps:g} fps, {len(self.tracks)} tracks)"


def check_frame(frame, frames, owner="Scene.at"):
    if isinstance(frame, bool) or not isinstance(frame, (int, np.integer)):
        raise LuxelError(f"{owner}: the frame must be a whole number, got {frame!r}")
    if not 0 <= frame < frames:
        span = "only frame 0 (the scene has no animation)" if frames == 1 else \
            f"frames 0 to {frames - 1}"
        raise LuxelError(f"{owner}: frame {frame} is outside the animation ({span})")
    return int(frame)


# ============================================================== the scene at a frame

def _node_matrix(values, tracks):
    """T(translate) R(rotate) S(scale) of one node's channel values at a frame."""
    M = np.eye(4)
    if "scale" in values:
        M = T.scale(*values["scale"])
    if "rotate" in values:
        track = tracks["rotate"]
        M = T.rotate(values["rotate"], track.axis, about=track.about) @ M
    if "translate" in values:
        M = T.translate(*values["translate"]) @ M
    return M


def scene_at(scene, frame):
    """``scene`` at ``frame`` (see the module docstring); ``Scene.at`` calls this."""
    animation = getattr(scene, "animation", None)
    frame = check_frame(frame, animation.frames if animation else 1)
    values, tracks = {}, {}                        # id(object) -> {property: value / track}
    for track in animation.tracks if animation else ():
        values.setdefault(id(track.target), {})[track.prop] = track.value(frame)
        tracks.setdefault(id(track.target), {})[track.prop] = track
    replaced = {}

    def animated(obj):
        """obj, or a copy of it with this frame's values (made once per object)."""
        if obj is None or id(obj) not in values:
            return obj
        if id(obj) not in replaced:
            new = copy.copy(obj)
            own = values[id(obj)]
            if isinstance(obj, Material) and obj.ambient is obj.diffuse and "ambient" not in own:
                own = {**own, "ambient": own.get("diffuse", obj.diffuse)}   # ka follows kd
            for prop, value in own.items():
                setattr(new, prop, value)
            if isinstance(new, Camera):
                try:
                    new.view_matrix()
                except LuxelError as e:
                    raise LuxelError(f"Scene.at({frame}): the camera: {e}") from None
            replaced[id(obj)] = new
        return replaced[id(obj)]

    copies = {}

    def node(n):
        if id(n) in copies:                        # shared (instanced) nodes stay shared
            return copies[id(n)]
        new = copy.copy(n)
        copies[id(n)] = new
        new.material = animated(n.material)
        if id(n) in values:
            new.transform = _node_matrix(values[id(n)], tracks[id(n)]) @ n.transform
        new.children = [node(c) for c in n.children]
        return new

    out = copy.copy(scene)            # shares the meshes and flatten's caches (replaced, not
    out.root = node(scene.root)       # mutated, when they change)
    out.lights = [animated(light) for light in scene.lights]
    out.cameras = {name: animated(cam) for name, cam in scene.cameras.items()}
    return out


def render_frame(scene, frame, camera=None, label="scene", srgb=False, **options):
    """uint8 (H, W, 3) pixels of ``scene.at(frame)`` (frame None: ``scene`` itself)
    through its camera named ``camera`` (default: the first, or the automatic framing of a
    scene without one, as ``luxel render`` picks it); ``options`` are ``lx.render``'s (with
    rows=(first, end): those rows only). ``luxel render --frame``, ``luxel animate`` and
    the Dask workers all render frames (and bands of a still) through this function."""
    from .scene.framing import pick_camera
    from .render import render

    at = scene if frame is None else scene.at(frame)
    _, cam = pick_camera(at, label, camera)
    return render(at, cam, **options).to_uint8(srgb)
