"""Cameras whose pixels are known by hand: window x, y equal to world x, y."""

import numpy as np

import luxel as lx


def pixel_camera(W, H, z=10.0, near=0.5, far=100.0):
    """Orthographic camera with window x, y == world x, y."""
    return lx.OrthographicCamera(eye=(W / 2, H / 2, z), target=(W / 2, H / 2, 0.0), up=(0, 1, 0),
                                 height=float(H), near=near, far=far)


def pixel_centres(W, H):
    """Window (x, y) of every pixel centre (y up), (H, W) arrays, row 0 at the top."""
    x = np.arange(W) + 0.5
    y = H - (np.arange(H) + 0.5)
    return np.meshgrid(x, y)
