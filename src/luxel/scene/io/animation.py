"""The ``animation:`` section of scene files: read into a luxel.animation.Animation
(`read_animation`, for the reader) and written from one (`write_animation`, its inverse).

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

import math
import re

import numpy as np

from ... import _check
from ...animation import (DEFAULT_FPS, INTERPOLATIONS, Animation, Track, _properties,
                          properties)
from ...errors import LuxelError
from ..camera import Camera
from ..lights import Light
from ..materials import Material
from ..scene import Node


def _spec_models():
    """The pydantic models of the ``animation:`` section (built on first use, from the
    scene format's own field types, so the errors read the same)."""
    global _MODELS
    if _MODELS is not None:
        return _MODELS
    from typing import Annotated, Any, Optional

    from pydantic import BeforeValidator, Field, Strict

    from . import schema as F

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
    from .errors import _suggest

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
    from .errors import _validate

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
    from .errors import _got as got
    return got(v)


def write_animation(animation, scene, writer):
    """The ``animation:`` section of a scene file for ``animation`` (read_animation's
    inverse: read back, it gives the same tracks), its targets named as the file that
    ``writer`` (scene.io.writer) writes names them: the first camera ``camera.PROP``, the
    others ``cameras.NAME.PROP``, lights by index, materials by the names the writer gives
    them, nodes by their names; angles in degrees, each the shortest that reads back to
    the same radians. LuxelError for a track whose target the file cannot name (a node
    without a name of its own, an object the scene does not hold)."""
    from .writer import _exact_degrees, _stable_units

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
