"""The Whitted ray tracer (SPEC §6): the same scenes and the same illumination model.

    colour = local + kr · colour(reflected ray) + kt · colour(refracted ray)

where ``local`` is eq. (26) (``shading.illumination.illuminate_parts``) with each light
weighted by how much of it reaches the point along a shadow ray. The recursion is an
explicit stack of pending rays, each with the weight (product of kr / kt on its way
from the eye) its colour is added with — the same sum, no Python recursion.

What a ray hits is hits.py's (triangle meshes through a BVH, bvh/; analytic planes
and boxes, shapes.py), how much of a light reaches a point shadows.py's, and what
lx.explain reads of a pixel terms.py's. Analytic spheres: a node whose
mesh is ``lx.primitives.sphere(...)`` and whose transform keeps it round (rotation,
uniform scale, translation) is traced as the exact sphere, with the exact normal at
every point — the notes' brute-force shading (SPEC §4). ``analytic=False`` traces its
triangles instead.

Inside or outside is decided in one place, ``_orient``: from the sign of the ray
against the geometric normal. Surfaces are two-sided (the normal is turned towards the
incoming ray, as POV-Ray does).
"""

import math

import numpy as np
from numba import njit

from ..shading.illumination import (MAT_FILTER, MAT_IOR, MAT_REFLECTIVITY, MAT_TEXTURE,
                                    MAT_TRANSPARENCY, MAT_WRAP_S, MAT_WRAP_T, illuminate_parts,
                                    material_uv, modulate, wants_terms)
from ..shading.textures import sample
from ..shading.vec import dot, normalize, reflect, refract
from .._numba.borrow import borrow
from .bvh import STACK_SIZE
from .hits import MISS, SHAPE, SPHERE, TRIANGLE, footprint, hit_point, surface, surface_uv, \
    visible_hit
from .records import (CAMERA_EYE, CAMERA_FAR, CAMERA_FORWARD, CAMERA_HALF, CAMERA_NEAR,
                      CAMERA_ORTHOGRAPHIC, CAMERA_RIGHT, CAMERA_UP, TILE_BITS, TraceOptions)
from .shadows import OFFSET, transmission
from .shapes import checker_colour, has_checker, shape_face_id
from .terms import (PATH_LOCAL, PATH_REFLECTED, PATH_REFRACTED, add_to_path, branch_of,
                    clear_terms, first_hit_terms, tag_branch)

STACK = 64          # pending rays per pixel; a ray pushes at most two, so depth <= 30 fits
STACK_FIELDS = 14   # origin (3), direction (3), weight (3), depth, tmin, tmax, cone width,
#                     and (lx.explain only) terms.BRANCH
ANALYTIC_ID = -2    # Frame.face_id of a pixel that sees an analytic sphere


@njit(cache=True)
def _orient(d, ng, n):
    """The one place inside vs outside is decided: a ray arrives from outside when it runs
    against the geometric normal. Returns (entering, ng, n) with both normals turned to
    face the incoming ray (two-sided surfaces)."""
    if dot(d, ng) < 0.0:
        return True, ng, n
    return False, (-ng[0], -ng[1], -ng[2]), (-n[0], -n[1], -n[2])


@njit(cache=True)
def _offset(P, n, delta):
    return (P[0] + delta * n[0], P[1] + delta * n[1], P[2] + delta * n[2])



@njit(cache=True)
def schlick(cos_i, n1, n2):
    """Schlick's approximation of the Fresnel reflectance (SPEC §3 extensions)."""
    r0 = (n1 - n2) / (n1 + n2)
    r0 *= r0
    return r0 + (1.0 - r0) * (1.0 - cos_i) ** 5


@njit(cache=True)
def _push(stack, sp, o, d, w, depth, tmin, tmax, cone):
    stack[sp, 0], stack[sp, 1], stack[sp, 2] = o
    stack[sp, 3], stack[sp, 4], stack[sp, 5] = d
    stack[sp, 6], stack[sp, 7], stack[sp, 8] = w
    stack[sp, 9] = depth
    stack[sp, 10] = tmin
    stack[sp, 11] = tmax
    stack[sp, 12] = cone
    return sp + 1



