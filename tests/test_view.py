"""luxel.view without a browser: the message protocol, the orbit camera, the frame loop's
cancellation and flow control, the server's security (token, Origin, Host, static files),
the WebSocket protocol against a running server, Ctrl-C, and lx.show.

Each frame a client receives is checked against lx.render for the camera and options the
frame's metadata reports: the viewer must show exactly what the library computes.
"""

import io
import json
import logging
import math
import os
import signal
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import luxel as lx
from luxel._numba import jitcache as _jitcache
from luxel.view import protocol as P
from luxel.view import server as view_server
from luxel.view import session as S

websockets_sync = pytest.importorskip("websockets.sync.client")
from websockets.exceptions import ConnectionClosed, InvalidStatus  # noqa: E402

W, H = 64, 48
ROOT = Path(__file__).resolve().parents[1]


def small_scene():
    scene = lx.Scene(ambient=0.15, background=(0.05, 0.05, 0.1))
    scene.add(lx.primitives.plane(width=4, depth=4), lx.Material(diffuse=0.5), name="floor",
              transform=lx.transforms.translate(0, -1, 0))
    scene.add(lx.primitives.sphere(slices=16, stacks=8),
              lx.Material(diffuse=(0.8, 0.2, 0.2), specular=1, shininess=30), name="ball")
    scene.add_light(lx.PointLight(position=(3, 4, 5), intensity=6))
    scene.add_light(lx.DirectionalLight(direction=(0, -1, -1), intensity=(0.2, 0.2, 0.5)))
    return scene


CAMERA = lx.Camera(eye=(0.5, 1.5, 5), target=(0, 0, 0), fovy=math.radians(40), near=0.5, far=30)


def decode(data):
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))


def expected(scene, meta):
    """lx.render of `scene` for the camera and options a frame's metadata reports."""
    o = meta["options"]
    kwargs = dict(width=meta["image_width"], height=meta["image_height"], samples=o["samples"],
                  specular=o["specular"], cull_backfaces=o["cull"], renderer=o["renderer"])
    if o["renderer"] == "raytrace":
        kwargs.update(shadows=o["shadows"])
    else:
        kwargs.update(shading=o["shading"], edges=o["edges"])
    return lx.render(scene, S.camera_from(meta["camera"]), **kwargs).to_uint8()


# ----------------------------------------------------------------------------- protocol

@pytest.mark.parametrize("text, says", [
    ("{", "not JSON"),
    ("[1, 2]", "must be a JSON object"),
    ('{"dx": 1}', "needs a 'type'"),
    ('{"type": "explode"}', "unknown message type 'explode'"),
    ('{"type": "orbit", "dx": 1, "dz": 2}', "dz: Extra inputs are not permitted"),
    ('{"type": "orbit", "dx": "far"}', "dx: Input should be a valid number"),
    ('{"type": "options", "shading": "toon"}', "shading: Input should be 'flat'"),
    ('{"type": "options", "samples": 5}', "samples"),
    ('{"type": "light", "index": -1}', "index: Input should be greater than or equal to 0"),
    ('{"type": "light", "index": 1.5}', "index"),
    ('{"type": "material", "index": 0, "n": 1e9}', "n: Input should be less than or equal"),
    ('{"type": "material", "index": 0, "kd": [1, 2]}', "kd"),
    ('{"type": "camera", "eye": [0, 0, NaN], "target": [0, 0, 0]}', "eye"),
    ('{"type": "zoom", "delta": Infinity}', "finite"),
    ('{"type": "ack", "frame": true}', "frame"),
])
def test_a_malformed_message_is_refused_in_one_line(text, says):
    with pytest.raises(P.ProtocolError) as info:
        P.parse(text)
    assert says in str(info.value) and "\n" not in str(info.value)


def test_a_wild_drag_is_clamped_not_refused():
    assert P.parse('{"type": "orbit", "dx": 1e300, "dy": -1e300}') == P.Orbit(
        type="orbit", dx=P.DRAG_LIMIT, dy=-P.DRAG_LIMIT)
    assert P.parse({"type": "zoom", "delta": -1e9}).delta == -P.WHEEL_LIMIT


