"""One viewer's state and frames: the orbiting camera, the render options, the lights and
materials as edited, and the worker thread that renders the newest request.

The viewer calls only luxel's public API (``lx.render``, ``lx.explain``, ``Scene``), so
what it shows is what the library computes for the same camera and options. A session
works on its own copy of the scene (meshes and textures shared, read-only): editing a
light or a material in the page never changes the caller's scene.

``FrameLoop`` is the one place that decides what to render and when, for the web page
and the notebook widget alike: every incoming message lands in an inbox; the worker
applies all of them, then renders once (so a burst of drag events costs one frame), and
a newer message cancels the frame in progress — between the ray tracer's preview and its
full frame, and between its row bands through ``lx.render``'s ``progress`` callback. At
most ``MAX_IN_FLIGHT`` frames wait for the client's ``ack``, so frames never queue up
behind a slow client. While the camera moves frames go as JPEG; once it rests (a
``rest`` message, or ``REST_SECONDS`` without a move) the same pixels go again as PNG.
"""

import copy
import io
import logging
import threading
import time

import numpy as np
from PIL import Image

import luxel as lx

from . import protocol as P
# the orbiting camera, by the names it had here
from .orbit import (ORBIT_RADIANS_PER_PIXEL, PITCH_LIMIT, ZOOM_PER_WHEEL,  # noqa: F401
                    OrbitCamera, _rotate, _unit, camera_from, describe_camera)

log = logging.getLogger("luxel.view")

REST_SECONDS = 0.25              # no move for this long: the camera rests (PNG)
PREVIEW_DIVISOR = 4              # the ray tracer's preview is 1/4 of the size each way
MAX_IN_FLIGHT = 2                # frames sent but not yet drawn by the client
ACK_TIMEOUT = 2.0                # a frame not acknowledged by then no longer holds others back
JPEG_QUALITY = 85
PNG_COMPRESS_LEVEL = 1           # lossless either way; level 1 is the quickest to encode

#: Only one render at a time in the process: Numba's parallel kernels (and luxel's buffer
#: pool) are not meant to be entered by two threads at once.
RENDER_LOCK = threading.Lock()

#: The terms ``lx.explain`` separates, as the term control lists them (plus one per light).
EXPLAIN_TERMS = ("ambient", "diffuse", "specular", "emission")


class Cancelled(Exception):
    """A newer request arrived while this frame was being rendered."""


def _private_copy(scene):
    """A deep copy of ``scene`` whose meshes and textures are the original's (read-only),
    and so are the geometry ``Scene.flatten`` cached: its arrays are read-only too, and a
    copy would be writeable, which Numba types differently (every kernel would compile
    again for the copy)."""
    memo = {id(cache): cache for cache in (scene._geometry, scene._packed_textures)
            if cache is not None}
    for node, _, material in scene.root.walk():
        if node.mesh is not None:
            memo[id(node.mesh)] = node.mesh
        for m in (node.material, material):
            if m is not None and m.texture is not None:
                memo[id(m.texture)] = m.texture
    return copy.deepcopy(scene, memo)


def _default_camera(scene):
    from ..scene.framing import pick_camera  # the file's first camera, or `luxel render`'s automatic one
    return pick_camera(scene, "view")[1]


def _colour_list(c):
    return [float(x) for x in c]