@njit(cache=True, inline="always")  # one call site (trace_row); a call copies its arguments
def trace(o, d, tmin, tmax, geometry, materials, lights, ambient, background, textures, options,
          stack, visibility, scratch, terms, pixel):
    """The colour seen along one primary ray, and what it hit first (t, face id).

    geometry: records.Geometry; options: records.TraceOptions; textures = (texels, table,
    n_levels, has_alpha); stack float64 (STACK, STACK_FIELDS), visibility float64
    (n_lights, 3) and scratch (the BVH stacks) are scratch space.

    terms: float32 (H, W, path_rows(n_lights)) that gets pixel (row, column)'s terms of
    eq. (26) at the first hit and its colour by path (lx.explain), or NO_TERMS (a render).
    """
    explaining = wants_terms(terms)
    specular_model, see_through = options.specular_model, options.see_through
    texels, table, n_levels, _ = textures
    r = g = b = 0.0
    first_t = math.inf
    first_id = -1
    sp = _push(stack, 0, o, d, (1.0, 1.0, 1.0), 0, tmin, tmax, options.width0)
    tag_branch(terms, stack, 0, 0, PATH_LOCAL, PATH_LOCAL)
    while sp > 0:
        sp -= 1
        path = branch_of(terms, stack, sp)
        o = (stack[sp, 0], stack[sp, 1], stack[sp, 2])
        d = (stack[sp, 3], stack[sp, 4], stack[sp, 5])
        w = (stack[sp, 6], stack[sp, 7], stack[sp, 8])
        depth = int(stack[sp, 9])
        cone = stack[sp, 12]
        t, kind, index, b1, b2 = visible_hit(o, d, stack[sp, 10], stack[sp, 11], geometry,
                                             scratch, materials, textures, see_through)
        if depth == 0:
            first_t = t
            first_id = index if kind == TRIANGLE else (ANALYTIC_ID if kind == SPHERE else -1)
        if kind == MISS:
            r += w[0] * background[0]
            g += w[1] * background[1]
            b += w[2] * background[2]
            if depth > 0 and explaining:  # (a primary ray's background is no path of a surface)
                add_to_path(terms, pixel, path, w, (background[0], background[1], background[2]))
            continue
        P, magnitude = hit_point(o, d, t, kind, index, b1, b2, geometry)
        if depth == 0 and kind == SHAPE:
            first_id = shape_face_id(geometry.shapes[index], int(b1), P)
        ng, n, m = surface(kind, index, b1, b2, P, geometry)
        entering, ng, n = _orient(d, ng, n)
        material = materials[m]
        D = normalize(d)
        V = (-D[0], -D[1], -D[2])
        delta = OFFSET * magnitude
        outside = _offset(P, ng, delta)  # the side the ray came from
        for li in range(lights.shape[0]):
            if options.shadows:
                s = transmission(outside, lights[li], geometry, materials, textures, 0.0,
                                 scratch, see_through, options.opaque_triangles)
                visibility[li, 0], visibility[li, 1], visibility[li, 2] = s
            else:
                visibility[li, 0] = visibility[li, 1] = visibility[li, 2] = 1.0
        base, extra = illuminate_parts(P, n, V, material, lights, ambient, specular_model,
                                       visibility)
        tex = int(material[MAT_TEXTURE])
        cone += options.spread * t * math.sqrt(dot(d, d))  # the pixel's footprint width at P
        texel = (1.0, 1.0, 1.0, 1.0)
        if tex >= 0:
            u, v = surface_uv(kind, index, b1, b2, P, geometry)
            tu, tv = material_uv(material, u, v)
            rho = footprint(kind, index, b1, P, geometry, material, cone, abs(dot(D, n)))
            if kind == SHAPE and has_checker(geometry.shapes[index]):  # the exact pattern
                texel = checker_colour(geometry.shapes[index], tu, tv, int(material[MAT_WRAP_S]),
                                       int(material[MAT_WRAP_T]))
            else:
                texel = sample(texels, table, n_levels, tex, int(material[MAT_FILTER]),
                               int(material[MAT_WRAP_S]), int(material[MAT_WRAP_T]), tu, tv,
                               rho / table[tex, 0, 1], 0.0, 0.0, 0.0)
            local = modulate(texel, base, extra)
        else:
            local = (base[0] + extra[0], base[1] + extra[1], base[2] + extra[2])
        r += w[0] * local[0]
        g += w[1] * local[1]
        b += w[2] * local[2]
        if explaining:
            add_to_path(terms, pixel, path, w, local)
        if depth == 0 and explaining:
            first_hit_terms(terms, pixel, P, n, V, material, lights, ambient, specular_model,
                             visibility, texel)
        if depth >= options.max_depth or sp + 2 > stack.shape[0]:
            continue  # a ray beyond max_depth returns black
        kr = (material[MAT_REFLECTIVITY], material[MAT_REFLECTIVITY + 1],
              material[MAT_REFLECTIVITY + 2])
        kt = (material[MAT_TRANSPARENCY], material[MAT_TRANSPARENCY + 1],
              material[MAT_TRANSPARENCY + 2])
        mirror = reflect(V, n)  # eq. (29) applied to the view direction
        if kt[0] > 0.0 or kt[1] > 0.0 or kt[2] > 0.0:
            ior = material[MAT_IOR]
            eta = 1.0 / ior if entering else ior
            T, ok = refract(D, n, eta)
            if ok:
                f = 0.0
                if options.fresnel:
                    n1, n2 = (1.0, ior) if entering else (ior, 1.0)
                    c = -dot(D, n) if n1 <= n2 else -dot(T, n)
                    f = schlick(c, n1, n2)
                kr = (kr[0] + kt[0] * f, kr[1] + kt[1] * f, kr[2] + kt[2] * f)
                wt = (w[0] * kt[0] * (1.0 - f), w[1] * kt[1] * (1.0 - f), w[2] * kt[2] * (1.0 - f))
                sp = _push(stack, sp, _offset(P, ng, -delta), T, wt, depth + 1, 0.0, math.inf, cone)
            else:  # total internal reflection: the internal mirror ray, at full weight
                sp = _push(stack, sp, outside, mirror, w, depth + 1, 0.0, math.inf, cone)
            tag_branch(terms, stack, sp - 1, depth, path, PATH_REFRACTED)
        if kr[0] > 0.0 or kr[1] > 0.0 or kr[2] > 0.0:
            wr = (w[0] * kr[0], w[1] * kr[1], w[2] * kr[2])
            sp = _push(stack, sp, outside, mirror, wr, depth + 1, 0.0, math.inf, cone)
            tag_branch(terms, stack, sp - 1, depth, path, PATH_REFLECTED)
    return (r, g, b), first_t, first_id


