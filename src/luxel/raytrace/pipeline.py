"""From a Scene to traced pixels: gather the geometry, build the BVH, trace row bands.

    prepare (spheres + planes and boxes + triangles + BVH) → camera rays → trace (trace.py)
    → Frame
"""

import math
import weakref

import numpy as np

from .._numba.schedule import run_parts, thread_count
from ..geometry.primitives import plane_frame
from ..shading.illumination import MAT_TEXTURE, MAT_TRANSPARENCY, NO_TERMS
from .bvh import WIDTH, build_bvh, build_wide
from .records import CAMERA_HALF, TILE_BITS, Geometry, TraceOptions
from .shapes import BOX, BOX_TO_WORLD, SHAPE_SIZE, SHAPE_TYPE, pack_box, pack_plane
from .trace import render_rows

BANDS = 32  # row bands traced one after another, so a progress callback can report


def _analytic_sphere(node, M):
    """(centre, radius, rotation) when node's mesh is a sphere primitive that M keeps round."""
    source = node.mesh.source or {}
    if source.get("primitive") != "sphere":
        return None
    A = M[:3, :3]
    scale = np.cbrt(abs(np.linalg.det(A)))
    if scale == 0 or not np.allclose(A.T @ A, scale * scale * np.eye(3), atol=1e-9 * scale * scale):
        return None  # an ellipsoid: trace its triangles
    if not np.allclose(M[3], (0, 0, 0, 1)):
        return None
    return M[:3, 3], float(source.get("radius", 1.0)) * scale, A / scale


def _analytic_plane(draw, node, M, material, face_id):
    """The shapes.py row of an infinite_plane primitive under M (None for any other mesh):
    its plane and (u, v) frame carried by M, and its material's checker if it has one."""
    source = node.mesh.source or {}
    if source.get("primitive") != "infinite_plane":
        return None
    origin, u, v = plane_frame(np.asarray(source["normal"], float), float(source["offset"]))
    A = M[:3, :3]
    origin, u, v = A @ origin + M[:3, 3], A @ u, A @ v
    normal = np.cross(u, v)
    normal /= np.linalg.norm(normal)
    checker = None
    tex = int(draw.materials[material, MAT_TEXTURE])
    spec = (draw.textures[tex].source or {}).get("checker") if tex >= 0 else None
    if spec is not None:
        colours = [tuple(c) + (1.0,) * (4 - len(c)) for c in spec["colors"]]
        checker = (spec["squares"], colours[0], colours[1])
    return pack_plane(material, face_id, normal, float(normal @ origin), origin, u, v, checker)


def _analytic_box(node, M, material, face_id):
    """The shapes.py row of a cube primitive under an invertible affine M (else None)."""
    source = node.mesh.source or {}
    if source.get("primitive") != "cube" or not np.allclose(M[3], (0, 0, 0, 1)):
        return None
    h = 0.5 * float(source.get("size", 2.0))
    to_world = M @ np.diag([h, h, h, 1.0])
    if abs(np.linalg.det(to_world[:3, :3])) < 1e-300:
        return None
    return pack_box(material, face_id, to_world)


def prepare_geometry(draw, analytic):
    """The records.Geometry trace.py reads: BVH arrays over the triangles, the meshes'
    vertex attributes, the faces (with material and flat flag), the analytic spheres and
    the other analytic shapes (shapes.py) — and face_ids, the DrawList face of each face
    id the tracer reports. Infinite planes are always
    exact (they have no triangles to trace); spheres and boxes when ``analytic``."""
    keep = np.ones(len(draw.faces), bool)
    centres, radii, materials, frames, shapes, shape_faces = [], [], [], [], [], []
    n_faces = len(draw.faces)
    for node, M, start, end in draw.parts:
        if end == start:
            continue
        material = draw.face_material[start]
        # Shapes report face ids after the BVH's (fewer than n_faces), mapped below.
        first_id = n_faces + sum(len(f) for f in shape_faces)
        row = _analytic_plane(draw, node, M, material, first_id)
        if row is None and analytic:
            row = _analytic_box(node, M, material, first_id)
        if row is not None:
            keep[start:end] = False
            shapes.append(row)
            shape_faces.append(np.arange(start, end))
            continue
        sphere = _analytic_sphere(node, M) if analytic else None
        if sphere is None:
            continue
        keep[start:end] = False
        centres.append(sphere[0])
        radii.append(sphere[1])
        materials.append(material)
        frames.append(sphere[2].ravel())
    faces = np.ascontiguousarray(draw.faces[keep]) if not keep.all() else draw.faces
    bvh = build_bvh(draw.positions, faces)
    # The BVH reports faces of `faces`; map them back to DrawList faces.
    face_ids = np.nonzero(keep)[0].astype(np.int32)
    mapped = np.zeros(n_faces + sum(len(f) for f in shape_faces), np.int32)
    mapped[:len(face_ids)] = face_ids
    mapped[n_faces:] = np.concatenate(shape_faces) if shape_faces else []
    return Geometry(*bvh, draw.positions, draw.normals, draw.uvs, draw.faces[face_ids],
            draw.face_material[face_ids], draw.face_flat[face_ids],
            np.array(centres, np.float64).reshape(-1, 3), np.array(radii, np.float64),
            np.array(materials, np.int32), np.array(frames, np.float64).reshape(-1, 9),
            np.array(shapes, np.float64).reshape(-1, SHAPE_SIZE), *build_wide(bvh)), mapped