class Session:
    """What one viewer shows: a private copy of the scene, the camera, the options.

    ``render_options`` are lx.render's: renderer, shading, specular, cull_backfaces,
    samples (the rasterizer's multisampling or the ray tracer's samples per pixel), edges
    (the rasterizer's), shadows, max_depth, fresnel (the ray tracer's).
    """

    def __init__(self, scene, camera=None, width=640, height=480, renderer="raster",
                 shading="phong", specular="phong", cull_backfaces=True, samples=1,
                 shadows=True, max_depth=5, fresnel=False, edges=False):
        if not isinstance(scene, lx.Scene):
            raise lx.LuxelError(f"view: scene must be a luxel Scene, got {type(scene).__name__}")
        for name, value in (("width", width), ("height", height)):
            if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 4096:
                raise lx.LuxelError(f"view: {name} must be a whole number of pixels from 1 to "
                                    f"4096, got {value!r}")
        self.scene = _private_copy(scene)
        self.width, self.height = width, height
        self.lights = list(self.scene.lights)
        self.light_on = [True] * len(self.lights)
        self.materials = []  # [(label, Material)], in drawing order, each once
        for node, _, material in self.scene.nodes():
            if all(material is not m for _, m in self.materials):
                self.materials.append((node.name or f"node {len(self.materials)}", material))
        draw = self.scene.flatten()
        self.triangles = len(draw.faces)
        if len(draw.positions):
            lo, hi = draw.positions.min(axis=0), draw.positions.max(axis=0)
        else:
            lo = hi = np.zeros(3)
        radius = float(np.linalg.norm(hi - lo)) / 2 or 1.0
        camera = camera if camera is not None else _default_camera(self.scene)
        if not isinstance(camera, lx.Camera):
            raise lx.LuxelError(f"view: camera must be a luxel Camera, got {type(camera).__name__}")
        self.orbit = OrbitCamera(camera, (lo + hi) / 2, radius)
        self.options = {"renderer": renderer, "shading": shading, "specular": specular,
                        "cull": bool(cull_backfaces), "term": "combined", "samples": samples,
                        "shadows": bool(shadows), "edges": bool(edges)}
        self.max_depth, self.fresnel = max_depth, fresnel
        # Fail now, with lx.render's own message, on an option it would refuse.
        try:
            self._set_options(P.Options(type="options", **{k: v for k, v in self.options.items()
                                                           if k != "term"}))
        except Exception as exc:  # noqa: BLE001 - pydantic's error or ours, as one line
            raise lx.LuxelError(f"view: {str(exc).splitlines()[-1].strip()}") from None

    @property
    def terms(self):
        """What the term control offers: the whole picture and, once lx.explain exists,
        each term of eq. (26) and each light alone."""
        if not hasattr(lx, "explain"):
            return ["combined"]
        return ["combined", *EXPLAIN_TERMS] + [f"light {i}" for i in range(len(self.lights))]

    def apply(self, message):
        """Apply one protocol message; True when the picture changes. ProtocolError for
        a message that cannot apply to this scene (an index or a term it does not have)."""
        o = self.orbit
        if isinstance(message, P.Orbit):
            o.orbit(message.dx, message.dy)
        elif isinstance(message, P.Pan):
            o.pan(message.dx, message.dy, self.height)
        elif isinstance(message, P.Zoom):
            o.zoom(message.delta)
        elif isinstance(message, P.Reframe):
            o.reframe()
        elif isinstance(message, P.SetCamera):
            try:
                o.set(message.eye, message.target, message.up)
            except lx.LuxelError as exc:
                raise P.ProtocolError(f"'camera' message: {exc}") from None
        elif isinstance(message, P.Options):
            self._set_options(message)
        elif isinstance(message, P.SetLight):
            self._edit_light(message)
        elif isinstance(message, P.SetMaterial):
            self._edit_material(message)
        else:
            return False
        return True

    def _set_options(self, message):
        changes = message.model_dump(exclude_none=True, exclude={"type"})
        if "term" in changes and changes["term"] not in self.terms:
            raise P.ProtocolError(f"'options' message: term: unknown term "
                                  f"{changes['term']!r}; one of {', '.join(self.terms)}")
        renderer = changes.get("renderer", self.options["renderer"])
        allowed = P.SAMPLES[renderer]
        if changes.get("samples", 1) not in allowed:
            raise P.ProtocolError(f"'options' message: samples: {changes['samples']} is not one "
                                  f"of {', '.join(map(str, allowed))} for the {renderer} renderer")
        if self.options.get("samples", 1) not in allowed and "samples" not in changes:
            changes["samples"] = 1  # another renderer: its own choices
        self.options.update(changes)

    def _edit_light(self, m):
        if m.index >= len(self.lights):
            raise P.ProtocolError(f"'light' message: index: no light {m.index}; the scene has "
                                  f"{len(self.lights)}")
        light = copy.copy(self.lights[m.index])  # a new object: a frame in progress keeps its own
        if m.position is not None:
            if not hasattr(light, "position"):
                raise P.ProtocolError(f"'light' message: position: light {m.index} is "
                                      f"directional; give its direction")
            light.position = np.array(m.position, dtype=float)
        if m.direction is not None:
            if not hasattr(light, "direction"):
                raise P.ProtocolError(f"'light' message: direction: light {m.index} is a point "
                                      f"light; give its position")
            d = np.array(m.direction, dtype=float)
            if not np.linalg.norm(d) > 0:
                raise P.ProtocolError("'light' message: direction: must not be the zero vector")
            light.direction = d / np.linalg.norm(d)
        if m.on is not None:
            self.light_on[m.index] = m.on
        self.lights[m.index] = light

    def _edit_material(self, m):
        if m.index >= len(self.materials):
            raise P.ProtocolError(f"'material' message: index: no material {m.index}; the "
                                  f"scene has {len(self.materials)}")
        material = self.materials[m.index][1]
        try:  # the constructor's checks, on the edited values
            edited = lx.Material(
                ambient=material.ambient if m.ka is None else m.ka,
                diffuse=material.diffuse if m.kd is None else m.kd,
                specular=material.specular if m.ks is None else m.ks,
                shininess=material.shininess if m.n is None else m.n)
        except lx.LuxelError as exc:
            raise P.ProtocolError(f"'material' message: {exc}") from None
        # In place: the nodes share this Material; flatten packs materials afresh each frame.
        material.ambient, material.diffuse = edited.ambient, edited.diffuse
        material.specular, material.shininess = edited.specular, edited.shininess

    def render_arguments(self, width, height):
        """(camera, keyword arguments of lx.render) for the current view."""
        o = self.options
        kwargs = {"width": width, "height": height, "specular": o["specular"],
                  "cull_backfaces": o["cull"], "renderer": o["renderer"],
                  "samples": o["samples"]}
        if o["renderer"] == "raytrace":  # shading and edges are the rasterizer's
            kwargs.update(shadows=o["shadows"], max_depth=self.max_depth, fresnel=self.fresnel)
        else:
            kwargs.update(shading=o["shading"], edges=o["edges"])
        return self.orbit.camera(), kwargs

    def render(self, width, height, progress=None):
        """uint8 (height, width, 3): the current view, as lx.render (or lx.explain's term)
        gives it; ``progress`` goes to the ray tracer."""
        camera, kwargs = self.render_arguments(width, height)
        if kwargs["renderer"] == "raytrace" and progress is not None:
            kwargs["progress"] = progress
        self.scene.lights = [light for light, on in zip(self.lights, self.light_on) if on]
        term = self.options["term"]
        with RENDER_LOCK:
            if term == "combined":
                return lx.render(self.scene, camera, **kwargs).to_uint8()
            return self._term_image(camera, kwargs, term)

    def _term_image(self, camera, kwargs, term):
        kwargs = {**kwargs, "samples": 1}  # the terms are those at each pixel's centre
        kwargs.pop("edges", None)
        explanation = lx.explain(self.scene, camera, **kwargs)
        if term in EXPLAIN_TERMS:
            color = getattr(explanation, term)
        else:  # "light i": that light's diffuse + specular, black while it is off
            i = int(term.split()[1])
            if not self.light_on[i]:
                return np.zeros((kwargs["height"], kwargs["width"], 3), np.uint8)
            j = sum(self.light_on[:i])  # its index among the lights that are on
            part = explanation.lights[j]
            color = part.diffuse + part.specular
        return np.rint(np.clip(color, 0.0, 1.0) * 255.0).astype(np.uint8)

    def state(self):
        """What the page needs to build its controls: choices and current values."""
        lights = []
        for i, (light, on) in enumerate(zip(self.lights, self.light_on)):
            entry = {"index": i, "kind": type(light).__name__, "on": on,
                     "intensity": _colour_list(light.intensity)}
            if hasattr(light, "position"):
                entry["position"] = _colour_list(light.position)
            if hasattr(light, "direction"):
                entry["direction"] = _colour_list(light.direction)
            lights.append(entry)
        materials = [{"index": i, "name": name, "ka": _colour_list(m.ambient),
                      "kd": _colour_list(m.diffuse), "ks": _colour_list(m.specular),
                      "n": float(m.shininess)} for i, (name, m) in enumerate(self.materials)]
        return {"type": "state", "options": dict(self.options), "terms": self.terms,
                "lights": lights, "materials": materials, "width": self.width,
                "height": self.height, "triangles": self.triangles,
                "camera": describe_camera(self.orbit.camera())}


