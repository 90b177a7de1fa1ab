"""Intel Embree through embreex: the ceiling for primary-ray throughput.

    pip install embreex

``primary_rays`` builds the same rays luxel's ray tracer shoots (one through each pixel
centre of the same camera, SPEC §6); ``Embree(positions, faces).trace(origins, directions)``
finds the first triangle along each. embreex's ``run`` is one serial loop of single-ray
queries that releases the GIL, so ``trace`` splits the rays into ``threads`` contiguous
parts run on that many threads (2: the thread count luxel has).
"""

import math
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np


def available():
    """(True, version) when embreex imports, else (False, why)."""
    try:
        import embreex  # noqa: F401
        from importlib.metadata import version
        return True, f"embreex {version('embreex')}"
    except Exception as exc:
        return False, f"{type(exc).__name__}: {exc}".splitlines()[0]


def primary_rays(camera, width, height):
    """float32 origins and unit directions (H·W, 3), row 0 at the top, through the pixel
    centres of a perspective luxel Camera."""
    V = camera.view_matrix()
    right, up, forward = V[0, :3], V[1, :3], -V[2, :3]
    t = math.tan(camera.fovy / 2.0)
    px = (2.0 * (np.arange(width) + 0.5) / width - 1.0) * t * width / height
    py = (2.0 * (height - np.arange(height) - 0.5) / height - 1.0) * t
    d = (forward + px[None, :, None] * right + py[:, None, None] * up).reshape(-1, 3)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o = np.broadcast_to(camera.eye, d.shape)
    return np.ascontiguousarray(o, np.float32), np.ascontiguousarray(d, np.float32)


class Embree:
    """A triangle mesh in an Embree scene (the BVH is built here, once)."""

    def __init__(self, positions, faces, threads=2):
        from embreex import rtcore_scene
        from embreex.mesh_construction import TriangleMesh
        t = time.perf_counter()
        self.scene = rtcore_scene.EmbreeScene()
        self.mesh = TriangleMesh(self.scene, np.ascontiguousarray(positions, np.float32),
                                 np.ascontiguousarray(faces, np.int32))
        self.scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))  # commit + build
        self.build_seconds = time.perf_counter() - t
        self.threads = threads
        self.pool = ThreadPoolExecutor(threads)

    def trace(self, origins, directions):
        """(primID int32 (N,), −1 on a miss; seconds of the run calls)."""
        parts = np.array_split(np.arange(len(origins)), self.threads)
        spans = [slice(p[0], p[-1] + 1) for p in parts if len(p)]
        t = time.perf_counter()
        ids = list(self.pool.map(lambda s: self.scene.run(origins[s], directions[s]), spans))
        seconds = time.perf_counter() - t
        return np.concatenate(ids), seconds

    def picture(self, origins, directions, width, height):
        """A grey uint8 (H, W, 3) picture, |cos| of the geometric normal and the ray, for
        looking at (untimed; ``trace`` is what is measured)."""
        hit = self.scene.run(origins, directions, output=1)
        n = hit["Ng"] / np.maximum(np.linalg.norm(hit["Ng"], axis=1, keepdims=True), 1e-30)
        grey = np.abs((n * directions).sum(axis=1)) * (hit["primID"] >= 0)
        return np.repeat(np.rint(255 * grey).astype(np.uint8).reshape(height, width, 1), 3, 2)
