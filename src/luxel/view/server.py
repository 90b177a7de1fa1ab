"""``luxel view``: the viewer's web server (Starlette on uvicorn).

Three routes, nothing else: ``/`` (the page, with the run's token), ``/static/...`` (the
page's own files from the package: HTML, one JS module, CSS; StaticFiles refuses any path
outside that folder) and ``/ws`` (the WebSocket: protocol messages in, frames out; one
``session.FrameLoop`` per connection).

Security: it binds to 127.0.0.1 unless told otherwise. A random token, new every run, is
part of the URL and required by ``/`` and ``/ws``, so another local user or another web
page cannot drive the viewer; a WebSocket whose Origin is not this server's own is
refused as well (a page elsewhere cannot open one with the user's cookies or token), and
on a loopback address a Host header that is not a loopback name is refused (DNS
rebinding). Responses carry ``Referrer-Policy: no-referrer`` (the token never leaves in a
Referer) and a Content-Security-Policy that allows the page's own files only.
"""

import asyncio
import json
import logging
import secrets
import socket
import threading

from starlette.applications import Starlette
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.responses import FileResponse, PlainTextResponse
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.websockets import WebSocketDisconnect

from .. import stopping
from ..errors import LuxelError
from . import protocol as P
from .session import FrameLoop, Session

log = logging.getLogger("luxel.view")

from . import STATIC
LOOPBACK_NAMES = ("127.0.0.1", "localhost", "::1", "[::1]")
SEND_TIMEOUT = 30.0  # seconds a frame may take to leave before the client counts as gone

HEADERS = {
    "Referrer-Policy": "no-referrer",
    "X-Content-Type-Options": "nosniff",
    "Cache-Control": "no-store",
    "Content-Security-Policy": ("default-src 'none'; script-src 'self'; style-src 'self'; "
                                "img-src 'self' blob: data:; connect-src 'self'; "
                                "frame-ancestors 'none'; base-uri 'none'"),
}


class _SecurityHeaders:
    """ASGI middleware adding HEADERS to every HTTP response."""

    def __init__(self, app):
        self.app = app

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)

        async def with_headers(message):
            if message["type"] == "http.response.start":
                message.setdefault("headers", [])
                message["headers"] = list(message["headers"]) + [
                    (k.lower().encode(), v.encode()) for k, v in HEADERS.items()]
            await send(message)
        return await self.app(scope, receive, with_headers)


def is_loopback(host):
    return host in LOOPBACK_NAMES or host.startswith("127.")


def origin_allowed(origin, host):
    """A WebSocket's Origin is allowed when absent (not a browser) or this server itself."""
    return origin is None or origin in (f"http://{host}", f"https://{host}")


def build_app(make_session, token):
    """The Starlette app: ``make_session()`` gives each WebSocket connection its Session."""

    def token_ok(params):
        return secrets.compare_digest(params.get("token", ""), token)

    async def page(request):
        if not token_ok(request.query_params):
            log.warning("luxel view: refused %s %s: missing or wrong token", request.method,
                        request.url.path)
            return PlainTextResponse("luxel view: this page needs the token from the URL that "
                                     "'luxel view' printed\n", status_code=403)
        return FileResponse(STATIC / "index.html", media_type="text/html")

    async def frames(websocket):
        origin, host = websocket.headers.get("origin"), websocket.headers.get("host", "")
        if not token_ok(websocket.query_params):
            log.warning("luxel view: refused a WebSocket: missing or wrong token")
            await websocket.close(code=1008)
            return
        if not origin_allowed(origin, host):
            log.warning("luxel view: refused a WebSocket from origin %s (this server is %s)",
                        origin, host)
            await websocket.close(code=1008)
            return
        await websocket.accept()
        loop = asyncio.get_running_loop()

        async def transmit(meta, data):
            await websocket.send_text(json.dumps(meta))
            if data is not None:
                await websocket.send_bytes(data)

        def send(meta, data):  # on the frame loop's thread
            future = asyncio.run_coroutine_threadsafe(transmit(meta, data), loop)
            try:
                future.result(SEND_TIMEOUT)
            except Exception as exc:  # noqa: BLE001 - closed socket, stopped loop, time-out
                future.cancel()
                raise ConnectionError(f"the client went away ({type(exc).__name__})") from None

        try:
            session = make_session()
        except LuxelError as exc:
            await websocket.close(code=1011, reason=str(exc)[:120])
            return
        worker = FrameLoop(session, send).start()
        try:
            while not worker.closed:
                message = await websocket.receive()
                if message["type"] == "websocket.disconnect":
                    break
                if message.get("text") is not None:
                    worker.post(message["text"])
                else:
                    worker.refuse("binary messages are not part of the protocol")
        except WebSocketDisconnect:
            pass
        finally:  # the worker ends by itself: at its next wait, band or send
            worker.close(timeout=0)

    routes = [Route("/", page), WebSocketRoute("/ws", frames),
              Mount("/static", StaticFiles(directory=STATIC), name="static")]
    return Starlette(routes=routes, middleware=[Middleware(_SecurityHeaders)])