_PREPARED = {}  # (id(positions), id(faces), analytic) -> (weakrefs, prepared)


def cached_geometry(draw, analytic):
    """prepare_geometry, reused while the DrawList's (read-only, cached by Scene.flatten)
    arrays are the same objects — so a BVH is built once per scene, not once per frame.
    Returns (geometry, face_ids, the material indices the triangles use): what a frame
    needs of the geometry, none of it recomputed per frame."""
    key = (id(draw.positions), id(draw.faces), bool(analytic))
    hit = _PREPARED.get(key)
    if hit is not None and hit[0][0]() is draw.positions and hit[0][1]() is draw.faces:
        return hit[1]
    geometry, face_ids = prepare_geometry(draw, analytic)
    prepared = (geometry, face_ids, np.unique(geometry.face_material))
    if len(_PREPARED) >= 4:
        _PREPARED.pop(next(iter(_PREPARED)))
    _PREPARED[key] = ((weakref.ref(draw.positions), weakref.ref(draw.faces)), prepared)
    return prepared


def camera_rays(camera, width, height):
    """float64 (records.CAMERA_SIZE,): what trace.primary_ray needs of this camera and image."""
    V = camera.view_matrix()
    right, up, back = V[0, :3], V[1, :3], V[2, :3]
    aspect = width / height
    if camera.orthographic:
        half = (camera.height / 2.0 * aspect, camera.height / 2.0)
    else:
        t = math.tan(camera.fovy / 2.0)
        half = (t * aspect, t)
    return np.concatenate([camera.eye, right, up, -back, [1.0 if camera.orthographic else 0.0],
                           half, [camera.near, camera.far]])  # at records.CAMERA_* offsets


def _boxes(geometry, most=256):
    """Boxes (lo (K, 3), hi (K, 3)) that hold everything a ray can hit — the BVH4's child
    boxes a few levels down (at most about `most` of them; a leaf where the tree ends
    first), each sphere's and each analytic box's — or None when something has no box
    (an infinite plane)."""
    lo, hi = [], []
    bounds, child, size = geometry.wide_bounds, geometry.wide_child, geometry.wide_size
    nodes = np.zeros(1 if bounds.shape[0] else 0, np.int64)
    while len(nodes):
        real = np.isfinite(bounds[nodes, 0, :])          # (n, WIDTH); an empty lane is inf
        inner = real & (size[nodes] == 0)
        last = not inner.any() or inner.sum() * WIDTH > most
        keep = real if last else real & ~inner           # these lanes' boxes are the answer
        lo.append(bounds[nodes, 0:3, :].transpose(0, 2, 1)[keep])
        hi.append(bounds[nodes, 3:6, :].transpose(0, 2, 1)[keep])
        nodes = np.zeros(0, np.int64) if last else child[nodes][inner].astype(np.int64)
    for c, r in zip(geometry.centres, geometry.radii):
        lo.append((c - r)[None])
        hi.append((c + r)[None])
    cube = np.array([[(k >> a) & 1 for a in range(3)] for k in range(8)], float) * 2.0 - 1.0
    for row in geometry.shapes:
        if row[SHAPE_TYPE] != BOX:
            return None  # an infinite plane: seen everywhere
        M = row[BOX_TO_WORLD:BOX_TO_WORLD + 12].reshape(3, 4)
        corners = cube @ M[:, :3].T + M[:, 3]
        lo.append(corners.min(axis=0)[None])
        hi.append(corners.max(axis=0)[None])
    if not lo:
        return np.zeros((0, 3)), np.zeros((0, 3))
    return np.concatenate(lo).astype(np.float64), np.concatenate(hi).astype(np.float64)