def test_a_long_message_is_refused_before_it_is_decoded():
    with pytest.raises(P.ProtocolError, match="longer than"):
        P.parse(" " * (P.MAX_MESSAGE_BYTES + 1))


def test_every_message_type_is_listed():
    assert set(P.TYPES) == {"hello", "orbit", "pan", "zoom", "reframe", "camera", "options",
                            "light", "material", "rest", "save", "ack"}


# --------------------------------------------------------------------------- the camera

def orbit_camera():
    return S.OrbitCamera(CAMERA, centre=(0, 0, 0), radius=2.0)


def test_the_orbit_starts_at_the_given_camera_exactly():
    cam = orbit_camera().camera()
    for name in ("eye", "target", "up"):
        np.testing.assert_array_equal(getattr(cam, name), getattr(CAMERA, name))
    assert (cam.fovy, cam.near, cam.far) == (CAMERA.fovy, CAMERA.near, CAMERA.far)


def test_orbit_turns_about_the_target_keeping_the_distance():
    o = orbit_camera()
    d = o.distance
    o.orbit(157.07963267948966, 0)  # 157 px x 0.01 rad/px = pi/2 about +y
    expected_eye = S._rotate(CAMERA.eye - CAMERA.target, np.array([0, 1.0, 0]), -math.pi / 2)
    np.testing.assert_allclose(o.eye, expected_eye, atol=1e-12)
    assert o.distance == pytest.approx(d)
    polar = lambda: math.acos(np.dot(S._unit(o.eye - o.target), [0, 1, 0]))  # noqa: E731
    o.orbit(0, 1e6)  # dragging down lifts the eye, over the pole: a degree short of it
    assert polar() == pytest.approx(S.PITCH_LIMIT) and o.distance == pytest.approx(d)
    o.orbit(0, -1e6)  # and dragging up lowers it, to a degree above the other pole
    assert polar() == pytest.approx(math.pi - S.PITCH_LIMIT) and o.distance == pytest.approx(d)


def test_pan_moves_eye_and_target_a_pixel_per_pixel_at_the_target():
    o = orbit_camera()
    o.pan(10, 0, image_height=H)
    per_pixel = 2 * np.linalg.norm(CAMERA.eye - CAMERA.target) * math.tan(CAMERA.fovy / 2) / H
    right = S._unit(np.cross([0, 1, 0], CAMERA.eye - CAMERA.target))
    np.testing.assert_allclose(o.target, -10 * per_pixel * right, atol=1e-12)
    np.testing.assert_allclose(o.eye - o.target, CAMERA.eye - CAMERA.target, atol=1e-12)


def test_zoom_and_reframe():
    o = orbit_camera()
    d = o.distance
    o.zoom(100)
    assert o.distance == pytest.approx(d * math.exp(100 * S.ZOOM_PER_WHEEL))
    o.pan(500, 300, H)
    o.reframe()
    np.testing.assert_allclose(o.target, 0, atol=1e-12)
    assert o.distance == pytest.approx(1.1 * 2.0 / math.sin(CAMERA.fovy / 2))
    cam = o.camera()
    assert cam.near < o.distance - 2.0 and cam.far > o.distance + 2.0  # the bounds fit


def test_a_session_edits_its_own_copy_and_shares_the_read_only_geometry():
    scene = small_scene()
    draw = scene.flatten()
    session = S.Session(scene, CAMERA, W, H)
    mine = session.scene.flatten()
    # Shared, not copied: a writeable copy would make Numba compile every kernel again.
    assert mine.positions is draw.positions and not mine.positions.flags.writeable
    assert session.materials[1][1] is not scene.root.children[1].material
    assert session.scene.root.children[1].mesh is scene.root.children[1].mesh
    session.apply(P.parse({"type": "material", "index": 1, "kd": 0.1}))
    np.testing.assert_array_equal(scene.root.children[1].material.diffuse, (0.8, 0.2, 0.2))


# ----------------------------------------------------------------------- the frame loop

