"""The Whitted ray tracer (SPEC §6): the same scenes and the same illumination model.

    colour = local + kr · colour(reflected ray) + kt · colour(refracted ray)

where ``local`` is eq. (26) (``shading.illumination.illuminate_parts``) with each light
weighted by how much of it reaches the point along a shadow ray. The recursion is an
explicit stack of pending rays, each with the weight (product of kr / kt on its way
from the eye) its colour is added with — the same sum, no Python recursion.

Geometry: triangle meshes through a BVH (bvh.py), analytic planes and boxes (shapes.py),
and analytic spheres: a node whose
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
from numba import njit, prange

from ..shading.illumination import (LIGHT_POSITION, LIGHT_TERMS, LT_ATTENUATION, LT_DIFFUSE,
                                    LT_N_DOT_L, LT_R_DOT_V, LT_SPECULAR, LT_VISIBLE, MAT_FILTER,
                                    MAT_IOR, MAT_REFLECTIVITY, MAT_TEXTURE, MAT_TRANSPARENCY,
                                    MAT_UV, MAT_WRAP_S, MAT_WRAP_T, TERM_AMBIENT, TERM_DIFFUSE,
                                    TERM_EMISSION, TERM_LIGHTS, TERM_SPECULAR, area_point,
                                    area_samples, direct_light, illuminate_parts, incidence,
                                    light_factors, material_uv, modulate, point_incidence,
                                    term_rows, wants_terms)
from ..shading.textures import sample
from ..shading.vec import cross, dot, normalize, reflect, refract, sub
from .._numba.borrow import borrow
from .bvh import STACK_SIZE, any_hit_stack, closest_hit_stack
from .intersect import ray_sphere
from .shapes import (SHAPE_MATERIAL, checker_colour, has_checker, intersect_shape, shape_face_id,
                     shape_normal, shape_point, shape_uv, shape_uv_density)

MISS = 0
TRIANGLE = 1
SPHERE = 2
SHAPE = 3  # a plane or a box of shapes.py

STACK = 64          # pending rays per pixel; a ray pushes at most two, so depth <= 30 fits
STACK_FIELDS = 14   # origin (3), direction (3), weight (3), depth, tmin, tmax, cone width,
BRANCH = 13         # and (lx.explain only) which ray of the first hit it descends from:
PATH_LOCAL, PATH_REFLECTED, PATH_REFRACTED = 0, 1, 2  # (the first hit's own local colour)
SHADOW_STEPS = 32   # transparent surfaces one shadow ray may cross
ANALYTIC_ID = -2    # Frame.face_id of a pixel that sees an analytic sphere

# Secondary rays start OFFSET * M off their surface, and shadow rays end OFFSET * M' short
# of their light (SPEC §6), M the magnitude of the numbers the hit point was computed from
# (`hit_point`) and M' the light position's. The hit point is then within a few ulps of M
# of the true surface, and tracing a ray from it against its own surface again errs by
# about c ulps(M) / sin(theta) (c ~ 10 roundings, theta a triangle's smallest angle);
# 2**-36 M is 2**17 ulps of M, so even a sliver of 0.01 degrees does not hit itself —
# and nothing depends on the size of the scene: a unit sphere's rays start 1.5e-11 off it
# beside any floor (Wächter and Binder, Ray Tracing Gems ch. 6; pbrt's error bounds).
OFFSET = 2.0 ** -36


# Per-ray helpers that take the whole geometry tuple (17 arrays) are inlined: Numba passes
# an array as ~9 separate words, so a call would copy ~140 words each time — measured,
# that copying was a third of a glass-sphere pixel's time.

@njit(cache=True, inline="always")
def nearest_hit(o, d, tmin, tmax, geometry, scratch):
    """The closest surface along o + t d, tmin < t < tmax → (t, kind, index, b1, b2).
    scratch: the BVH traversal stacks (int32 (STACK_SIZE,), float64 (STACK_SIZE,))."""
    lo, hi, first, count, order, tri, _, _, _, _, _, _, centres, radii, _, _, shapes = geometry
    t, face, b1, b2 = closest_hit_stack(lo, hi, first, count, order, tri, o, d, tmin, tmax,
                                        scratch[0], scratch[1])
    kind = TRIANGLE if face >= 0 else MISS
    index = face
    limit = t if kind == TRIANGLE else tmax
    for s in range(radii.shape[0]):
        ts = ray_sphere(o, d, (centres[s, 0], centres[s, 1], centres[s, 2]), radii[s], tmin, limit)
        if ts < limit:
            t, kind, index, limit = ts, SPHERE, s, ts
    for s in range(shapes.shape[0]):  # b1 is the face of a shape that was hit
        ts, side = intersect_shape(shapes[s], o, d, tmin, limit)
        if ts < limit:
            t, kind, index, limit, b1 = ts, SHAPE, s, ts, float(side)
    return t, kind, index, b1, b2


@njit(cache=True, inline="always")
def material_of(kind, index, geometry):
    """The material index of a (TRIANGLE, SPHERE or SHAPE) hit."""
    if kind == SHAPE:
        return int(geometry[16][index, SHAPE_MATERIAL])
    return geometry[14][index] if kind == SPHERE else geometry[10][index]


@njit(cache=True, inline="always")
def surface(kind, index, b1, b2, P, geometry):
    """At hit point P: (geometric normal, shading normal, material index)."""
    _, _, _, _, _, _, positions, normals, _, faces, face_material, face_flat, centres, _, \
        sphere_material, _, shapes = geometry
    if kind == SHAPE:
        n = shape_normal(shapes[index], int(b1))
        return n, n, int(shapes[index, SHAPE_MATERIAL])
    if kind == SPHERE:
        n = normalize(sub(P, (centres[index, 0], centres[index, 1], centres[index, 2])))
        return n, n, sphere_material[index]
    i, j, k = faces[index, 0], faces[index, 1], faces[index, 2]
    a = (positions[i, 0], positions[i, 1], positions[i, 2])
    b = (positions[j, 0], positions[j, 1], positions[j, 2])
    c = (positions[k, 0], positions[k, 1], positions[k, 2])
    ng = normalize(cross(sub(b, a), sub(c, a)))
    if face_flat[index]:
        return ng, ng, face_material[index]
    b0 = 1.0 - b1 - b2
    n = normalize((b0 * normals[i, 0] + b1 * normals[j, 0] + b2 * normals[k, 0],
                   b0 * normals[i, 1] + b1 * normals[j, 1] + b2 * normals[k, 1],
                   b0 * normals[i, 2] + b1 * normals[j, 2] + b2 * normals[k, 2]))
    return ng, n, face_material[index]


@njit(cache=True, inline="always")
def hit_point(o, d, t, kind, index, b1, b2, geometry):
    """The hit point of o + t d and M, the magnitude of the numbers it is computed from
    (see OFFSET). It is recomputed from the surface, not the ray, so its error is a few
    ulps of M whatever the ray's origin: a triangle's from its barycentrics (Wächter and
    Binder), a sphere's projected onto the sphere (pbrt), a shape's onto its face."""
    _, _, _, _, _, _, positions, _, _, faces, _, _, centres, radii, _, _, shapes = geometry
    if kind == SHAPE:
        return shape_point(shapes[index], int(b1), o, d, t)
    if kind == SPHERE:
        c = (centres[index, 0], centres[index, 1], centres[index, 2])
        v = sub((o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]), c)
        k = radii[index] / math.sqrt(dot(v, v))
        M = max(abs(c[0]), abs(c[1]), abs(c[2])) + radii[index]
        return (c[0] + k * v[0], c[1] + k * v[1], c[2] + k * v[2]), M
    i, j, k = faces[index, 0], faces[index, 1], faces[index, 2]
    b0 = 1.0 - b1 - b2
    a = (positions[i, 0], positions[i, 1], positions[i, 2])
    b = (positions[j, 0], positions[j, 1], positions[j, 2])
    c = (positions[k, 0], positions[k, 1], positions[k, 2])
    M = max(max(abs(a[0]), abs(a[1]), abs(a[2])), max(abs(b[0]), abs(b[1]), abs(b[2])),
            max(abs(c[0]), abs(c[1]), abs(c[2])))
    return (b0 * a[0] + b1 * b[0] + b2 * c[0], b0 * a[1] + b1 * b[1] + b2 * c[1],
            b0 * a[2] + b1 * b[2] + b2 * c[2]), M


@njit(cache=True)
def surface_uv(kind, index, b1, b2, P, geometry):
    """The (u, v) of the surface at hit point P (only textured materials need it)."""
    _, _, _, _, _, _, _, _, uvs, faces, _, _, centres, _, _, sphere_frame, shapes = geometry
    if kind == SHAPE:
        return shape_uv(shapes[index], int(b1), P)
    if kind == SPHERE:
        n = normalize(sub(P, (centres[index, 0], centres[index, 1], centres[index, 2])))
        # Local coordinates of the primitive, for its (u, v) (geometry.primitives.sphere).
        f = sphere_frame[index]
        x = f[0] * n[0] + f[3] * n[1] + f[6] * n[2]
        y = f[1] * n[0] + f[4] * n[1] + f[7] * n[2]
        z = f[2] * n[0] + f[5] * n[1] + f[8] * n[2]
        u = 0.5 + math.atan2(x, z) / (2.0 * math.pi)
        v = 0.5 + math.asin(min(max(y, -1.0), 1.0)) / math.pi
        return u, v
    i, j, k = faces[index, 0], faces[index, 1], faces[index, 2]
    b0 = 1.0 - b1 - b2
    return (b0 * uvs[i, 0] + b1 * uvs[j, 0] + b2 * uvs[k, 0],
            b0 * uvs[i, 1] + b1 * uvs[j, 1] + b2 * uvs[k, 1])


@njit(cache=True, inline="always")
def visible_hit(o, d, tmin, tmax, geometry, scratch, materials, textures, see_through):
    """``nearest_hit`` that looks through cut-out texels (alpha < 0.5, SPEC §5), as the
    rasterizer's alpha test does: such a hit is skipped and the search goes on beyond it.
    textures = (texels, table, n_levels, has_alpha (n_textures,) bool); see_through:
    whether any texture has alpha at all (if not, the nearest hit is the visible one)."""
    hit = nearest_hit(o, d, tmin, tmax, geometry, scratch)
    if not see_through or hit[1] == MISS:
        return hit
    return _beyond_cut_outs(o, d, tmax, geometry, scratch, materials, textures, hit)


@njit(cache=True)
def _beyond_cut_outs(o, d, tmax, geometry, scratch, materials, textures, hit):
    """`visible_hit`'s search from its first hit on: skip hits on cut-out texels."""
    texels, table, n_levels, has_alpha = textures
    for _ in range(SHADOW_STEPS):
        t, kind, index, b1, b2 = hit
        if kind == MISS:
            return hit
        material = materials[material_of(kind, index, geometry)]
        tex = int(material[MAT_TEXTURE])
        if tex < 0 or not has_alpha[tex]:
            return hit
        P = (o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2])
        u, v = surface_uv(kind, index, b1, b2, P, geometry)
        tu, tv = material_uv(material, u, v)
        alpha = sample(texels, table, n_levels, tex, int(material[MAT_FILTER]),
                       int(material[MAT_WRAP_S]), int(material[MAT_WRAP_T]), tu, tv,
                       0.0, 0.0, 0.0, 0.0)[3]
        if alpha >= 0.5:
            return hit
        hit = nearest_hit(o, d, t, tmax, geometry, scratch)  # cut out: look further along
    return math.inf, MISS, -1, 0.0, 0.0


