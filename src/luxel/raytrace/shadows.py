"""Shadow rays (SPEC §6): how much of a light reaches a point, through every surface in
between (opaque ones stop it, transparent ones filter it by their kt; shadow rays are
not bent), and an area light's soft shadow as the mean of its grid of shadow rays.
"""

import math

import numpy as np
from numba import njit

from ..shading.illumination import LIGHT_POSITION, MAT_TRANSPARENCY, area_point, incidence, \
    point_incidence, shadow_rays
from .bvh import any_hit_wide
from .hits import MISS, SHADOW_STEPS, material_of, visible_hit
from .intersect import ray_sphere
from .shapes import SHAPE_MATERIAL, intersect_shape

# Secondary rays start OFFSET * M off their surface, and shadow rays end OFFSET * M' short
# of their light (SPEC §6), M the magnitude of the numbers the hit point was computed from
# (`hit_point`) and M' the light position's. The hit point is then within a few ulps of M
# of the true surface, and tracing a ray from it against its own surface again errs by
# about c ulps(M) / sin(theta) (c ~ 10 roundings, theta a triangle's smallest angle);
# 2**-36 M is 2**17 ulps of M, so even a sliver of 0.01 degrees does not hit itself —
# and nothing depends on the size of the scene: a unit sphere's rays start 1.5e-11 off it
# beside any floor (Wächter and Binder, Ray Tracing Gems ch. 6; pbrt's error bounds).
OFFSET = 2.0 ** -36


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
    rays = shadow_rays(light)
    r = g = b = 0.0
    for k in range(rays):  # (one call site of the inlined walk)
        if rays == 1:
            end = _light_end(light, dist)
        else:
            Q = area_point(light, k)
            L, dist, _ = point_incidence(Q, P, 1.0, 0.0, 0.0)
            end = dist - OFFSET * max(abs(Q[0]), abs(Q[1]), abs(Q[2]))
        s = _shadow_ray(P, L, tmin, end, geometry, materials, textures, scratch, see_through,
                        opaque_triangles)
        if rays == 1:
            return s
        r, g, b = r + s[0], g + s[1], b + s[2]
    return (r / rays, g / rays, b / rays)


@njit(cache=True, inline="always")
def _shadow_ray(P, L, tmin, end, geometry, materials, textures, scratch, see_through,
                opaque_triangles):
    """`transmission` along one shadow ray P + t L, tmin < t < end: it is one ray however
    many surfaces it crosses: each crossing at t moves the start of the search to t (the
    same surface gives the same t again, so it is not counted twice)."""
    if opaque_triangles and not see_through:
        return _through_spheres(P, L, tmin, end, geometry, materials, scratch)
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
def _through_spheres(P, L, tmin, end, geometry, materials, scratch):
    """`transmission`'s walk along P + t L, tmin < t < end, when every triangle is opaque
    and nothing is cut out: the same steps and the same answer, but a triangle anywhere
    before the next sphere or shape ends it — found by an any-hit BVH query, which stops at the
    first triangle, where the general walk needs the nearest.

    A step of the general walk takes the nearest hit in (near, end); spheres and shapes
    lose ties to triangles there (`nearest_hit`), so a triangle ends the walk exactly when one
    lies at t <= t_sphere (t < end with no sphere ahead)."""
    g = geometry
    centres, radii, sphere_material, shapes = g.centres, g.radii, g.sphere_material, g.shapes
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
        if any_hit_wide(g.wide_bounds, g.wide_child, g.wide_size, g.wide_split, g.lo, g.hi,
                        g.first, g.count, g.tri, P, L, near, bound, scratch[0], scratch[1]):
            return (0.0, 0.0, 0.0)
        if m < 0:
            return light_left
        light_left = _filtered(light_left, materials[m])
        if light_left == (0.0, 0.0, 0.0):
            return light_left
        near = ts
    return (0.0, 0.0, 0.0)

