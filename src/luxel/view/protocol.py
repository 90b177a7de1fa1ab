"""The viewer's message protocol: what the page (or the notebook widget) may send.

Every message is one JSON object with a ``type``; pydantic checks it against the model
of that type, so an unknown type, an unknown field, a wrong type or a value out of range
is refused with one line (``ProtocolError``) and never reaches the renderer. Numbers
that only steer the camera (a drag of 10^9 pixels, a wild wheel) are clamped instead of
refused: a mouse can produce them.

Client → server: ``hello`` (send the state and a frame), ``orbit`` / ``pan`` (a drag of
dx, dy pixels), ``zoom`` (a wheel's delta), ``reframe``, ``camera`` (eye, target, up set
exactly: for scripts and tests), ``options`` (renderer, shading, specular, cull, term,
samples, shadows, edges), ``light`` (index: on, position or direction), ``material`` (index:
ka, kd, ks, n), ``rest`` (the camera stopped: send the view losslessly), ``save`` (a PNG
of the view to download), ``ack`` (frame id drawn: flow control).

Server → client: ``state`` (the controls' choices and current values), ``frame`` (its
metadata; the image bytes follow as a binary message, or as the widget message's buffer),
``error`` (a refused message, in one line).
"""

import json
import math
from typing import Annotated, Literal, Optional, Union

from pydantic import (BaseModel, BeforeValidator, ConfigDict, Field, TypeAdapter,
                      ValidationError)

MAX_MESSAGE_BYTES = 64 * 1024  # a message is a few hundred bytes; anything longer is refused
DRAG_LIMIT = 10_000.0          # pixels of one drag event, either way (clamped)
WHEEL_LIMIT = 2_000.0          # one wheel event's delta, either way (clamped)
COORDINATE_LIMIT = 1e6         # |x| of a position set by hand
COLOUR_LIMIT = 100.0           # a reflectance channel set by hand
SHININESS_LIMIT = 10_000.0


class ProtocolError(ValueError):
    """A message that is refused; str() is one line saying why."""


def _clamp(limit):
    def clamp(value):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return value  # pydantic refuses it, saying what it expected
        if not math.isfinite(value):
            raise ValueError("must be a finite number")
        return max(-limit, min(limit, float(value)))
    return BeforeValidator(clamp)


Drag = Annotated[float, _clamp(DRAG_LIMIT)]
Wheel = Annotated[float, _clamp(WHEEL_LIMIT)]
Coordinate = Annotated[float, Field(ge=-COORDINATE_LIMIT, le=COORDINATE_LIMIT, allow_inf_nan=False)]
Vector = Annotated[list[Coordinate], Field(min_length=3, max_length=3)]
Channel = Annotated[float, Field(ge=0.0, le=COLOUR_LIMIT, allow_inf_nan=False)]
Colour = Union[Channel, Annotated[list[Channel], Field(min_length=3, max_length=3)]]
Index = Annotated[int, Field(ge=0, le=1_000_000, strict=True)]


class _Message(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Hello(_Message):
    type: Literal["hello"]


class _Drag(_Message):
    dx: Drag = 0.0
    dy: Drag = 0.0


class Orbit(_Drag):
    type: Literal["orbit"]


class Pan(_Drag):
    type: Literal["pan"]


class Zoom(_Message):
    type: Literal["zoom"]
    delta: Wheel


class Reframe(_Message):
    type: Literal["reframe"]


class SetCamera(_Message):
    type: Literal["camera"]
    eye: Vector
    target: Vector
    up: Vector = [0.0, 1.0, 0.0]


class Options(_Message):
    type: Literal["options"]
    renderer: Optional[Literal["raster", "raytrace"]] = None
    shading: Optional[Literal["flat", "gouraud", "phong", "wireframe"]] = None
    specular: Optional[Literal["phong", "blinn"]] = None
    cull: Optional[bool] = None
    term: Optional[Annotated[str, Field(max_length=40)]] = None  # checked against the scene's terms
    samples: Optional[Literal[1, 2, 4, 8, 9, 16]] = None  # checked against the renderer
    shadows: Optional[bool] = None
    edges: Optional[bool] = None


class _Edit(_Message):
    """An edit of the scene's ``index``-th light or material: the fields given change."""
    index: Index


class SetLight(_Edit):
    type: Literal["light"]
    on: Optional[bool] = None
    position: Optional[Vector] = None
    direction: Optional[Vector] = None


class SetMaterial(_Edit):
    type: Literal["material"]
    ka: Optional[Colour] = None
    kd: Optional[Colour] = None
    ks: Optional[Colour] = None
    n: Optional[Annotated[float, Field(ge=0.0, le=SHININESS_LIMIT, allow_inf_nan=False)]] = None


class Rest(_Message):
    type: Literal["rest"]


class Save(_Message):
    type: Literal["save"]


class Ack(_Message):
    type: Literal["ack"]
    frame: Annotated[int, Field(ge=0, strict=True)]


_KINDS = (Hello, Orbit, Pan, Zoom, Reframe, SetCamera, Options, SetLight, SetMaterial, Rest,
          Save, Ack)
Message = Annotated[Union[_KINDS], Field(discriminator="type")]
_MESSAGE = TypeAdapter(Message)
#: The message types, as the ``type`` field names them.
TYPES = tuple(kind.model_fields["type"].annotation.__args__[0] for kind in _KINDS)

#: Messages that move the camera: the frames they cause go as JPEG until the camera rests.
MOVING = (Orbit, Pan, Zoom)

#: The sample counts each renderer takes: the rasterizer's multisampling (as GL's), the
#: ray tracer's jittered square grid per pixel.
SAMPLES = {"raster": (1, 2, 4, 8, 16), "raytrace": (1, 4, 9, 16)}


def parse(text):
    """The Message in ``text`` (a JSON string, bytes or an already decoded dict), or
    ProtocolError with one line: what was wrong, and where."""
    if isinstance(text, (bytes, bytearray)):
        if len(text) > MAX_MESSAGE_BYTES:
            raise ProtocolError(f"message of {len(text)} bytes is longer than {MAX_MESSAGE_BYTES}")
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError:
            raise ProtocolError("message is not UTF-8 text") from None
    if isinstance(text, str):
        if len(text) > MAX_MESSAGE_BYTES:
            raise ProtocolError(f"message of {len(text)} characters is longer than "
                                f"{MAX_MESSAGE_BYTES}")
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ProtocolError(f"not JSON: {exc.msg} at character {exc.pos}") from None
    else:
        data = text
    if not isinstance(data, dict):
        raise ProtocolError(f"a message must be a JSON object, got {type(data).__name__}")
    kind = data.get("type")
    if kind not in TYPES:
        raise ProtocolError(f"unknown message type {kind!r}; one of " + ", ".join(TYPES)
                            if "type" in data else "a message needs a 'type'")
    try:
        return _MESSAGE.validate_python(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"][1:]) or "message"
        more = f" (and {exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
        raise ProtocolError(f"{kind!r} message: {where}: {first['msg']}{more}") from None