@njit(cache=True, inline="always")
def footprint(kind, index, b1, P, geometry, material, cone, cos_incidence):
    """ρ of SPEC §5's trilinear level of detail, from a ray cone (Akenine-Möller et al.,
    2019) instead of screen-space derivatives: texels per world unit × the cone's width
    at P, stretched by 1/cos of the incidence angle — the rasterizer's ρ for a primary ray.

    Texels per world unit is sqrt(uv area in texels / world area) of the triangle, or of
    the sphere's (u, v) map at P; the material's uv transform scales the uv area by its
    determinant (the caller multiplies by the texture's width, so this is in uv units).
    """
    _, _, _, _, _, _, positions, _, uvs, faces, _, _, centres, radii, _, sphere_frame, shapes = \
        geometry
    m = MAT_UV
    uv_scale = abs(material[m] * material[m + 4] - material[m + 1] * material[m + 3])
    if kind == SHAPE:
        density = uv_scale * shape_uv_density(shapes[index], int(b1))
    elif kind == SPHERE:
        f = sphere_frame[index]
        c = (centres[index, 0], centres[index, 1], centres[index, 2])
        n = normalize(sub(P, c))
        cos_lat = math.sqrt(max(1.0 - (f[1] * n[0] + f[4] * n[1] + f[7] * n[2]) ** 2, 1e-6))
        density = uv_scale / (2.0 * math.pi * math.pi * radii[index] ** 2 * cos_lat)
    else:
        i, j, k = faces[index, 0], faces[index, 1], faces[index, 2]
        e1 = sub((positions[j, 0], positions[j, 1], positions[j, 2]),
                 (positions[i, 0], positions[i, 1], positions[i, 2]))
        e2 = sub((positions[k, 0], positions[k, 1], positions[k, 2]),
                 (positions[i, 0], positions[i, 1], positions[i, 2]))
        world = math.sqrt(dot(cross(e1, e2), cross(e1, e2)))
        uv_area = abs((uvs[j, 0] - uvs[i, 0]) * (uvs[k, 1] - uvs[i, 1])
                      - (uvs[k, 0] - uvs[i, 0]) * (uvs[j, 1] - uvs[i, 1]))
        if world == 0.0:
            return 0.0
        density = uv_scale * uv_area / world
    return math.sqrt(density) * cone / max(cos_incidence, 1e-6)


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
def _light_end(light, dist):
    """Where a shadow ray towards ``light`` at distance dist ends: OFFSET * M short of it,
    M the light position's magnitude (inf for a directional light)."""
    M = max(abs(light[LIGHT_POSITION]), abs(light[LIGHT_POSITION + 1]),
            abs(light[LIGHT_POSITION + 2]))
    return dist - OFFSET * M