class Recorder:
    """A FrameLoop transport that keeps what it is sent."""

    def __init__(self):
        self.items, self.lock = [], threading.Condition()

    def __call__(self, meta, data):
        with self.lock:
            self.items.append((meta, data))
            self.lock.notify_all()

    def wait(self, predicate, timeout=300):  # a first frame may compile the kernels
        end = time.monotonic() + timeout
        with self.lock:
            while True:
                found = [m for m, d in self.items if predicate(m)]
                if found:
                    return found[-1]
                left = end - time.monotonic()
                assert left > 0, f"timed out; got {[m.get('type') for m, _ in self.items]}"
                self.lock.wait(left)

    def frames(self):
        with self.lock:
            return [(m, d) for m, d in self.items if m["type"] == "frame"]


class SlowSession(S.Session):
    """A Session whose renders take BANDS steps of STEP seconds, calling progress between
    them as the ray tracer does: cancellation can be watched."""

    BANDS, STEP = 10, 0.03

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.started, self.finished, self.cancelled = [], [], []

    def render(self, width, height, progress=None):
        key = (width, height, tuple(self.orbit.eye))
        self.started.append(key)
        for band in range(self.BANDS):
            time.sleep(self.STEP)
            if progress is not None:
                try:
                    progress(band + 1, self.BANDS)
                except S.Cancelled:
                    self.cancelled.append(key)
                    raise
        self.finished.append(key)
        return np.zeros((height, width, 3), np.uint8)


def test_a_newer_event_cancels_the_frame_in_progress_so_stale_frames_never_queue():
    session = SlowSession(small_scene(), CAMERA, W, H, renderer="raytrace")
    sent = Recorder()
    loop = S.FrameLoop(session, sent).start()
    try:
        loop.post({"type": "hello"})
        sent.wait(lambda m: m["type"] == "frame" and m["preview"])  # the preview went out
        deadline = time.monotonic() + 10
        while len(session.started) < 2 and time.monotonic() < deadline:
            time.sleep(0.005)  # the full frame has started
        for _ in range(5):
            loop.post({"type": "orbit", "dx": 20, "dy": 0})
        last = sent.wait(lambda m: m["type"] == "frame" and not m["preview"])
        time.sleep(0.1)
        frames = sent.frames()
    finally:
        loop.close()
    # The first full frame was cancelled mid-way and never sent; the five drags made ONE
    # new render (a preview and a full frame), of the camera after all five.
    first_full = (W, H, tuple(CAMERA.eye))
    assert first_full in session.cancelled and first_full not in session.finished
    full = [m for m, _ in frames if not m["preview"]]
    assert len(full) == 1 and full[0] is last
    o = S.OrbitCamera(CAMERA, (0, 0, 0), 1)
    o.orbit(100, 0)
    np.testing.assert_allclose(last["camera"]["eye"], o.eye, atol=1e-9)
    assert [m["preview"] for m, _ in frames] == [True, True, False]
    assert last["format"] == "jpeg"  # the camera was moving


def test_flow_control_waits_for_acks_and_the_resting_view_is_sent_as_png():
    session = S.Session(small_scene(), CAMERA, W, H)
    sent = Recorder()
    loop = S.FrameLoop(session, sent).start()
    try:
        loop.post({"type": "hello"})
        first = sent.wait(lambda m: m["type"] == "frame")
        assert first["format"] == "png"
        for _ in range(3):  # no acks: at most MAX_IN_FLIGHT frames go out
            loop.post({"type": "orbit", "dx": 5})
            time.sleep(0.05)
        sent.wait(lambda m: m["type"] == "frame" and m["id"] == S.MAX_IN_FLIGHT)
        time.sleep(0.5)  # time enough for more frames, if flow control let them go
        assert len(sent.frames()) == S.MAX_IN_FLIGHT
        loop.post({"type": "ack", "frame": first["id"]})
        moving = sent.wait(lambda m: m["type"] == "frame" and m["id"] > 2)
        assert moving["format"] == "jpeg"
        for m, _ in sent.frames():
            loop.post({"type": "ack", "frame": m["id"]})
        rest = sent.wait(lambda m: m["type"] == "frame" and m["format"] == "png" and m["id"] > 2,
                         timeout=5)
        assert rest["camera"] == moving["camera"]
        frames = dict((m["id"], d) for m, d in sent.frames())
        jpeg, png = decode(frames[moving["id"]]), decode(frames[rest["id"]])
        np.testing.assert_array_equal(png, expected(small_scene(), rest))
        assert np.abs(jpeg.astype(int) - png).mean() < 4  # the same picture, lossy
    finally:
        loop.close()


