"""The records the ray tracer's kernels take, by name (Numba compiles a NamedTuple as the
plain tuple it is, so naming the fields costs nothing at run time).

    Geometry     what rays can hit: the BVH over the triangles, the meshes' vertex
                 attributes and faces, the analytic spheres and shapes (pipeline.py)
    CAMERA_*     offsets of what primary_ray needs of the camera (pipeline.camera_rays)
    TraceOptions how to trace: depth, specular model, shadows, ray cones, shortcuts
"""

from typing import NamedTuple

import numpy as np


class Geometry(NamedTuple):
    """Everything a ray can hit. The first six fields are the BVH's (bvh.BVH), over the
    triangles the tracer does not replace by exact shapes, and the last four its BVH4's
    (bvh.WideBVH), which rays traverse; F faces, V vertices, S analytic spheres, K other
    analytic shapes (shapes.py)."""
    lo: np.ndarray               # float64 (N, 3): BVH node boxes
    hi: np.ndarray               # float64 (N, 3)
    first: np.ndarray            # int32 (N,)
    count: np.ndarray            # int32 (N,)
    order: np.ndarray            # int32 (F,): BVH triangle -> face
    tri: np.ndarray              # float64 (F, 3, 3): the triangles in BVH order
    positions: np.ndarray        # float64 (V, 3): world
    normals: np.ndarray          # float64 (V, 3): world, unit
    uvs: np.ndarray              # float64 (V, 2)
    faces: np.ndarray            # int32 (F, 3): vertex indices
    face_material: np.ndarray    # int32 (F,)
    face_flat: np.ndarray        # bool (F,): shade with the geometric normal
    centres: np.ndarray          # float64 (S, 3): spheres
    radii: np.ndarray            # float64 (S,)
    sphere_material: np.ndarray  # int32 (S,)
    sphere_frame: np.ndarray     # float64 (S, 9): local -> world rotation, row-major
    shapes: np.ndarray           # float64 (K, shapes.SHAPE_SIZE): planes and boxes
    wide_bounds: np.ndarray      # float32 (M, 6, 4): the BVH4 (bvh.WideBVH) over the BVH
    wide_child: np.ndarray       # int32 (M, 4)
    wide_size: np.ndarray        # int32 (M, 4)
    wide_split: np.ndarray       # int32 (N,)


# The camera as primary rays see it (pipeline.camera_rays): float64 (CAMERA_SIZE,), world
# space, read at these offsets (an array, not a record: a parallel loop's arguments cannot
# hold nested tuples). HALF: the image plane's half extents at unit distance
# (tan(fovy/2)·aspect, tan(fovy/2)), or an orthographic camera's half width and height.
CAMERA_EYE, CAMERA_RIGHT, CAMERA_UP, CAMERA_FORWARD = 0, 3, 6, 9  # 3 each
CAMERA_ORTHOGRAPHIC = 12  # 1.0 or 0.0
CAMERA_HALF = 13          # 2
CAMERA_NEAR, CAMERA_FAR = 15, 16
CAMERA_SIZE = 17

TILE_BITS = 3  # pipeline.seen_tiles' tiles are 2**TILE_BITS pixels square


class TraceOptions(NamedTuple):
    """How `trace` follows a ray. spread and width0 describe a pixel's ray cone (radians
    per unit distance, world width at the eye); see_through: some texture has alpha
    (cut-outs are possible); opaque_triangles: every triangle's kt is 0 (shadow rays'
    shortcut, shadows.transmission)."""
    max_depth: int
    specular_model: int
    shadows: bool
    fresnel: bool
    spread: float
    width0: float
    see_through: bool
    opaque_triangles: bool