@njit(cache=True)
def _filtered(light, material):
    """light (r, g, b) after crossing a surface of material (a packed row): times its kt."""
    return (light[0] * material[MAT_TRANSPARENCY], light[1] * material[MAT_TRANSPARENCY + 1],
            light[2] * material[MAT_TRANSPARENCY + 2])


@njit(cache=True, inline="always")
def transmission(P, light, geometry, materials, textures, tmin, scratch, see_through,
                 opaque_triangles):
    """How much of ``light`` reaches P, per channel: 1 unblocked, 0 behind an opaque
    surface, and the product of the kt of every transparent surface crossed (shadow rays
    are not bent, SPEC §6), along the shadow ray P + t L, tmin < t < the light's distance
    less OFFSET * its magnitude (`_light_end`). An area light's is the mean over its
    n x n sample points (illumination.area_point) of each one's shadow ray: a soft shadow.
    opaque_triangles: every triangle's kt is 0 (then, without cut-out texels,
    `_through_spheres` answers the same faster)."""
    L, dist, factor = incidence(light, P)
    if factor == 0.0:
        return (0.0, 0.0, 0.0)
    samples = area_samples(light)
    end = _light_end(light, dist)
    r = g = b = 0.0
    for k in range(samples):  # (one call site of the inlined walk)
        if samples > 1:
            Q = area_point(light, k)
            L, dist, _ = point_incidence(Q, P, 1.0, 0.0, 0.0)
            end = dist - OFFSET * max(abs(Q[0]), abs(Q[1]), abs(Q[2]))
        s = _shadow_ray(P, L, tmin, end, geometry, materials, textures, scratch, see_through,
                        opaque_triangles)
        if samples == 1:
            return s
        r, g, b = r + s[0], g + s[1], b + s[2]
    return (r / samples, g / samples, b / samples)


