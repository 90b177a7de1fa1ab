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
read from a file's ``animation:`` section, see below); ``scene.at(frame)`` is the scene
at a frame (0 ≤ frame < frames): a new Scene whose animated nodes, cameras, lights and
materials are new objects with the frame's values, sharing everything else (meshes,
textures, unanimated objects) with the original, which is never modified.

Scene files
-----------
::

    animation:
      frames: 120                  # frames 0..119
      fps: 30                      # default 24; what a video is encoded at
      tracks:
        - target: camera.eye       # the default camera (`cameras.NAME.eye` for a named one)
          interpolation: smooth    # linear (the default) | smooth
          keys:
            - {frame: 0, value: [0, 2, 8]}
            - {frame: 60, value: [8, 2, 0]}
        - target: nodes.bunny.rotate     # a node by its (unique) name
          axis: y                        # x | y | z | [x, y, z]; about: [x, y, z] optional
          keys: [{frame: 0, value: 0}, {frame: 119, value: 360}]    # degrees
        - target: lights[0].position     # lights by their index in `lights:`
          keys: [{frame: 0, value: [-4, 5, 4]}, {frame: 119, value: [4, 5, 4]}]
        - target: materials.red.diffuse
          keys: [{frame: 0, value: [0.8, 0.1, 0.1]}, {frame: 119, value: 0.5}]