# --------------------------------------------------------------------------- the server

@pytest.fixture(scope="module")
def server():
    srv = view_server.ViewServer(small_scene(), CAMERA, width=W, height=H).start()
    yield srv
    srv.stop()


def http_get(url, headers=None):
    request = urllib.request.Request(url, headers=headers or {})
    try:
        with urllib.request.urlopen(request, timeout=10) as response:
            return response.status, response.read(), dict(response.headers)
    except urllib.error.HTTPError as exc:
        return exc.code, exc.read(), dict(exc.headers)


def base(server):
    return f"http://127.0.0.1:{server.port}"


def test_it_binds_to_loopback_and_the_page_needs_the_token(server):
    assert server.host == "127.0.0.1" and server.url.startswith("http://127.0.0.1:")
    status, body, headers = http_get(server.url)
    assert status == 200 and b'src="static/page.js"' in body
    assert headers["referrer-policy"] == "no-referrer" and "default-src 'none'" in \
        headers["content-security-policy"]
    for url in (base(server) + "/", base(server) + "/?token=wrong",
                base(server) + "/?token=" + server.token[:-1]):
        status, body, _ = http_get(url)
        assert status == 403 and b"token" in body


@pytest.mark.parametrize("path", ["/static/../session.py", "/static/%2e%2e/session.py",
                                  "/static/..%2fsession.py", "/session.py", "/examples/",
                                  "/static/", "/static/../../../pyproject.toml", "/tests/"])
def test_only_its_own_static_files_are_served(server, path):
    status, body, _ = http_get(base(server) + path)
    assert status == 404, (path, status, body[:80])


def test_its_static_files_are_served(server):
    for name in ("viewer.js", "page.js", "viewer.css"):
        status, body, _ = http_get(f"{base(server)}/static/{name}")
        assert status == 200 and body == (view_server.STATIC / name).read_bytes()


def test_a_foreign_host_header_is_refused(server):
    status, _, _ = http_get(server.url, headers={"Host": f"attacker.example:{server.port}"})
    assert status == 400


def connect(server, token=None, origin="same"):
    url = server.ws_url if token is None else server.ws_url.split("token=")[0] + f"token={token}"
    if origin == "same":
        origin = f"http://127.0.0.1:{server.port}"
    return websockets_sync.connect(url, origin=origin, open_timeout=10, max_size=2 ** 24)


@pytest.mark.parametrize("token, origin", [
    ("wrong", "same"), ("", "same"), (None, "http://attacker.example"),
    (None, "http://127.0.0.1:1"), (None, "null")])
def test_a_websocket_without_the_token_or_from_another_origin_is_refused(server, token, origin,
                                                                         caplog):
    with caplog.at_level(logging.WARNING, logger="luxel.view"):
        with pytest.raises(InvalidStatus) as info:
            with connect(server, token, origin):
                pass
    assert info.value.response.status_code == 403
    assert "refused a WebSocket" in caplog.text


def receive(ws, predicate, limit=50):
    """(meta, bytes) of the first message matching predicate(meta), acking frames."""
    for _ in range(limit):
        message = ws.recv(timeout=300)
        meta = json.loads(message)
        data = ws.recv(timeout=300) if meta["type"] == "frame" else None
        if meta["type"] == "frame" and not meta["save"]:
            ws.send(json.dumps({"type": "ack", "frame": meta["id"]}))
        if predicate(meta):
            return meta, data
    raise AssertionError("no such message")


def is_png_frame(meta):
    return meta["type"] == "frame" and meta["format"] == "png" and not meta["save"]


def test_the_websocket_sends_the_state_then_the_frame_lx_render_gives(server):
    with connect(server) as ws:
        ws.send(json.dumps({"type": "hello"}))
        state, _ = receive(ws, lambda m: m["type"] == "state")
        assert state["terms"][0] == "combined" and state["triangles"] > 0
        assert [m["name"] for m in state["materials"]] == ["floor", "ball"]
        assert [light["kind"] for light in state["lights"]] == ["PointLight", "DirectionalLight"]
        meta, data = receive(ws, is_png_frame)
        np.testing.assert_array_equal(decode(data), expected(small_scene(), meta))
        np.testing.assert_array_equal(meta["camera"]["eye"], CAMERA.eye)


