"""The interactive viewer: ``luxel view SCENE`` in a browser, ``lx.show(scene)`` in Jupyter.

server.py   the web server (Starlette on uvicorn): page, static files, WebSocket, token
session.py  one viewer's camera, options and edits; the frame loop (render, cancel, send)
protocol.py the messages a page or widget may send, checked by pydantic
widget.py   lx.show: the same front end as an anywidget, or a still image without one
static/     index.html, page.js, viewer.js (the one front-end module), viewer.css
"""

from pathlib import Path

#: The front end's files, shipped in the package (package data): nothing to build.
STATIC = Path(__file__).resolve().parent / "static"