Angles are degrees, as everywhere in scene files: ``rotate`` values and the camera's
``fovy_degrees``. Key frames must increase along a track and lie in 0..frames−1 (a key
may fall between frames). The errors are the format's: ``file:line:column: path: what``
for an unknown target (with did-you-mean), keys out of order, a key outside the frames,
a value of the wrong size, a second track for one target.
"""

import copy
import difflib
import math
import re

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


# ============================================================== scene files

def _spec_models():
    """The pydantic models of the ``animation:`` section (built on first use, from the
    scene format's own field types, so the errors read the same)."""
    global _MODELS
    if _MODELS is not None:
        return _MODELS
    from typing import Annotated, Any, Optional

    from pydantic import BeforeValidator, Field, Strict

    from .scene.io import schema as F

    class _Key(F._Spec):
        frame: F._num(ge=0)
        value: Any

    class _TrackSpec(F._Spec):
        target: F._Str
        interpolation: Optional[F._named_choice("interpolation", INTERPOLATIONS)] = None
        axis: Optional[Annotated[F._Vec3, BeforeValidator(F._axis)]] = None
        about: Optional[F._Vec3] = None
        keys: Annotated[list[_Key], F._non_empty("a list of keys")]

    class _AnimationSpec(F._Spec):
        frames: Annotated[int, Strict(), Field(ge=1)]
        fps: Optional[F._num(gt=0)] = None
        tracks: Optional[list[_TrackSpec]] = None

    _MODELS = _AnimationSpec
    return _MODELS


_MODELS = None

_FILE_PROPERTIES = {"fovy_degrees": "fovy"}     # file name -> Python property (radians)


def _resolve(doc, reader, scene, target, path):
    """(object, property, what the file calls the property) of a track's target string,
    or a located LuxelError."""
    from .scene.io.errors import _suggest

    def fail(message):
        return doc.error(path, message)

    m = re.fullmatch(r"lights\[(\d+)\]\.([^.]*)", target)
    if m:
        i = int(m.group(1))
        if i >= len(scene.lights):
            raise fail(f"unknown target {target!r}: there are {len(scene.lights)} lights "
                       f"(lights[0] to lights[{len(scene.lights) - 1}])" if scene.lights
                       else f"unknown target {target!r}: the file has no lights")
        return scene.lights[i], m.group(2), m.group(2)
    root, _, rest = target.partition(".")
    roots = ("camera", "cameras", "nodes", "lights", "materials")
    if root not in roots or not rest:
        raise fail(f"unknown target {target!r}{_suggest(root, list(roots))} (targets are "
                   f"camera.PROP, cameras.NAME.PROP, nodes.NAME.PROP, lights[I].PROP, "
                   f"materials.NAME.PROP)")
    if root == "camera":
        name, prop = None, rest
        if not scene.cameras:
            raise fail(f"unknown target {target!r}: the file has no camera (an automatic "
                       f"camera cannot be animated: add a 'camera:' section)")
        obj = next(iter(scene.cameras.values()))
    else:
        name, _, prop = rest.rpartition(".")
        if not name:
            raise fail(f"unknown target {target!r}: expected {root}.NAME.PROPERTY")
        if root == "cameras":
            table, what = scene.cameras, "camera"
        elif root == "materials":
            table, what = reader.materials, "material"
        elif root == "nodes":
            found = reader.names.get(name, [])
            if len(found) > 1:
                lines = ", ".join(str(doc.locate(q)[0].line + 1) for _, q in found)
                raise fail(f"node name {name!r} is ambiguous: {len(found)} nodes have it "
                           f"(lines {lines})")
            table = {n: reader.built[id(s[0][0])] for n, s in reader.names.items()
                     if len(s) == 1 and id(s[0][0]) in reader.built}
            what = "node"
        else:
            raise fail(f"unknown target {target!r}: lights are named by index, lights[I].PROP")
        if name not in table:
            hint = _suggest(name, list(table)) if table else f" (no {what} has a name)"
            raise fail(f"unknown target {target!r}: no {what} {name!r}{hint}")
        obj = table[name]
    file_props = [p + "_degrees" if p == "fovy" else p for p in properties(obj)]
    if prop not in file_props:
        raise fail(f"unknown target {target!r}: a {type(obj).__name__} has no animatable "
                   f"property {prop!r}{_suggest(prop, file_props)}")
    return obj, _FILE_PROPERTIES.get(prop, prop), prop


def read_animation(doc, data, reader, scene):
    """The Animation of a scene file's ``animation:`` section (``data``, plain Python),
    for the scene the file's reader (io.reader._Reader) built; located LuxelErrors."""
    from .scene.io.errors import _validate

    spec = _validate(doc, data, _spec_models(), ("animation",))
    last = spec.frames - 1
    tracks, seen = [], {}
    for i, t in enumerate(spec.tracks or []):
        path = ("animation", "tracks", i)
        obj, prop, file_prop = _resolve(doc, reader, scene, t.target, path + ("target",))
        if (id(obj), prop) in seen:
            raise doc.error(path + ("target",), f"a second track for {t.target!r} (the first "
                            f"is at line {seen[id(obj), prop]})")
        seen[id(obj), prop] = doc.locate(path + ("target",))[0].line + 1
        if prop == "rotate" and t.axis is None:
            raise doc.error(path, "missing required key 'axis' (a rotate track turns about it)")
        if prop != "rotate":
            for key in ("axis", "about"):
                if getattr(t, key) is not None:
                    raise doc.error(path + (key,), f"{key!r} belongs to rotate tracks only",
                                    key=True)
        keys = []
        for j, k in enumerate(t.keys):
            kpath = path + ("keys", j)
            if k.frame > last:
                raise doc.error(kpath + ("frame",), f"frame {k.frame:g} is outside the "
                                f"animation (frames 0 to {last})")
            if j and k.frame <= t.keys[j - 1].frame:
                raise doc.error(kpath + ("frame",), f"keys out of order: frame {k.frame:g} "
                                f"comes after frame {t.keys[j - 1].frame:g}; key frames must "
                                f"increase")
            value = k.value
            if prop in ("rotate", "fovy"):
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise doc.error(kpath + ("value",), f"expected a number (degrees) for "
                                    f"{file_prop}, got {_got(value)}")
                value = math.radians(value)
            elif isinstance(value, list) and (len(value) != 3 or not all(
                    isinstance(x, (int, float)) and not isinstance(x, bool) for x in value)):
                raise doc.error(kpath + ("value",), f"expected 3 numbers for {file_prop}, "
                                f"got {_got(value)}")
            try:
                _properties(obj)[prop](t.target, file_prop, value)
            except LuxelError as e:
                raise doc.error(kpath + ("value",), str(e).removeprefix(f"{t.target}: ")) \
                    from None
            keys.append((k.frame, value))
        try:
            tracks.append(Track(obj, prop, keys, t.interpolation or "linear", t.axis, t.about,
                                label=t.target))
        except LuxelError as e:
            raise doc.error(path, str(e)) from None
    return Animation(spec.frames, spec.fps if spec.fps is not None else DEFAULT_FPS, tracks)


def _got(v):
    from .scene.io.errors import _got as got
    return got(v)


def write_animation(animation, scene, writer):
    """The ``animation:`` section of a scene file for ``animation`` (read_animation's
    inverse: read back, it gives the same tracks), its targets named as the file that
    ``writer`` (scene.io.writer) writes names them: the first camera ``camera.PROP``, the
    others ``cameras.NAME.PROP``, lights by index, materials by the names the writer gives
    them, nodes by their names; angles in degrees, each the shortest that reads back to
    the same radians. LuxelError for a track whose target the file cannot name (a node
    without a name of its own, an object the scene does not hold)."""
    from .scene.io.writer import _exact_degrees, _stable_units

    def unit(v):           # a unit vector that the reader's renormalisation keeps exact
        return _stable_units(v, lambda w: np.array(
            [_check.unit("", "", row) for row in w]))[0].tolist()

    tracks = []
    for i, track in enumerate(animation.tracks):
        entry = {"target": f"{_target_path(track, scene, writer, i)}."
                           f"{'fovy_degrees' if track.prop == 'fovy' else track.prop}"}
        if track.interpolation != "linear":
            entry["interpolation"] = track.interpolation
        if track.axis is not None:
            entry["axis"] = unit(track.axis)
        if track.about is not None:
            entry["about"] = track.about.tolist()
        keys = []
        for frame, value in zip(track.frames.tolist(), track.values):
            if track.prop in ("rotate", "fovy"):
                value = _exact_degrees(float(value[0]))
            elif track.prop == "direction":
                value = unit(value)
            else:
                value = value.tolist() if len(value) > 1 else float(value[0])
            keys.append({"frame": int(frame) if frame.is_integer() else frame, "value": value})
        entry["keys"] = keys
        tracks.append(entry)
    section = {"frames": animation.frames, "fps": animation.fps}
    if tracks:
        section["tracks"] = tracks
    return section


def _target_path(track, scene, writer, i):
    obj, where = track.target, f"Scene.to_file: animation.tracks[{i}] ({track.label})"
    if isinstance(obj, Camera):
        names = [name for name, cam in scene.cameras.items() if cam is obj]
        if names:
            return "camera" if names[0] == next(iter(scene.cameras)) else f"cameras.{names[0]}"
    elif isinstance(obj, Light):
        found = [k for k, light in enumerate(scene.lights) if light is obj]
        if found:
            return f"lights[{found[0]}]"
    elif isinstance(obj, Material):
        return f"materials.{writer.material(obj)}"
    elif isinstance(obj, Node) and id(obj) in writer.written:
        if obj.name is None or writer.name_counts.get(str(obj.name)) != 1:
            raise LuxelError(f"{where}: a file names an animated node by its name, and this "
                             f"node has {'none' if obj.name is None else 'one another has'}")
        return f"nodes.{obj.name}"
    raise LuxelError(f"{where}: the animated {type(obj).__name__} is not in the scene")
