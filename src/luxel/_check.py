"""Argument checks shared by the public constructors: each failure is one LuxelError line."""

import math

import numpy as np

from .errors import LuxelError


def shown(value, limit=60):
    """``repr(value)`` for a message: one line, at most ``limit`` characters (a long value is
    cut in the middle, so both ends show)."""
    text = " ".join(repr(value).split())
    if len(text) <= limit:
        return text
    half = (limit - 5) // 2
    return f"{text[:half]} ... {text[-half:]}"


def vector(owner, name, value, size=3, given=None):
    """``value`` as a finite float64 array of ``size`` entries, or a LuxelError naming it
    (``given``: what the caller was passed, when ``value`` is derived from it)."""
    given = value if given is None else given
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise LuxelError(f"{owner}: {name} must be {size} numbers, got {shown(given)}") from None
    if arr.shape != (size,):
        raise LuxelError(f"{owner}: {name} must be {size} numbers, got {shown(given)}")
    if not np.all(np.isfinite(arr)):
        raise LuxelError(f"{owner}: {name} must be finite, got {shown(given)}")
    return arr


def colour(owner, name, value):
    """An RGB triple from 3 numbers or one grey level; each channel must be >= 0."""
    given = value
    if np.ndim(value) == 0:
        value = (value, value, value)
    arr = vector(owner, name, value, given=given)
    if np.any(arr < 0):
        raise LuxelError(f"{owner}: {name} must be >= 0 in every channel, got {shown(given)}")
    return arr


def number(owner, name, value, low=-math.inf, high=math.inf, low_open=False, high_open=False,
           unit=""):
    """A finite float in [low, high] (open ends on request); ``unit`` is added to the range
    in the message (e.g. " radians; ...")."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise LuxelError(f"{owner}: {name} must be a number, got {shown(value)}") from None
    if not math.isfinite(x):
        raise LuxelError(f"{owner}: {name} must be a finite number, got {shown(value)}")
    too_low = x <= low if low_open else x < low
    too_high = x >= high if high_open else x > high
    if too_low or too_high:
        lo = "(" if low_open else "["
        hi = ")" if high_open else "]"
        raise LuxelError(f"{owner}: {name} must be in {lo}{low:g}, {high:g}{hi}{unit}, "
                         f"got {shown(value)}")
    return x


def count(owner, name, value, **bounds):
    """A whole number within ``bounds`` (`number`'s), as an int."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise LuxelError(f"{owner}: {name} must be a whole number, got {shown(value)}")
    x = number(owner, name, value, **bounds)
    if x != math.floor(x):
        raise LuxelError(f"{owner}: {name} must be a whole number, got {shown(value)}")
    return int(x)


def unit(owner, name, value):
    """A non-zero 3-vector, normalised."""
    arr = vector(owner, name, value)
    n = np.linalg.norm(arr)
    if n == 0:
        raise LuxelError(f"{owner}: {name} must not be the zero vector")
    return arr / n