def test_options_lights_and_materials_change_the_frame_as_lx_render_says(server):
    with connect(server) as ws:
        ws.send(json.dumps({"type": "hello"}))
        receive(ws, is_png_frame)
        ws.send(json.dumps({"type": "options", "shading": "flat", "specular": "blinn",
                            "cull": False}))
        meta, data = receive(ws, lambda m: is_png_frame(m) and m["options"]["shading"] == "flat")
        assert meta["options"]["specular"] == "blinn" and meta["options"]["cull"] is False
        np.testing.assert_array_equal(decode(data), expected(small_scene(), meta))
        # Applied in order: a frame that shows light 1 off has the two edits before it.
        ws.send(json.dumps({"type": "material", "index": 1, "kd": [0.1, 0.7, 0.2], "n": 5}))
        ws.send(json.dumps({"type": "light", "index": 0, "position": [-3, 2, 4]}))
        ws.send(json.dumps({"type": "light", "index": 1, "on": False}))
        meta, data = receive(ws, lambda m: is_png_frame(m) and m["lights_on"] == [True, False])
        edited = small_scene()
        edited.lights = [lx.PointLight(position=(-3, 2, 4), intensity=6)]
        ball = edited.root.children[1].material
        ball.diffuse, ball.shininess = np.array([0.1, 0.7, 0.2]), 5.0
        np.testing.assert_array_equal(decode(data), expected(edited, meta))
    # The caller's scene is untouched: each connection starts from it afresh.
    with connect(server) as ws:
        ws.send(json.dumps({"type": "hello"}))
        state, _ = receive(ws, lambda m: m["type"] == "state")
        assert state["lights"][0]["position"] == [3.0, 4.0, 5.0] and state["lights"][1]["on"]
        assert state["materials"][1]["kd"] == pytest.approx([0.8, 0.2, 0.2])


def test_multisampling_edges_and_wireframe_are_the_rasterizers(server):
    with connect(server) as ws:
        ws.send(json.dumps({"type": "hello"}))
        receive(ws, is_png_frame)
        for change in ({"samples": 4}, {"edges": True}, {"shading": "wireframe", "samples": 1}):
            ws.send(json.dumps({"type": "options", **change}))
            meta, data = receive(ws, lambda m: is_png_frame(m) and all(
                m["options"][k] == v for k, v in change.items()))
            np.testing.assert_array_equal(decode(data), expected(small_scene(), meta))
        ws.send(json.dumps({"type": "options", "samples": 9}))
        error, _ = receive(ws, lambda m: m["type"] == "error")
        assert "samples: 9 is not one of 1, 2, 4, 8, 16 for the raster renderer" in error["message"]
        ws.send(json.dumps({"type": "options", "samples": 8}))
        receive(ws, lambda m: is_png_frame(m) and m["options"]["samples"] == 8)
        ws.send(json.dumps({"type": "options", "renderer": "raytrace"}))  # 8 is not a square
        meta, _ = receive(ws, lambda m: is_png_frame(m) and m["options"]["renderer"] == "raytrace")
        assert meta["options"]["samples"] == 1


@pytest.mark.parametrize("message, says", [
    ("not json at all", "not JSON"),
    ('{"type": "orbit", "dx": 1, "extra": 1}', "extra: Extra inputs"),
    ('{"type": "light", "index": 7, "on": false}', "no light 7; the scene has 2"),
    ('{"type": "light", "index": 1, "position": [0, 1, 0]}', "is directional"),
    ('{"type": "light", "index": 1, "direction": [0, 0, 0]}', "zero vector"),
    ('{"type": "material", "index": 2, "n": 3}', "no material 2"),
    ('{"type": "options", "term": "ambient-ish"}', "unknown term"),
    ('{"type": "options", "term": "light 2"}', "unknown term"),
    ('{"type": "camera", "eye": [1, 2, 3], "target": [1, 2, 3]}', "'camera' message"),
    (b"\x00\x01binary", "binary messages are not part of the protocol"),
])
def test_a_bad_message_gets_an_error_and_a_log_line_and_the_viewer_goes_on(server, message,
                                                                           says, caplog):
    with caplog.at_level(logging.WARNING, logger="luxel.view"):
        with connect(server) as ws:
            ws.send(json.dumps({"type": "hello"}))
            receive(ws, is_png_frame)
            ws.send(message)
            error, _ = receive(ws, lambda m: m["type"] == "error")
            assert says in error["message"]
            ws.send(json.dumps({"type": "orbit", "dx": 30}))
            ws.send(json.dumps({"type": "rest"}))
            meta, data = receive(ws, lambda m: is_png_frame(m) and
                                 m["camera"]["eye"] != list(CAMERA.eye))
            np.testing.assert_array_equal(decode(data), expected(small_scene(), meta))
    assert "refused a message" in caplog.text and says.split(";")[0] in caplog.text