@njit(cache=True, inline="always")
def _shadow_ray(P, L, tmin, end, geometry, materials, textures, scratch, see_through,
                opaque_triangles):
    """`transmission` along one shadow ray P + t L, tmin < t < end: it is one ray however
    many surfaces it crosses: each crossing at t moves the start of the search to t (the
    same surface gives the same t again, so it is not counted twice)."""
    if opaque_triangles and not see_through:
        return _through_spheres(P, L, tmin, end, geometry, materials, scratch[0])
    light_left = (1.0, 1.0, 1.0)  # per channel
    near = tmin
    for _ in range(SHADOW_STEPS):
        t, kind, index, b1, b2 = visible_hit(P, L, near, end, geometry, scratch, materials,
                                             textures, see_through)
        if kind == MISS:
            return light_left
        light_left = _filtered(light_left, materials[material_of(kind, index, geometry)])
        if light_left == (0.0, 0.0, 0.0):
            return light_left
        near = t
    return (0.0, 0.0, 0.0)


@njit(cache=True, inline="always")
def _through_spheres(P, L, tmin, end, geometry, materials, stack):
    """`transmission`'s walk along P + t L, tmin < t < end, when every triangle is opaque
    and nothing is cut out: the same steps and the same answer, but a triangle anywhere
    before the next sphere or shape ends it — found by an any-hit BVH query, which stops at the
    first triangle, where the general walk needs the nearest.

    A step of the general walk takes the nearest hit in (near, end); spheres and shapes
    lose ties to triangles there (`nearest_hit`), so a triangle ends the walk exactly when one
    lies at t <= t_sphere (t < end with no sphere ahead)."""
    lo, hi, first, count, order, tri, _, _, _, _, _, _, centres, radii, sphere_material, _, \
        shapes = geometry
    light_left = (1.0, 1.0, 1.0)  # per channel
    near = tmin
    for _ in range(SHADOW_STEPS):
        ts = end
        m = -1  # the material of the nearest sphere or shape ahead (the first on ties)
        for k in range(radii.shape[0]):
            t = ray_sphere(P, L, (centres[k, 0], centres[k, 1], centres[k, 2]), radii[k], near,
                           ts)
            if t < ts:
                ts, m = t, sphere_material[k]
        for k in range(shapes.shape[0]):
            t = intersect_shape(shapes[k], P, L, near, ts)[0]
            if t < ts:
                ts, m = t, int(shapes[k, SHAPE_MATERIAL])
        bound = np.nextafter(ts, math.inf) if m >= 0 else end  # t < bound: t <= ts
        if any_hit_stack(lo, hi, first, count, order, tri, P, L, near, bound, stack):
            return (0.0, 0.0, 0.0)
        if m < 0:
            return light_left
        light_left = _filtered(light_left, materials[m])
        if light_left == (0.0, 0.0, 0.0):
            return light_left
        near = ts
    return (0.0, 0.0, 0.0)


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