def encode(pixels, fmt):
    """JPEG or PNG bytes of a uint8 (H, W, 3) array."""
    buffer = io.BytesIO()
    if fmt == "jpeg":
        Image.fromarray(pixels).save(buffer, format="JPEG", quality=JPEG_QUALITY)
    else:
        Image.fromarray(pixels).save(buffer, format="PNG", compress_level=PNG_COMPRESS_LEVEL)
    return buffer.getvalue()


class FrameLoop:
    """Renders a Session's frames on a worker thread: ``post`` messages in, ``send(meta,
    data)`` frames out (data: the image bytes, or None for state and error messages).

    ``send`` is called from the worker thread only, so a transport needs no locking of its
    own; a ConnectionError from it (the client went away) stops the loop quietly.
    """

    def __init__(self, session, send):
        self.session, self._send = session, send
        self._inbox, self._closed = [], False
        self._wake = threading.Condition()
        self._next_id = 0
        self._thread = threading.Thread(target=self._run, name="luxel-view-frames", daemon=True)

    def start(self):
        self._thread.start()
        return self

    def post(self, raw):
        """Queue one message from the client (JSON text, bytes or a dict). A malformed one
        is refused here: a log line, and an ``error`` message back to the client."""
        try:
            item = P.parse(raw)
        except P.ProtocolError as exc:
            return self.refuse(str(exc))
        with self._wake:
            self._inbox.append(item)
            self._wake.notify()

    def refuse(self, reason):
        """Refuse a message the transport could not even pass on: a log line, an error back."""
        log.warning("luxel view: refused a message: %s", reason)
        with self._wake:
            self._inbox.append(P.ProtocolError(reason))
            self._wake.notify()

    def close(self, timeout=5.0):
        """Stop the worker (a ray-traced frame in progress stops at its next row band)."""
        with self._wake:
            self._closed = True
            self._wake.notify()
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout)

    @property
    def closed(self):
        return self._closed

    def _newer(self):
        """True when something other than an ack waits in the inbox (or the loop closes)."""
        with self._wake:
            return self._closed or any(not isinstance(m, P.Ack) for m in self._inbox)

    def _check(self, *_):
        if self._newer():
            raise Cancelled

    def _emit(self, meta, data=None):
        self._send(meta, data)

    def _frame_meta(self, fmt, width, height, ms, preview=False, save=False):
        self._next_id += 1
        camera, _ = self.session.render_arguments(width, height)
        return {"type": "frame", "id": self._next_id, "format": fmt, "preview": preview,
                "save": save, "width": self.session.width, "height": self.session.height,
                "image_width": width, "image_height": height, "ms": round(ms, 2),
                "triangles": self.session.triangles, "camera": describe_camera(camera),
                "options": dict(self.session.options),
                "lights_on": list(self.session.light_on)}

    def _render(self, width, height, cancellable):
        start = time.perf_counter()
        pixels = self.session.render(width, height, self._check if cancellable else None)
        return pixels, (time.perf_counter() - start) * 1e3

    def _run(self):
        try:
            self._loop()
        except ConnectionError:  # the transport's way to say the client went away
            pass
        except Exception:  # noqa: BLE001 - the client went away, or a bug: log, never hang
            if not self._closed:
                log.exception("luxel view: the frame loop stopped")
        finally:
            self._closed = True

    def _due(self, now):
        """Seconds until the worker has something to do without a new message (0: now),
        or None when it has nothing to do."""
        if len(self._in_flight) >= MAX_IN_FLIGHT:  # wait for an ack, or for one to time out
            return max(0.0, min(self._in_flight.values()) + ACK_TIMEOUT - now)
        if self._dirty or self._want_save:
            return 0.0
        if self._last is not None and self._last[1] == "jpeg":  # not yet sent losslessly
            return 0.0 if not self._moving else max(0.0, self._rest_due - now)
        return None

    def _loop(self):
        self._dirty = self._moving = self._want_save = False
        self._in_flight = {}  # frame id -> when it was sent (monotonic)
        self._last = None     # (pixels, format, ms) of the last full-size frame sent
        self._rest_due = 0.0  # when a moving camera counts as resting
        while True:
            with self._wake:
                while not self._inbox and not self._closed:
                    due = self._due(time.monotonic())
                    if due == 0.0:
                        break
                    self._wake.wait(due)
                if self._closed:
                    return
                batch, self._inbox = self._inbox, []
            for message in batch:
                self._handle(message)
            now = time.monotonic()
            for frame_id, sent in list(self._in_flight.items()):
                if now - sent > ACK_TIMEOUT:
                    del self._in_flight[frame_id]
            if len(self._in_flight) >= MAX_IN_FLIGHT:
                continue
            if self._dirty:
                try:
                    self._last = self._render_and_send(self._moving)
                except Cancelled:
                    continue  # the newer messages are in the inbox: apply them, render again
                except lx.LuxelError as exc:  # options lx.render refuses together
                    log.warning("luxel view: %s", exc)
                    self._emit({"type": "error", "message": str(exc)})
                self._dirty = False
                self._rest_due = time.monotonic() + REST_SECONDS
            elif self._due(now) == 0.0 and self._last is not None and self._last[1] == "jpeg":
                self._moving = False  # the camera rests: the same pixels again, lossless
                pixels, _, ms = self._last
                self._send_frame(pixels, "png", ms)
                self._last = (pixels, "png", ms)
            if self._want_save and not self._dirty:
                self._want_save = False
                if self._last is None:
                    pixels, ms = self._render(self.session.width, self.session.height, False)
                    self._last = (pixels, "png", ms)
                self._send_frame(self._last[0], "png", self._last[2], save=True)

    def _handle(self, message):
        """Apply one inbox entry to the loop's state (and the session's)."""
        s = self.session
        if isinstance(message, P.ProtocolError):
            self._emit({"type": "error", "message": str(message)})
        elif isinstance(message, P.Ack):
            self._in_flight.pop(message.frame, None)
        elif isinstance(message, P.Hello):  # a (re)connected client: state, then a frame
            self._emit(s.state())
            self._in_flight.clear()
            self._dirty, self._moving = True, False
        elif isinstance(message, P.Rest):
            self._moving = False
        elif isinstance(message, P.Save):
            self._want_save = True
        else:
            try:
                changed = s.apply(message)
            except P.ProtocolError as exc:
                log.warning("luxel view: refused a message: %s", exc)
                self._emit({"type": "error", "message": str(exc)})
                return
            if changed:
                self._dirty = True
                self._moving = isinstance(message, P.MOVING)
                if isinstance(message, (P.SetLight, P.SetMaterial)):
                    self._emit(s.state())

    def _send_frame(self, pixels, fmt, ms, preview=False, save=False):
        h, w = pixels.shape[:2]
        meta = self._frame_meta(fmt, w, h, ms, preview=preview, save=save)
        self._emit(meta, encode(pixels, fmt))
        if not save:
            self._in_flight[meta["id"]] = time.monotonic()

    def _render_and_send(self, moving):
        """Render the current view (the ray tracer: a preview first) and send it; returns
        (pixels, format, ms) of the full frame. Cancelled when a newer request arrives."""
        s = self.session
        if s.options["renderer"] == "raytrace":
            w, h = max(1, s.width // PREVIEW_DIVISOR), max(1, s.height // PREVIEW_DIVISOR)
            pixels, ms = self._render(w, h, True)
            self._send_frame(pixels, "jpeg", ms, preview=True)
            self._check()
        pixels, ms = self._render(s.width, s.height, True)
        fmt = "jpeg" if moving else "png"
        self._send_frame(pixels, fmt, ms)
        return pixels, fmt, ms