needs_explain = pytest.mark.skipif(not hasattr(lx, "explain"), reason="lx.explain is not there")


@needs_explain
def test_the_term_control_shows_each_term_lx_explain_gives(server):
    with connect(server) as ws:
        ws.send(json.dumps({"type": "hello"}))
        state, _ = receive(ws, lambda m: m["type"] == "state")
        assert state["terms"] == ["combined", "ambient", "diffuse", "specular", "emission",
                                  "light 0", "light 1"]
        receive(ws, is_png_frame)
        ws.send(json.dumps({"type": "light", "index": 0, "on": False}))
        for term in state["terms"][1:]:
            ws.send(json.dumps({"type": "options", "term": term}))
            meta, data = receive(ws, lambda m: is_png_frame(m) and m["options"]["term"] == term)
            shown_pixels = decode(data)
            lit = small_scene()
            lit.lights = lit.lights[1:]  # light 0 is off
            e = lx.explain(lit, S.camera_from(meta["camera"]), W, H)
            if term.startswith("light"):
                i = int(term.split()[1])
                want = (np.zeros((H, W, 3)) if i == 0 else
                        e.lights[0].diffuse + e.lights[0].specular)
            else:
                want = getattr(e, term)
            np.testing.assert_array_equal(shown_pixels,
                                          np.rint(np.clip(want, 0, 1) * 255).astype(np.uint8))
            assert term != "diffuse" or shown_pixels.max() > 0  # not a black picture


def test_save_sends_the_view_as_png(server):
    with connect(server) as ws:
        ws.send(json.dumps({"type": "hello"}))
        shown, shown_data = receive(ws, is_png_frame)
        ws.send(json.dumps({"type": "save"}))
        saved, data = receive(ws, lambda m: m["type"] == "frame" and m["save"])
        assert saved["format"] == "png" and data == shown_data


def frame_threads():
    return [t for t in threading.enumerate() if t.name == "luxel-view-frames"]


def test_a_client_that_disconnects_mid_frame_leaves_the_server_well(server):
    before = len(frame_threads())
    with connect(server) as ws:
        ws.send(json.dumps({"type": "hello"}))
        receive(ws, is_png_frame)
        ws.send(json.dumps({"type": "options", "renderer": "raytrace"}))
        ws.send(json.dumps({"type": "orbit", "dx": 10}))
        ws.close()  # while the ray tracer's frame is on its way
    with connect(server) as again:
        again.send(json.dumps({"type": "hello"}))
        meta, data = receive(again, is_png_frame)
        np.testing.assert_array_equal(decode(data), expected(small_scene(), meta))
    deadline = time.monotonic() + 120  # a first ray-traced frame may still be compiling
    while len(frame_threads()) > before and time.monotonic() < deadline:
        time.sleep(0.05)
    assert len(frame_threads()) <= before  # each connection's worker has stopped