def seen_tiles(geometry, camera, width, height):
    """uint8 (ceil(H / T), ceil(W / T)), T = 2**TILE_BITS: 1 at each tile of T x T pixels
    whose rays may meet something (row k: window y from k T up, as trace.primary_ray
    takes it), 0 where every ray of every pixel meets nothing and sees the background —
    those pixels are not traced. A tile is seen when it touches the screen rectangle of
    the projected corners of one of `_boxes`, widened by two pixels (a ray may be
    jittered up to a pixel off its pixel's centre; the projection's own rounding is
    ~1e-16 of a pixel). A perspective camera sees a box that is in front of the eye
    within the projection of its corners (the box is convex); a box wholly behind the
    eye is never seen (rays start at t = near > 0); one reaching behind it, or an
    infinite plane, makes every tile seen."""
    T = 1 << TILE_BITS
    ty, tx = -(-height // T), -(-width // T)
    everywhere = np.ones((ty, tx), np.uint8)
    boxes = _boxes(geometry)
    if boxes is None:
        return everywhere
    lo, hi = boxes
    pick = np.array([[(k >> a) & 1 for a in range(3)] for k in range(8)], bool)
    corners = np.where(pick[None], hi[:, None], lo[:, None])   # (K, 8, 3)
    V = camera.view_matrix()
    v = corners - camera.eye
    ex, ey, ahead = v @ V[0, :3], v @ V[1, :3], -(v @ V[2, :3])
    if not camera.orthographic:
        front = ahead > 0.0
        if (front.any(axis=1) & ~front.all(axis=1)).any():
            return everywhere   # a box reaching behind the eye
        keep = front.all(axis=1)
        ex, ey = ex[keep] / ahead[keep], ey[keep] / ahead[keep]
    half = camera_rays(camera, width, height)[CAMERA_HALF:CAMERA_HALF + 2]
    with np.errstate(all="ignore"):
        sx = (ex / half[0] + 1.0) * (0.5 * width)   # primary_ray's map, inverted
        sy = (ey / half[1] + 1.0) * (0.5 * height)
    if not (np.isfinite(sx).all() and np.isfinite(sy).all()):
        return everywhere
    seen = np.zeros((ty + 1, tx + 1), np.int64)      # a difference array of the rectangles
    if len(sx):
        i0 = np.clip(np.floor(sx.min(axis=1)) - 2, 0, width).astype(np.int64)
        i1 = np.clip(np.ceil(sx.max(axis=1)) + 2, 0, width).astype(np.int64)
        j0 = np.clip(np.floor(sy.min(axis=1)) - 2, 0, height).astype(np.int64)
        j1 = np.clip(np.ceil(sy.max(axis=1)) + 2, 0, height).astype(np.int64)
        on = (i0 < i1) & (j0 < j1)
        x0, x1 = i0[on] >> TILE_BITS, ((i1[on] - 1) >> TILE_BITS) + 1   # tiles [x0, x1)
        y0, y1 = j0[on] >> TILE_BITS, ((j1[on] - 1) >> TILE_BITS) + 1
        for y, x, w in ((y0, x0, 1), (y0, x1, -1), (y1, x0, -1), (y1, x1, 1)):
            np.add.at(seen, (y, x), w)
    return np.ascontiguousarray(seen.cumsum(axis=0).cumsum(axis=1)[:ty, :tx] > 0, np.uint8)


def render_raytrace(draw, camera, width, height, specular_model, background, max_depth=5,
                    samples=1, shadows=True, fresnel=False, analytic=True, progress=None,
                    terms=None, rows=None):
    """Trace the scene → (color float32 (H, W, 3), depth float32 (H, W), face_id int32 (H, W)).
    terms: None, or float32 (H, W, terms.path_rows(n_lights)) for lx.explain (samples 1).
    rows = (first, end): only image rows [first, end) of the frame (each pixel's rays are
    the whole frame's, so they are those rows' bits), None: all of them."""
    geometry, face_ids, triangle_materials = cached_geometry(draw, analytic)
    texels, table, n_levels, has_alpha = draw.packed_textures
    # A pixel's ray cone: its angle (perspective) or its width (orthographic).
    if camera.orthographic:
        spread, width0 = 0.0, camera.height / height
    else:
        spread, width0 = 2.0 * math.tan(camera.fovy / 2.0) / height, 0.0
    # Two facts that let shadow rays take shortcuts (shadows.transmission): no texel can be
    # cut out, and no triangle lets light through.
    see_through = bool(has_alpha.any())
    kt = draw.materials[:, MAT_TRANSPARENCY:MAT_TRANSPARENCY + 3]
    opaque_triangles = not (kt[triangle_materials] != 0.0).any()
    options = TraceOptions(int(max_depth), int(specular_model), bool(shadows), bool(fresnel),
                           float(spread), float(width0), see_through, bool(opaque_triangles))
    first, end = (0, height) if rows is None else rows
    # every pixel of the band is written by trace_row: no fill first
    color = np.empty((end - first, width, 3), np.float32)
    depth = np.empty((end - first, width), np.float32)
    face_id = np.empty((end - first, width), np.int32)
    view_projection = camera.projection_matrix(width / height) @ camera.view_matrix()
    rays = camera_rays(camera, width, height)
    # lx.explain's terms are written by every ray, so it traces every pixel
    seen = seen_tiles(geometry, camera, width, height) if terms is None else \
        np.ones((-(-height >> TILE_BITS), -(-width >> TILE_BITS)), np.uint8)
    bands = np.linspace(first, end, min(BANDS, end - first) + 1).astype(int)
    for k in range(len(bands) - 1):
        tasks = thread_count(int(bands[k + 1] - bands[k]))
        run_parts(render_rows, tasks, tasks, int(bands[k]), int(bands[k + 1]), width, height,
                  int(samples), rays, seen, view_projection, geometry, face_ids,
                  draw.materials, draw.lights, draw.ambient, background,
                  (texels, table, n_levels, has_alpha), options, color, depth, face_id,
                  NO_TERMS if terms is None else terms, first)
        if progress is not None:
            progress(bands[k + 1] - first, end - first)
    return color, depth, face_id