# --- lx.explain: the first hit's terms and the colour by path, out of trace itself --------
# Each helper takes ``terms``: float32 (H, W, path_rows(n_lights)), or in a render
# illumination.NO_TERMS, of the same type (so a render and lx.explain run one compiled
# kernel), for which trace does not call them.

def path_rows(n_lights):
    """Term rows of a traced pixel: eq. (26)'s terms (illumination.term_rows), then the
    colour by path: local, kr·I_refl and kt·I_refr of the first hit (3 each, SPEC §6)."""
    return term_rows(n_lights) + 9


@njit(cache=True)
def _clear_terms(terms, pixel, n_lights):
    """Before a pixel's primary ray: what a pixel that sees no surface shows (colour terms
    and paths 0, a light's scalar factors NaN)."""
    r, c = pixel
    for t in range(terms.shape[2]):
        terms[r, c, t] = 0.0
    for li in range(n_lights):
        row = TERM_LIGHTS + LIGHT_TERMS * li
        for t in range(LT_ATTENUATION, LT_VISIBLE + 3):
            terms[r, c, row + t] = np.nan


@njit(cache=True)
def _branch(terms, stack, sp):
    """The path (PATH_*) the ray at stack[sp] belongs to; 0 in a render."""
    if not wants_terms(terms):
        return 0
    return int(stack[sp, BRANCH])


@njit(cache=True)
def _tag(terms, stack, sp, depth, parent, path):
    """The ray just pushed at stack[sp] belongs to ``path`` when pushed by the first hit
    (depth 0), else to its parent's path."""
    if not wants_terms(terms):
        return
    stack[sp, BRANCH] = path if depth == 0 else parent