class ViewServer:
    """A viewer of ``scene`` at ``url``: ``serve_forever()`` (the CLI; Ctrl-C stops it) or
    ``start()`` / ``stop()`` (a background thread: tests, scripts).

    The socket is bound when the object is made, so ``url`` is known (``port=0`` picks a
    free port) before the server runs. Raises LuxelError for a bad scene or option and for
    an address that cannot be bound."""

    def __init__(self, scene, camera=None, host="127.0.0.1", port=0, width=640, height=480,
                 **render_options):
        Session(scene, camera, width, height, **render_options)  # bad input fails here, once
        self.token = secrets.token_urlsafe(18)
        self.host = host
        family = socket.AF_INET6 if ":" in host else socket.AF_INET
        self._socket = socket.socket(family, socket.SOCK_STREAM)
        self._socket.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            self._socket.bind((host, port))
        except OSError as exc:
            self._socket.close()
            raise LuxelError(f"view: cannot listen on {host}:{port}: "
                             f"{exc.strerror or exc}") from None
        self._socket.listen(64)
        self.port = self._socket.getsockname()[1]

        def make_session():
            return Session(scene, camera, width, height, **render_options)

        app = build_app(make_session, self.token)
        if is_loopback(host):  # DNS rebinding: a loopback server answers loopback names only
            app = TrustedHostMiddleware(app, allowed_hosts=["127.0.0.1", "localhost", "::1",
                                                            "[::1]"])
        import uvicorn

        self._server = uvicorn.Server(uvicorn.Config(
            app, log_level="warning", access_log=False, lifespan="off",
            timeout_graceful_shutdown=2, ws_max_size=P.MAX_MESSAGE_BYTES))
        self._thread = None

    @property
    def url(self):
        shown = "127.0.0.1" if self.host in ("0.0.0.0", "") else self.host
        shown = f"[{shown}]" if ":" in shown and not shown.startswith("[") else shown
        return f"http://{shown}:{self.port}/?token={self.token}"

    @property
    def ws_url(self):
        return self.url.replace("http://", "ws://").replace("/?token=", "/ws?token=")

    def serve_forever(self):
        """Serve until Ctrl-C (SIGINT) or SIGTERM; then close the connections and return."""
        try:
            self._server.run(sockets=[self._socket])
        finally:
            self._socket.close()

    def start(self, timeout=30.0):
        """Serve on a background thread; returns once the server accepts connections."""
        self._thread = threading.Thread(target=self.serve_forever, name="luxel-view-server",
                                        daemon=True)
        self._thread.start()
        for _ in range(int(timeout / 0.01)):
            if self._server.started or not self._thread.is_alive():
                break
            threading.Event().wait(0.01)
        if not self._server.started:
            raise LuxelError("view: the server did not start")
        return self

    def stop(self, timeout=10.0):
        """Stop a server started with ``start()`` and wait for it."""
        self._server.should_exit = True
        if self._thread is not None:
            self._thread.join(timeout)

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()
        return False


def run_view(path, host="127.0.0.1", port=0, open_browser=True, width=640, height=480,
             camera_name=None):
    """``luxel view``: load the scene file, print the URL, open a browser, serve until Ctrl-C."""
    import sys
    import webbrowser

    import click

    from ..cli import _first_run_hint, pick_camera
    from ..scene.scene import Scene

    scene = Scene.from_file(path)
    _, camera = pick_camera(scene, path, camera_name)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(message)s"))
    log.addHandler(handler)
    log.setLevel(logging.INFO)
    log.propagate = False
    server = ViewServer(scene, camera, host, port, width, height)
    if not is_loopback(host):
        click.echo(f"luxel view: warning: listening on {host}, not only this machine: anyone "
                   f"who can reach it and has the URL can drive the viewer (for a remote "
                   f"machine an SSH tunnel to 127.0.0.1 is safer)", err=True)
    click.echo(f"luxel view: {server.url}")
    click.echo(f"luxel view: serving {path} at {width}x{height}; Ctrl-C stops it"
               + _first_run_hint("raster", "phong").replace(" (first run: compiling",
                                                            " (the first frame compiles"),
               err=True)
    # Compile (or load) the kernels while the browser starts; its first frame waits for it.
    threading.Thread(target=Session(scene, camera, 8, 8).render, args=(8, 8), daemon=True,
                     name="luxel-view-warm-up").start()
    if open_browser:
        threading.Thread(target=webbrowser.open, args=(server.url,), daemon=True).start()
    try:
        server.serve_forever()
    except KeyboardInterrupt:  # uvicorn re-raises the Ctrl-C it handled, once it has stopped
        stopping.handled()        # the viewer's way to close, not an interruption
    click.echo("luxel view: stopped", err=True)
