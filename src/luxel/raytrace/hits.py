"""What a ray hits, and the surface there: the nearest hit over the BVH's triangles, the
analytic spheres and shapes; a hit's point, normals, material and (u, v); the hit that
is visible through cut-out texels; a ray cone's texel footprint (SPEC §5, §6).

Hit kinds: MISS, TRIANGLE (index: a face of records.Geometry.faces), SPHERE (an
analytic sphere), SHAPE (a plane or box of shapes.py; b1 is the face that was hit).
"""

import math

from numba import njit

from ..shading.illumination import MAT_FILTER, MAT_TEXTURE, MAT_UV, MAT_WRAP_S, MAT_WRAP_T, \
    material_uv
from ..shading.textures import sample
from ..shading.vec import cross, dot, normalize, sub
from .bvh import closest_hit_wide
from .intersect import ray_sphere
from .shapes import (SHAPE_MATERIAL, intersect_shape, shape_normal, shape_point, shape_uv,
                     shape_uv_density)

MISS = 0
TRIANGLE = 1
SPHERE = 2
SHAPE = 3  # a plane or a box of shapes.py
SHADOW_STEPS = 32   # surfaces one ray may look through (cut-outs, transparent surfaces)


# Per-ray helpers that take the whole geometry record (17 arrays) are inlined: Numba passes
# an array as ~9 separate words, so a call would copy ~140 words each time, a large share
# of a pixel's time (docs/performance.md).

@njit(cache=True, inline="always")
def nearest_hit(o, d, tmin, tmax, geometry, scratch):
    """The closest surface along o + t d, tmin < t < tmax → (t, kind, index, b1, b2).
    geometry: records.Geometry; scratch: the BVH traversal stacks (int32 (STACK_SIZE,),
    float64 (STACK_SIZE,))."""
    g = geometry
    t, face, b1, b2 = closest_hit_wide(g.wide_bounds, g.wide_child, g.wide_size, g.wide_split,
                                       g.lo, g.hi, g.first, g.count, g.order, g.tri, o, d,
                                       tmin, tmax, scratch[0], scratch[1])
    centres, radii, shapes = g.centres, g.radii, g.shapes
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
        return int(geometry.shapes[index, SHAPE_MATERIAL])
    return geometry.sphere_material[index] if kind == SPHERE else geometry.face_material[index]


@njit(cache=True, inline="always")
def surface(kind, index, b1, b2, P, geometry):
    """At hit point P: (geometric normal, shading normal, material index)."""
    positions, normals, faces, centres, shapes = (geometry.positions, geometry.normals,
                                                  geometry.faces, geometry.centres,
                                                  geometry.shapes)
    if kind == SHAPE:
        n = shape_normal(shapes[index], int(b1))
        return n, n, int(shapes[index, SHAPE_MATERIAL])
    if kind == SPHERE:
        n = normalize(sub(P, (centres[index, 0], centres[index, 1], centres[index, 2])))
        return n, n, geometry.sphere_material[index]
    i, j, k = faces[index, 0], faces[index, 1], faces[index, 2]
    a = (positions[i, 0], positions[i, 1], positions[i, 2])
    b = (positions[j, 0], positions[j, 1], positions[j, 2])
    c = (positions[k, 0], positions[k, 1], positions[k, 2])
    ng = normalize(cross(sub(b, a), sub(c, a)))
    if geometry.face_flat[index]:
        return ng, ng, geometry.face_material[index]
    b0 = 1.0 - b1 - b2
    n = normalize((b0 * normals[i, 0] + b1 * normals[j, 0] + b2 * normals[k, 0],
                   b0 * normals[i, 1] + b1 * normals[j, 1] + b2 * normals[k, 1],
                   b0 * normals[i, 2] + b1 * normals[j, 2] + b2 * normals[k, 2]))
    return ng, n, geometry.face_material[index]


@njit(cache=True, inline="always")
def hit_point(o, d, t, kind, index, b1, b2, geometry):
    """The hit point of o + t d and M, the magnitude of the numbers it is computed from
    (see OFFSET). It is recomputed from the surface, not the ray, so its error is a few
    ulps of M whatever the ray's origin: a triangle's from its barycentrics (Wächter and
    Binder), a sphere's projected onto the sphere (pbrt), a shape's onto its face."""
    positions, faces, centres, radii = (geometry.positions, geometry.faces, geometry.centres,
                                        geometry.radii)
    if kind == SHAPE:
        return shape_point(geometry.shapes[index], int(b1), o, d, t)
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


@njit(cache=True, inline="always")
def surface_uv(kind, index, b1, b2, P, geometry):
    """The (u, v) of the surface at hit point P (only textured materials need it; inlined as
    the helpers above are: called with the record, a textured hit spent about as long in
    the call as in the rest of its shading)."""
    uvs, faces, centres = geometry.uvs, geometry.faces, geometry.centres
    if kind == SHAPE:
        return shape_uv(geometry.shapes[index], int(b1), P)
    if kind == SPHERE:
        n = normalize(sub(P, (centres[index, 0], centres[index, 1], centres[index, 2])))
        # Local coordinates of the primitive, for its (u, v) (geometry.primitives.sphere).
        f = geometry.sphere_frame[index]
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
    positions, uvs, faces, centres = geometry.positions, geometry.uvs, geometry.faces, \
        geometry.centres
    m = MAT_UV
    uv_scale = abs(material[m] * material[m + 4] - material[m + 1] * material[m + 3])
    if kind == SHAPE:
        density = uv_scale * shape_uv_density(geometry.shapes[index], int(b1))
    elif kind == SPHERE:
        f = geometry.sphere_frame[index]
        c = (centres[index, 0], centres[index, 1], centres[index, 2])
        n = normalize(sub(P, c))
        cos_lat = math.sqrt(max(1.0 - (f[1] * n[0] + f[4] * n[1] + f[7] * n[2]) ** 2, 1e-6))
        density = uv_scale / (2.0 * math.pi * math.pi * geometry.radii[index] ** 2 * cos_lat)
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

