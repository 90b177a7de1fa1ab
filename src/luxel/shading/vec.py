"""Vector maths on 3-tuples of floats, plus the two laws of optics (eq. 27, 28-29).

Tuples keep the per-pixel and per-ray kernels allocation-free under Numba; with
``NUMBA_DISABLE_JIT=1`` the same functions run as plain Python.
"""

import math

from numba import njit


@njit(cache=True)
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True)
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True)
def mul(a, s):
    """Scale vector ``a`` by the scalar ``s``."""
    return (a[0] * s, a[1] * s, a[2] * s)


@njit(cache=True)
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True)
def length(a):
    return math.sqrt(dot(a, a))


@njit(cache=True, error_model="numpy")
def normalize(a):
    """``a / |a|``; the zero vector stays zero (a degenerate normal lights nothing)."""
    n = length(a)
    if n == 0.0:
        return (0.0, 0.0, 0.0)
    return (a[0] / n, a[1] / n, a[2] / n)


@njit(cache=True)
def reflect(L, N):
    """Mirror the unit vector ``L`` about the unit normal ``N``: R = 2 N (N·L) − L, eq. (28)(29).

    ``L`` points away from the surface (towards the light, or towards the viewer for a
    mirror ray's reversed incoming direction); so does ``R``.
    """
    k = 2.0 * dot(N, L)
    return (k * N[0] - L[0], k * N[1] - L[1], k * N[2] - L[2])


@njit(cache=True)
def refract(I, N, eta):
    """Snell's law in vector form, eq. (27): the refracted direction of incident ``I``.

    ``I`` is the unit incident direction (travelling towards the surface), ``N`` the unit
    normal on the side ``I`` comes from (N·I <= 0) and ``eta`` = ηi / ηr. Returns
    ``(T, ok)``; ``ok`` is False on total internal reflection, when T is meaningless.
    T = η I + (η c − sqrt(1 − η²(1 − c²))) N with c = −N·I.
    """
    c = -dot(N, I)
    k = 1.0 - eta * eta * (1.0 - c * c)
    if k < 0.0:
        return (0.0, 0.0, 0.0), False
    s = eta * c - math.sqrt(k)
    return (eta * I[0] + s * N[0], eta * I[1] + s * N[1], eta * I[2] + s * N[2]), True