@njit(cache=True)
def _jitter(x, y, k):
    """A deterministic pseudo-random number in [0, 1) from three integers (a hash)."""
    h = (x * 73856093) ^ (y * 19349663) ^ (k * 83492791)
    h = (h ^ (h >> 13)) * 1274126177
    h = h ^ (h >> 16)
    return (h & 0xFFFFFF) / 16777216.0


@njit(cache=True)
def primary_ray(camera, sx, sy, width, height):
    """The ray through window point (sx, sy) (y up) of the same camera the rasterizer uses
    (camera: float64 (CAMERA_SIZE,), read at the records.CAMERA_* offsets) → (origin,
    direction, tmin, tmax). A perspective ray's direction has unit length along forward,
    so t is eye-space depth and [near, far] clips exactly as the rasterizer's planes do."""
    ex = (2.0 * sx / width - 1.0) * camera[CAMERA_HALF]
    ey = (2.0 * sy / height - 1.0) * camera[CAMERA_HALF + 1]
    e, r, u, f = (_vector(camera, CAMERA_EYE), _vector(camera, CAMERA_RIGHT),
                  _vector(camera, CAMERA_UP), _vector(camera, CAMERA_FORWARD))
    near, far = camera[CAMERA_NEAR], camera[CAMERA_FAR]
    if camera[CAMERA_ORTHOGRAPHIC] != 0.0:  # parallel rays from the image plane's point
        o = (e[0] + ex * r[0] + ey * u[0], e[1] + ex * r[1] + ey * u[1],
             e[2] + ex * r[2] + ey * u[2])
        return o, f, near, far
    d = (f[0] + ex * r[0] + ey * u[0], f[1] + ex * r[1] + ey * u[1], f[2] + ex * r[2] + ey * u[2])
    return e, d, near, far


@njit(cache=True)
def _vector(a, k):
    return (a[k], a[k + 1], a[k + 2])


@njit(cache=True)
def _missed_pixel(background, n):
    """trace_row's colour of a pixel whose n rays all meet nothing: trace's sum for a ray
    that misses (weight 1 times the background), clamped, summed and averaged as there."""
    r = g = b = 0.0
    for _ in range(n):
        r += min(max(0.0 + 1.0 * background[0], 0.0), 1.0)
        g += min(max(0.0 + 1.0 * background[1], 0.0), 1.0)
        b += min(max(0.0 + 1.0 * background[2], 0.0), 1.0)
    return r / n, g / n, b / n


