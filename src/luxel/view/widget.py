"""``lx.show``: the viewer in a Jupyter notebook.

With anywidget installed, ``show`` returns a live widget: the page's own front end
(static/viewer.js, its default export is anywidget's entry point) drawing frames that a
``session.FrameLoop`` renders in the kernel, over the widget's messages instead of a
WebSocket — the same controls, keys and frames as ``luxel view``. Its display also
carries a PNG of the first view, so a notebook saved or converted without the widget
still shows the picture. Without anywidget, ``show`` returns a ``Still``: that picture
and a one-line hint.
"""

import base64
import io

from PIL import Image

from . import STATIC
from .session import FrameLoop, Session

HINT = "lx.show: a still image; pip install anywidget (luxel[notebook]) for the interactive viewer"


def _png(pixels):
    buffer = io.BytesIO()
    Image.fromarray(pixels).save(buffer, format="PNG")
    return buffer.getvalue()


class Still:
    """What ``lx.show`` returns without a widget library: the view as a picture, a hint."""

    def __init__(self, pixels):
        self.pixels = pixels

    def _repr_png_(self):
        return _png(self.pixels)

    def _repr_html_(self):
        data = base64.b64encode(self._repr_png_()).decode("ascii")
        return (f'<img src="data:image/png;base64,{data}" alt="luxel view">'
                f"<div><small>{HINT}</small></div>")

    def __repr__(self):
        return HINT


_WIDGET = None


def _widget_class():
    """The anywidget class, made on first use (anywidget is optional); None without it."""
    global _WIDGET
    if _WIDGET is None:
        try:
            import anywidget
        except ImportError:
            return None

        class ViewerWidget(anywidget.AnyWidget):
            """A live luxel viewer in a notebook (see luxel.view.widget)."""

            _esm = (STATIC / "viewer.js").read_text(encoding="utf-8")
            _css = (STATIC / "viewer.css").read_text(encoding="utf-8")

            def __init__(self, session, **kwargs):
                super().__init__(**kwargs)
                self.session = session
                self.frames = FrameLoop(session, self._transmit).start()
                self.on_msg(self._receive)

            def _transmit(self, meta, data):  # on the frame loop's thread
                self.send(meta, None if data is None else [data])

            def _receive(self, _, content, buffers):
                self.frames.post(content)

            def close(self):
                self.frames.close()
                super().close()

            def _repr_mimebundle_(self, **kwargs):
                shown = super()._repr_mimebundle_(**kwargs)
                if shown is None:
                    return None
                data, metadata = shown
                data["image/png"] = _png(self.session.render(self.session.width,
                                                             self.session.height))
                return data, metadata

        _WIDGET = ViewerWidget
    return _WIDGET


def show(scene, camera=None, width=640, height=480, **render_options):
    """The interactive viewer of ``scene`` in a notebook: orbit (drag), pan (right or
    shift drag), zoom (wheel), the renderer, shading, specular, culling and term controls,
    lights and materials, and the keys of ``luxel view``. ``camera``: where it starts
    (default: the scene's first camera, or one that frames the scene); render options as
    ``lx.render`` takes them (renderer, shading, specular, cull_backfaces, samples,
    shadows, max_depth, fresnel). Edits change the viewer's copy of the scene, never
    ``scene`` itself. Without anywidget: a still image of that view and a one-line hint.
    """
    session = Session(scene, camera, width, height, **render_options)
    widget = _widget_class()
    if widget is None:
        return Still(session.render(width, height))
    return widget(session)