@njit(cache=True)
def _add_path(terms, pixel, path, w, colour):
    """What trace adds to the pixel's colour (w · colour), added to its path too."""
    if not wants_terms(terms):
        return
    first = terms.shape[2] - 9 + 3 * path  # the paths are the last rows (path_rows)
    for ch in range(3):
        terms[pixel[0], pixel[1], first + ch] += w[ch] * colour[ch]


@njit(cache=True)
def _first_hit_terms(terms, pixel, P, n, V, material, lights, ambient, specular_model,
                     visibility, texel):
    """eq. (26)'s terms at the first hit, from the functions illuminate_parts sums: its
    ambient and emission (illuminate_parts with no lights), each light's direct_light times
    its visibility (shadow transmission), light_factors; the texel multiplies ka Ia and kd;
    and the sums over lights of the diffuse and specular terms as stored."""
    r, c = pixel
    base, extra = illuminate_parts(P, n, V, material, lights[:0], ambient, specular_model,
                                   visibility)
    sums = np.zeros(6)
    for ch in range(3):
        terms[r, c, TERM_AMBIENT + ch] = texel[ch] * base[ch]
        terms[r, c, TERM_EMISSION + ch] = extra[ch]
    for li in range(lights.shape[0]):
        row = TERM_LIGHTS + LIGHT_TERMS * li
        diffuse, specular = direct_light(P, n, V, material, lights[li], specular_model)
        for ch in range(3):
            s = visibility[li, ch]
            d, e = texel[ch] * (s * diffuse[ch]), s * specular[ch]
            terms[r, c, row + LT_DIFFUSE + ch] = d
            terms[r, c, row + LT_SPECULAR + ch] = e
            terms[r, c, row + LT_VISIBLE + ch] = s
            sums[ch] += d
            sums[3 + ch] += e
        f, ndotl, base_n = light_factors(P, n, V, lights[li], specular_model)
        terms[r, c, row + LT_ATTENUATION] = f
        terms[r, c, row + LT_N_DOT_L] = ndotl
        terms[r, c, row + LT_R_DOT_V] = base_n
    for ch in range(3):
        terms[r, c, TERM_DIFFUSE + ch], terms[r, c, TERM_SPECULAR + ch] = sums[ch], sums[3 + ch]