@njit(cache=True, nogil=True)
def render_rows(first_task, end_task, tasks, row0, row1, width, height, samples, camera,
                seen, view_projection, geometry, face_ids, materials, lights, ambient, background,
                textures, options, color, depth, face_id, terms, first):
    """Trace image rows [row0, row1) in parallel, ``samples`` x ``samples`` stratified,
    jittered sub-pixel positions per pixel (the pixel centre when samples == 1); write
    color float32 (H, W, 3) (the mean of per-sample colours clamped to [0, 1]), depth
    float32 (H, W) (window z of the first hit at the pixel centre, 1.0 on a miss) and
    face_id int32 (H, W) (face_ids[the Geometry face hit], or ANALYTIC_ID, -1 on a miss).
    seen: uint8, pipeline.seen_tiles: only pixels in its tiles marked 1 are traced, the
    others' rays meet nothing. The rows are dealt to ``tasks`` tasks, one per thread; a
    call runs tasks first_task ... end_task − 1 (schedule.run_parts runs them at once).
    terms: NO_TERMS, or float32 (H, W, path_rows(n_lights)) for lx.explain (samples 1).
    first: the buffers' row 0 is image row ``first`` (they hold a band of the image)."""
    # One task per thread, each tracing every tasks-th row: neighbouring rows cost
    # about the same, so the threads finish together (a contiguous split of the band can
    # give one thread all the rows through a glass sphere and the other plain floor).
    for task in range(first_task, end_task):
        work = (np.empty((STACK, STACK_FIELDS)), np.ones((lights.shape[0], 3)),
                np.empty(STACK_SIZE, np.int32), np.empty(STACK_SIZE))
        for row in range(row0 + task, row1, tasks):
            trace_row(row, width, height, samples, (camera, view_projection, geometry,
                                                    materials, lights, ambient, background,
                                                    textures, seen, face_ids),
                      work, options, color, depth, face_id, terms, row - first)


@njit(cache=True)
def trace_row(row, width, height, samples, scene, work, options, color, depth, face_id, terms,
              out):
    """One image row of `render_rows`, written into row ``out`` of the buffers. scene =
    (camera, view_projection, geometry, materials, lights, ambient, background, textures,
    seen, face_ids), render_rows' arguments; work = this thread's scratch: (ray stack
    float64 (STACK, STACK_FIELDS), light visibility float64 (n_lights, 3), BVH stacks
    int32 (STACK_SIZE,), float64 (STACK_SIZE,)); terms: see trace."""
    # Everything as uncounted views (_numba/borrow.py; our caller keeps the arrays alive):
    # the per-ray calls would otherwise spend much of their time on atomic reference
    # counts of these ~30 arrays.
    camera, view_projection, geometry, materials, lights, ambient, background, textures, \
        seen, face_ids = borrow(scene)
    stack, visibility, nodes, entries = borrow(work)
    terms = borrow(terms)
    scratch = (nodes, entries)
    j = height - 1 - row  # window y from the bottom
    n = samples * samples
    # With several samples, one more ray through the pixel centre (depth 0, no shadows)
    # gives the pixel's depth and face id; with one, its only ray does.
    rays = n + 1 if samples != 1 else 1
    centre_options = TraceOptions(0, options.specular_model, False, False, options.spread,
                                  options.width0, options.see_through, options.opaque_triangles)
    missed = _missed_pixel(background, n)
    seen_row = seen[j >> TILE_BITS]
    for i in range(width):
        if not seen_row[i >> TILE_BITS]:  # every ray of the pixel meets nothing
            face_id[out, i] = -1
            depth[out, i] = 1.0
            color[out, i, 0], color[out, i, 1], color[out, i, 2] = missed
            continue
        r = g = b = 0.0
        for k in range(rays):  # one call site for trace, which is inlined
            if k == n:
                fx = fy = 0.5
                ray_options = centre_options
            else:
                ray_options = options
                if samples == 1:
                    fx = fy = 0.5
                else:
                    sy, sx = divmod(k, samples)
                    fx = (sx + _jitter(i, j, 2 * k)) / samples
                    fy = (sy + _jitter(i, j, 2 * k + 1)) / samples
            o, d, tmin, tmax = primary_ray(camera, i + fx, j + fy, width, height)
            if wants_terms(terms):
                clear_terms(terms, (out, i), lights.shape[0])
            c, t, fid = trace(o, d, tmin, tmax, geometry, materials, lights, ambient,
                              background, textures, ray_options, stack, visibility, scratch,
                              terms, (out, i))
            if k < n:
                r += min(max(c[0], 0.0), 1.0)
                g += min(max(c[1], 0.0), 1.0)
                b += min(max(c[2], 0.0), 1.0)
            if k == rays - 1:  # the pixel centre's ray
                face_id[out, i] = fid if fid < 0 else face_ids[fid]
                depth[out, i] = 1.0
                if fid != -1:
                    P = (o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2])
                    M = view_projection
                    cz = M[2, 0] * P[0] + M[2, 1] * P[1] + M[2, 2] * P[2] + M[2, 3]
                    cw = M[3, 0] * P[0] + M[3, 1] * P[1] + M[3, 2] * P[2] + M[3, 3]
                    depth[out, i] = 0.5 * (cz / cw + 1.0)
        color[out, i, 0] = r / n
        color[out, i, 1] = g / n
        color[out, i, 2] = b / n

