"""Argument checks shared by the public constructors: each failure is one LuxelError line."""

import math

import numpy as np

from .errors import LuxelError


def vector(owner, name, value, size=3):
    """``value`` as a finite float64 array of ``size`` entries, or a LuxelError naming it."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise LuxelError(f"{owner}: {name} must be {size} numbers, got {value!r}") from None
    if arr.shape != (size,):
        raise LuxelError(f"{owner}: {name} must be {size} numbers, got {value!r}")
    if not np.all(np.isfinite(arr)):
        raise LuxelError(f"{owner}: {name} must be finite, got {value!r}")
    return arr


def colour(owner, name, value):
    """An RGB triple from 3 numbers or one grey level; each channel must be >= 0."""
    if np.ndim(value) == 0:
        value = (value, value, value)
    arr = vector(owner, name, value)
    if np.any(arr < 0):
        raise LuxelError(f"{owner}: {name} must be >= 0 in every channel, got {value!r}")
    return arr


def number(owner, name, value, low=-math.inf, high=math.inf, low_open=False, high_open=False):
    """A finite float in [low, high] (open ends on request)."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise LuxelError(f"{owner}: {name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise LuxelError(f"{owner}: {name} must be a finite number, got {value!r}")
    too_low = x <= low if low_open else x < low
    too_high = x >= high if high_open else x > high
    if too_low or too_high:
        lo = "(" if low_open else "["
        hi = ")" if high_open else "]"
        raise LuxelError(f"{owner}: {name} must be in {lo}{low:g}, {high:g}{hi}, got {value!r}")
    return x


def unit(owner, name, value):
    """A non-zero 3-vector, normalised."""
    arr = vector(owner, name, value)
    n = np.linalg.norm(arr)
    if n == 0:
        raise LuxelError(f"{owner}: {name} must not be the zero vector")
    return arr / n