def test_the_ray_tracer_sends_a_preview_then_the_full_frame(server):
    with connect(server) as ws:
        ws.send(json.dumps({"type": "hello"}))
        receive(ws, is_png_frame)
        ws.send(json.dumps({"type": "options", "renderer": "raytrace", "shadows": False}))
        preview, small = receive(ws, lambda m: m["type"] == "frame" and m["preview"])
        full, data = receive(ws, lambda m: is_png_frame(m) and m["options"]["renderer"]
                             == "raytrace")
        assert (preview["image_width"], preview["image_height"]) == (W // 4, H // 4)
        assert decode(small).shape == (H // 4, W // 4, 3)
        np.testing.assert_array_equal(decode(data), expected(small_scene(), full))


# ------------------------------------------------------------------------ the command

def test_luxel_view_prints_the_url_serves_and_stops_cleanly_on_ctrl_c(tmp_path):
    path = tmp_path / "ball.yaml"
    small_scene().to_file(path)
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    proc = subprocess.Popen([sys.executable, "-m", "luxel", "view", str(path), "--no-browser",
                             "--width", "32", "--height", "24"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = proc.stdout.readline()
        assert line.startswith("luxel view: http://127.0.0.1:"), line
        url = line.split(": ", 1)[1].strip()
        status, body, _ = http_get(url)
        assert status == 200
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, err
    assert "luxel view: stopped" in err and "Traceback" not in err


def test_a_host_other_than_loopback_prints_a_warning(tmp_path, monkeypatch, capsys):
    path = tmp_path / "ball.yaml"
    small_scene().to_file(path)

    class NotServing(view_server.ViewServer):
        def serve_forever(self):
            self._socket.close()

    monkeypatch.setattr(view_server, "ViewServer", NotServing)
    monkeypatch.setattr(view_server, "is_loopback", lambda host: False)  # as for 0.0.0.0
    view_server.run_view(str(path), "127.0.0.1", 0, False, 16, 12)
    err = capsys.readouterr().err
    assert "warning: listening on 127.0.0.1, not only this machine" in err


def test_a_bad_scene_file_is_one_line_and_exit_2(tmp_path):
    from click.testing import CliRunner

    from luxel import cli

    path = tmp_path / "bad.yaml"
    path.write_text("lights: 3\n")
    result = CliRunner().invoke(cli.main, ["view", str(path), "--no-browser"])
    assert result.exit_code == 2 and result.output.count("\n") == 1
    assert result.output.startswith("luxel: error: ")


def test_the_viewer_source_is_outside_the_kernel_fingerprint():
    files = _jitcache.source_files()
    assert "cli.py" in files and not any(f.startswith("view/") for f in files)


# ------------------------------------------------------------------------ lx.show

def test_show_returns_a_widget_that_speaks_the_same_protocol(monkeypatch):
    pytest.importorskip("anywidget")
    widget = lx.show(small_scene(), CAMERA, width=W, height=H, shading="gouraud")
    sent = Recorder()
    monkeypatch.setattr(widget, "send", lambda content, buffers=None: sent(
        content, None if not buffers else buffers[0]))
    try:
        assert "export default" in widget._esm and "msg:custom" in widget._esm
        data, _ = widget._repr_mimebundle_()
        assert "application/vnd.jupyter.widget-view+json" in data
        np.testing.assert_array_equal(decode(data["image/png"]), lx.render(
            small_scene(), CAMERA, W, H, shading="gouraud").to_uint8())
        widget._receive(widget, {"type": "hello"}, [])
        meta = sent.wait(is_png_frame)
        frame = dict((m["id"], d) for m, d in sent.frames())[meta["id"]]
        np.testing.assert_array_equal(decode(frame), expected(small_scene(), meta))
        widget._receive(widget, {"type": "bogus"}, [])
        assert "unknown message type" in sent.wait(lambda m: m["type"] == "error")["message"]
    finally:
        widget.close()


def test_show_without_a_widget_library_is_a_still_image_and_a_hint(monkeypatch):
    from luxel.view import widget as view_widget

    monkeypatch.setattr(view_widget, "_widget_class", lambda: None)
    still = lx.show(small_scene(), CAMERA, width=W, height=H)
    np.testing.assert_array_equal(decode(still._repr_png_()),
                                  lx.render(small_scene(), CAMERA, W, H).to_uint8())
    assert "pip install anywidget" in repr(still) and "<img" in still._repr_html_()
    assert repr(still).count("\n") == 0


def test_show_refuses_bad_input_in_one_line():
    with pytest.raises(lx.LuxelError, match="scene must be a luxel Scene"):
        lx.show("scene.yaml")
    with pytest.raises(lx.LuxelError, match="width must be a whole number"):
        lx.show(small_scene(), CAMERA, width=0)
    with pytest.raises(lx.LuxelError, match="view:"):
        lx.show(small_scene(), CAMERA, shading="toon")