@njit(cache=True, inline="always")  # one call site (trace_row); a call copied ~230 words
def trace(o, d, tmin, tmax, geometry, materials, lights, ambient, background, textures, options,
          stack, visibility, scratch, terms, pixel):
    """The colour seen along one primary ray, and what it hit first (t, face id).

    options = (max_depth, specular_model, shadows, fresnel, spread, width0, see_through,
    opaque_triangles) — spread and width0 describe the ray cone of a pixel (radians per
    unit distance, world width at the eye), see_through: some texture has alpha (cut-outs
    are possible), opaque_triangles: every triangle's kt is 0; textures = (texels, table, n_levels, has_alpha); stack float64 (STACK,
    STACK_FIELDS), visibility float64 (n_lights, 3) and
    scratch (the BVH stacks) are scratch space.

    terms: float32 (H, W, path_rows(n_lights)) that gets pixel (row, column)'s terms of
    eq. (26) at the first hit and its colour by path (lx.explain), or NO_TERMS (a render).
    """
    explaining = wants_terms(terms)
    max_depth, specular_model, shadows, fresnel, spread, width0, see_through, \
        opaque_triangles = options
    texels, table, n_levels, _ = textures
    r = g = b = 0.0
    first_t = math.inf
    first_id = -1
    sp = _push(stack, 0, o, d, (1.0, 1.0, 1.0), 0, tmin, tmax, width0)
    _tag(terms, stack, 0, 0, PATH_LOCAL, PATH_LOCAL)
    while sp > 0:
        sp -= 1
        path = _branch(terms, stack, sp)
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
                _add_path(terms, pixel, path, w, background)
            continue
        P, magnitude = hit_point(o, d, t, kind, index, b1, b2, geometry)
        if depth == 0 and kind == SHAPE:
            first_id = shape_face_id(geometry[16][index], int(b1), P)
        ng, n, m = surface(kind, index, b1, b2, P, geometry)
        entering, ng, n = _orient(d, ng, n)
        material = materials[m]
        D = normalize(d)
        V = (-D[0], -D[1], -D[2])
        delta = OFFSET * magnitude
        outside = _offset(P, ng, delta)  # the side the ray came from
        for li in range(lights.shape[0]):
            if shadows:
                s = transmission(outside, lights[li], geometry, materials, textures, 0.0,
                                 scratch, see_through, opaque_triangles)
                visibility[li, 0], visibility[li, 1], visibility[li, 2] = s
            else:
                visibility[li, 0] = visibility[li, 1] = visibility[li, 2] = 1.0
        base, extra = illuminate_parts(P, n, V, material, lights, ambient, specular_model,
                                       visibility)
        tex = int(material[MAT_TEXTURE])
        cone += spread * t * math.sqrt(dot(d, d))  # the pixel's footprint width at P
        texel = (1.0, 1.0, 1.0, 1.0)
        if tex >= 0:
            u, v = surface_uv(kind, index, b1, b2, P, geometry)
            tu, tv = material_uv(material, u, v)
            rho = footprint(kind, index, b1, P, geometry, material, cone, abs(dot(D, n)))
            if kind == SHAPE and has_checker(geometry[16][index]):  # the exact pattern
                texel = checker_colour(geometry[16][index], tu, tv, int(material[MAT_WRAP_S]),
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
            _add_path(terms, pixel, path, w, local)
        if depth == 0 and explaining:
            _first_hit_terms(terms, pixel, P, n, V, material, lights, ambient, specular_model,
                             visibility, texel)
        if depth >= max_depth or sp + 2 > stack.shape[0]:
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
                if fresnel:
                    n1, n2 = (1.0, ior) if entering else (ior, 1.0)
                    c = -dot(D, n) if n1 <= n2 else -dot(T, n)
                    f = schlick(c, n1, n2)
                kr = (kr[0] + kt[0] * f, kr[1] + kt[1] * f, kr[2] + kt[2] * f)
                wt = (w[0] * kt[0] * (1.0 - f), w[1] * kt[1] * (1.0 - f), w[2] * kt[2] * (1.0 - f))
                sp = _push(stack, sp, _offset(P, ng, -delta), T, wt, depth + 1, 0.0, math.inf, cone)
            else:  # total internal reflection: the internal mirror ray, at full weight
                sp = _push(stack, sp, outside, mirror, w, depth + 1, 0.0, math.inf, cone)
            _tag(terms, stack, sp - 1, depth, path, PATH_REFRACTED)
        if kr[0] > 0.0 or kr[1] > 0.0 or kr[2] > 0.0:
            wr = (w[0] * kr[0], w[1] * kr[1], w[2] * kr[2])
            sp = _push(stack, sp, outside, mirror, wr, depth + 1, 0.0, math.inf, cone)
            _tag(terms, stack, sp - 1, depth, path, PATH_REFLECTED)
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
    """The ray through window point (sx, sy) (y up) of the same camera the rasterizer uses.

    camera = eye (3), right (3), up (3), forward (3) (world), orthographic flag, half
    extents (tan(fovy/2)·aspect, tan(fovy/2)) or the ortho half width/height, near, far.
    A perspective ray's direction has unit length along forward, so t is eye-space depth
    and [near, far] clips exactly as the rasterizer's planes do.
    """
    px = 2.0 * sx / width - 1.0
    py = 2.0 * sy / height - 1.0
    ex, ey = px * camera[13], py * camera[14]
    ortho = camera[12] != 0.0
    o0, o1, o2 = camera[0], camera[1], camera[2]
    if ortho:
        o = (o0 + ex * camera[3] + ey * camera[6], o1 + ex * camera[4] + ey * camera[7],
             o2 + ex * camera[5] + ey * camera[8])
        d = (camera[9], camera[10], camera[11])
    else:
        o = (o0, o1, o2)
        d = (camera[9] + ex * camera[3] + ey * camera[6], camera[10] + ex * camera[4] + ey * camera[7],
             camera[11] + ex * camera[5] + ey * camera[8])
    return o, d, camera[15], camera[16]


@njit(cache=True, parallel=True)
def render_rows(row0, row1, width, height, samples, camera, view_projection, geometry, materials,
                lights, ambient, background, textures, options, color, depth, face_id,
                n_threads, terms, first=0):
    """Trace image rows [row0, row1) in parallel, ``samples`` x ``samples`` stratified,
    jittered sub-pixel positions per pixel (the pixel centre when samples == 1); write
    color float32 (H, W, 3) (the mean of per-sample colours clamped to [0, 1]), depth
    float32 (H, W) (window z of the first hit at the pixel centre, 1.0 on a miss) and
    face_id int32 (H, W). n_threads: numba's thread count, passed in (calling
    numba.get_num_threads here would keep this function out of the on-disk cache).
    terms: NO_TERMS, or float32 (H, W, path_rows(n_lights)) for lx.explain (samples 1).
    first: the buffers' row 0 is image row ``first`` (they hold a band of the image)."""
    # One task per thread, each tracing every n_threads-th row: neighbouring rows cost
    # about the same, so the threads finish together (a contiguous split of the band can
    # give one thread all the rows through a glass sphere and the other plain floor).
    tasks = max(min(n_threads, row1 - row0), 1)
    for task in prange(tasks):
        work = (np.empty((STACK, STACK_FIELDS)), np.ones((lights.shape[0], 3)),
                np.empty(STACK_SIZE, np.int32), np.empty(STACK_SIZE))
        for row in range(row0 + task, row1, tasks):
            trace_row(row, width, height, samples, (camera, view_projection, geometry,
                                                    materials, lights, ambient, background,
                                                    textures),
                      work, options, color, depth, face_id, terms, row - first)


@njit(cache=True)
def trace_row(row, width, height, samples, scene, work, options, color, depth, face_id, terms,
              out):
    """One image row of `render_rows`, written into row ``out`` of the buffers. scene =
    (camera, view_projection, geometry, materials, lights, ambient, background, textures),
    render_rows' arguments; work = this thread's scratch: (ray stack float64 (STACK,
    STACK_FIELDS), light visibility float64 (n_lights, 3), BVH stacks int32 (STACK_SIZE,),
    float64 (STACK_SIZE,)); terms: see trace."""
    # Everything as uncounted views (borrow.py; our caller keeps the arrays alive): the
    # per-ray calls would otherwise spend a quarter of their time on atomic reference
    # counts of these ~30 arrays.
    camera, view_projection, geometry, materials, lights, ambient, background, textures = \
        borrow(scene)
    stack, visibility, nodes, entries = borrow(work)
    terms = borrow(terms)
    scratch = (nodes, entries)
    j = height - 1 - row  # window y from the bottom
    n = samples * samples
    # With several samples, one more ray through the pixel centre (depth 0, no shadows)
    # gives the pixel's depth and face id; with one, its only ray does.
    rays = n + 1 if samples != 1 else 1
    centre_options = (0, options[1], False, False, options[4], options[5], options[6],
                      options[7])
    for i in range(width):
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
                _clear_terms(terms, (out, i), lights.shape[0])
            c, t, fid = trace(o, d, tmin, tmax, geometry, materials, lights, ambient,
                              background, textures, ray_options, stack, visibility, scratch,
                              terms, (out, i))
            if k < n:
                r += min(max(c[0], 0.0), 1.0)
                g += min(max(c[1], 0.0), 1.0)
                b += min(max(c[2], 0.0), 1.0)
            if k == rays - 1:  # the pixel centre's ray
                face_id[out, i] = fid
                if fid != -1:
                    P = (o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2])
                    M = view_projection
                    cz = M[2, 0] * P[0] + M[2, 1] * P[1] + M[2, 2] * P[2] + M[2, 3]
                    cw = M[3, 0] * P[0] + M[3, 1] * P[1] + M[3, 2] * P[2] + M[3, 3]
                    depth[out, i] = 0.5 * (cz / cw + 1.0)
        color[out, i, 0] = r / n
        color[out, i, 1] = g / n
        color[out, i, 2] = b / n
