"""Shadow maps: the rasterizer's shadows (SPEC §4, §6).

Each light gets depth maps of the whole scene seen from it, rasterized by the same
pipeline as the image (both faces drawn: a ray tracer's surfaces are two-sided, so a
back face occludes as well): an orthographic map along a directional light, fitted to
the scene's bounding sphere; a perspective map down a spot light's axis over its cone;
and a cube map (six 90° perspective maps) around a point light. A shaded point P is lit
by that light when its own window depth in the light's map, less a bias, is at most the
map's (``visibility_batch``); else that light's diffuse and specular terms drop out of
eq. (26) (its visibility factor is 0, as a blocked shadow ray's). With ``pcf`` the
visibility is the share of the 3x3 texels around P that pass (percentage-closer
filtering), a soft edge one texel wide either side.

The bias is a constant plus a slope-scaled part, in world units, converted to window
depth at P: a map texel covers ``texel`` world units across at P's distance, and a
surface at angle θ to the light changes depth by tan θ per unit across, so the map's
depth at a texel centre can lie ``texel · tan θ / 2`` in front of P's own (and 1.5
texels' worth for the 3x3 PCF footprint). bias = texel · (BIAS_CONSTANT + BIAS_SLOPE ·
min(tan θ, MAX_SLOPE)), BIAS_SLOPE doubled with PCF: no acne, and a shadow starts at
most a texel or two late (no visible peter-panning).
"""

import math

import numpy as np
from numba import njit

from .. import transforms as T
from .._numba.buffers import frame_buffers
from ..errors import LuxelError
from ..shading.illumination import (AREA, DIRECTIONAL, LIGHT_DIRECTION, LIGHT_POSITION,
                                    LIGHT_SPOT_COS, LIGHT_TYPE, POINT, SPOT)

SHADOW_FILTERS = {"none": 0, "pcf": 1}
PCF = 1
DEFAULT_SIZE = 1024
MAX_SIZE = 16384
BIAS_CONSTANT = 1.0   # texels
BIAS_SLOPE = 1.0      # texels per unit of tan θ (doubled with PCF)
MAX_SLOPE = 10.0      # tan θ is capped here (about 84°): grazing light adds no more bias

# How a light's shadow is mapped: a cube map (six 90° perspective maps) around its position,
# one perspective map from its position down its axis over its cone, or one orthographic
# map along its direction over the scene.
CUBE_MAP, PERSPECTIVE_MAP, ORTHOGRAPHIC_MAP = 0, 1, 2
#: Each light type's map (an area light's is its centre's: the hard shadow of the point
#: light it is shaded as). A new light type adds its row here; the kernels see map kinds.
MAP_KIND = {POINT: CUBE_MAP, AREA: CUBE_MAP, SPOT: PERSPECTIVE_MAP,
            DIRECTIONAL: ORTHOGRAPHIC_MAP}
#: How many maps a map kind draws.
MAP_COUNT = {CUBE_MAP: 6, PERSPECTIVE_MAP: 1, ORTHOGRAPHIC_MAP: 1}

# A cube map's faces, in the order _map_of picks them (+x, −x, +y, −y, +z, −z):
# the direction each looks and an up vector not parallel to it.
CUBE_FACES = (((1, 0, 0), (0, 1, 0)), ((-1, 0, 0), (0, 1, 0)), ((0, 1, 0), (0, 0, -1)),
              ((0, -1, 0), (0, 0, 1)), ((0, 0, 1), (0, 1, 0)), ((0, 0, -1), (0, 1, 0)))

# params columns of a map
PERSPECTIVE, NEAR, FAR, TEXEL = 0, 1, 2, 3


def check_size(size):
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) \
            or not 1 <= size <= MAX_SIZE:
        raise LuxelError(f"render: shadow_map_size must be a whole number of texels from 1 to "
                         f"{MAX_SIZE}, got {size!r}")
    return int(size)


def check_filter(name):
    if not isinstance(name, str) or name not in SHADOW_FILTERS:
        raise LuxelError(f"render: unknown shadow_filter {name!r}; choose one of "
                         + ", ".join(repr(f) for f in SHADOW_FILTERS))
    return SHADOW_FILTERS[name]


def map_kinds(lights):
    """int64 (n_lights,): each packed light's map kind (MAP_KIND)."""
    return np.array([MAP_KIND[int(light[LIGHT_TYPE])] for light in lights], np.int64)


def map_count(lights):
    """How many shadow maps the packed ``lights`` have at most: six for a cube map (a face
    that sees none of the scene is left out), one else."""
    return int(sum(MAP_COUNT[kind] for kind in map_kinds(lights)))


def _up_for(direction):
    return (0.0, 1.0, 0.0) if abs(direction[1]) < 0.9 else (1.0, 0.0, 0.0)


def _views(light, centre, radius):
    """[(view_projection, perspective, near, far, texel per unit distance (perspective) or
    texel size (orthographic) for a 1-texel map)] of one packed light: one map, or a point
    light's six cube faces (None for a face that sees none of the scene)."""
    kind = MAP_KIND[int(light[LIGHT_TYPE])]
    D = light[LIGHT_DIRECTION:LIGHT_DIRECTION + 3]
    if kind == ORTHOGRAPHIC_MAP:
        eye = centre - 2.0 * radius * D
        view = T.look_at(eye, centre, _up_for(D))
        near, far = 0.5 * radius, 3.5 * radius
        return [(T.orthographic(-radius, radius, -radius, radius, near, far) @ view, 0.0,
                 near, far, 2.0 * radius)]
    Q = light[LIGHT_POSITION:LIGHT_POSITION + 3]
    reach = float(np.linalg.norm(centre - Q)) + radius
    fovy = math.pi / 2 if kind == CUBE_MAP else \
        min(2.0 * math.acos(min(max(light[LIGHT_SPOT_COS], -1.0), 1.0)) + 0.02, 3.0)
    # A map's depth is the distance along its axis, down to cos(corner angle) of the
    # distance at the frustum's corners (1/sqrt(3) for a cube face): the nearest point of
    # the scene's sphere, reach - 2 radius away, can lie that much nearer. A near plane at
    # the distance itself clipped the occluders in front of it (on the bunny, a quarter of
    # its shadow).
    corner = 1.0 / math.sqrt(1.0 + 2.0 * math.tan(fovy / 2) ** 2)
    near, far = max((reach - 2.0 * radius) * corner, 1e-3 * reach), 1.01 * reach
    if kind == CUBE_MAP:
        return [(T.perspective(fovy, 1.0, near, far) @ T.look_at(Q, Q + np.array(d), up),
                 1.0, near, far, 2.0)
                if _face_sees(np.array(d, float), np.array(up, float), centre - Q, radius)
                else None for d, up in CUBE_FACES]
    return [(T.perspective(fovy, 1.0, near, far) @ T.look_at(Q, Q + D, _up_for(D)), 1.0,
             near, far, 2.0 * math.tan(fovy / 2))]


def _face_sees(axis, up, centre, radius):
    """Whether the 90° cube face looking along ``axis`` (``up`` one of its side axes) can see
    any of the sphere (``centre`` relative to the light, ``radius``): inside each of the
    face's four side planes p·axis >= |p·e| by at least −radius. A face that sees nothing
    is left out (its visibility is then 1: nothing there casts a shadow)."""
    side = np.cross(axis, up)
    return all(centre @ (axis + sign * e) / math.sqrt(2.0) >= -radius
               for e in (up, side) for sign in (1.0, -1.0))


def shadow_maps(draw, size, filter_code, rasterize_depth):
    """Every light's maps for the DrawList ``draw``, ``size`` texels square → the tuple
    the shading kernels take: (depth float32 (M, size, size) window depth, 1.0 where
    nothing is seen; view_projection float64 (M, 4, 4); params float64 (M, 4):
    perspective flag, near, far, texel (world units per texel: per unit of distance for a
    perspective map); maps_of int64 (n_lights, 6), each light's map (column 0), or its
    cube face k's map (column k, CUBE_FACES' order), −1 for none; map_kind int64
    (n_lights,), each light's MAP_KIND; filter 0 none | 1 pcf).

    rasterize_depth(view_projection, depth) draws the scene's window depth through
    view_projection into depth float32 (H, W): the image's own rasterizer
    (pipeline.depth_only), so the maps are drawn as the image is."""
    # Column by column: numpy's min over axis 0 of (V, 3) took 1.2 ms for the bunny's 36k
    # vertices, this 0.06 ms (docs/performance.md).
    lo = np.array([draw.positions[:, k].min() for k in range(3)])
    hi = np.array([draw.positions[:, k].max() for k in range(3)])
    centre = (lo + hi) / 2
    radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-6)
    views = [_views(light, centre, radius) for light in draw.lights]
    flat = [v for vs in views for v in vs if v is not None]
    maps_of = np.full((len(views), 6), -1, np.int64)
    m = 0
    for light, vs in enumerate(views):
        for k, v in enumerate(vs):
            if v is not None:
                maps_of[light, k], m = m, m + 1
    depth = frame_buffers.empty((len(flat), size, size), np.float32)
    matrices = np.empty((len(flat), 4, 4))
    params = np.empty((len(flat), 4))
    for m, (vp, perspective, near, far, texel) in enumerate(flat):
        rasterize_depth(vp, depth[m])
        matrices[m] = vp
        params[m] = perspective, near, far, texel / size
    return depth, matrices, params, maps_of, map_kinds(draw.lights), filter_code


@njit(cache=True, inline="always")
def _cube_face(x, y, z):
    """The cube map face (0..5 as CUBE_FACES) that direction (x, y, z) leaves through."""
    ax, ay, az = abs(x), abs(y), abs(z)
    if ax >= ay and ax >= az:
        return 0 if x > 0 else 1
    if ay >= az:
        return 2 if y > 0 else 3
    return 4 if z > 0 else 5


@njit(cache=True, inline="always")
def _map_of(maps_of, map_kind, light_index, light, P, N, everywhere):
    """The map that holds point P (unit normal N) for light ``light_index`` (its packed row
    ``light``): its index, or −1 when P counts as lit without a look-up — P at a point
    light's position, a cube face that sees none of the scene, or (unless ``everywhere``)
    the light clearly behind P's surface (BEHIND)."""
    kind = map_kind[light_index]
    if kind == ORTHOGRAPHIC_MAP:  # along the light's direction
        tx, ty, tz = -light[LIGHT_DIRECTION], -light[LIGHT_DIRECTION + 1], \
            -light[LIGHT_DIRECTION + 2]
        m = maps_of[light_index, 0]
    else:
        tx = light[LIGHT_POSITION] - P[0]
        ty = light[LIGHT_POSITION + 1] - P[1]
        tz = light[LIGHT_POSITION + 2] - P[2]
        if tx * tx + ty * ty + tz * tz == 0.0:  # (the distance _in_map takes is 0)
            return -1
        m = maps_of[light_index, _cube_face(-tx, -ty, -tz) if kind == CUBE_MAP else 0]
    if not everywhere:
        facing = N[0] * tx + N[1] * ty + N[2] * tz
        if facing < 0.0 and facing * facing > BEHIND * BEHIND * (tx * tx + ty * ty + tz * tz):
            return -1
    return m


@njit(cache=True, inline="always")
def _in_map(Q, toward, orthographic, M, perspective, near, far, texel_size, size, pcf, P, N):
    """Point P (unit normal N) in a map of ``size`` texels square (view_projection M,
    params perspective, near, far, texel) of light ``light`` → (xw, yw, zw, z): its window
    position in the map, and its depth less the bias as the map stores depths (float32);
    xw −1 for a point nearer than a perspective map's near plane (lit). No branch that
    depends on the point: a run of points in one map is one vector loop."""
    if orthographic:
        L = toward
    else:
        tx, ty, tz = Q[0] - P[0], Q[1] - P[1], Q[2] - P[2]
        d = math.sqrt(tx * tx + ty * ty + tz * tz)
        L = (tx / d, ty / d, tz / d)
    c = abs(N[0] * L[0] + N[1] * L[1] + N[2] * L[2])
    sine = math.sqrt(max(1.0 - c * c, 0.0))
    slope = MAX_SLOPE if c * MAX_SLOPE <= sine else sine / c
    cx = M[0] * P[0] + M[1] * P[1] + M[2] * P[2] + M[3]
    cy = M[4] * P[0] + M[5] * P[1] + M[6] * P[2] + M[7]
    cz = M[8] * P[0] + M[9] * P[1] + M[10] * P[2] + M[11]
    w = M[12] * P[0] + M[13] * P[1] + M[14] * P[2] + M[15]
    if perspective:
        dz_dd = near * far / ((far - near) * w * w)  # z_w = f/(f−n) − f n/((f−n) d)
        texel = texel_size * w
    else:
        dz_dd = 1.0 / (far - near)  # z_w = (d − n)/(f − n)
        texel = texel_size
    xw = (cx / w + 1.0) * 0.5 * size
    yw = (cy / w + 1.0) * 0.5 * size
    zw = (cz / w + 1.0) * 0.5
    bias = texel * (BIAS_CONSTANT + (2.0 if pcf else 1.0) * BIAS_SLOPE * slope) * dz_dd
    if perspective and w <= near:
        xw = -1.0
    return xw, yw, zw, np.float32(zw - bias)


@njit(cache=True, inline="always")
def _map_test(depth, m, xw, yw, zw, z, pcf):
    """Visibility of a point at window (xw, yw) of map m, depth zw, less the bias z (_in_map):
    1 lit, 0 occluded, between with PCF. A point outside the map (beyond a spot's cone,
    nearer than the near plane) counts as lit: nothing in the map lies between it and the
    light."""
    size = depth.shape[1]
    if not (0.0 <= xw < size and 0.0 <= yw < size) or zw >= 1.0:
        return 1.0
    i, row = int(xw), size - 1 - int(yw)
    if not pcf:
        return 1.0 if z <= depth[m, row, i] else 0.0
    lit = 0
    for r in range(max(row - 1, 0), min(row + 2, size)):
        for k in range(max(i - 1, 0), min(i + 2, size)):
            if z <= depth[m, r, k]:
                lit += 1
    taps = (min(row + 2, size) - max(row - 1, 0)) * (min(i + 2, size) - max(i - 1, 0))
    return lit / taps


# A light counts as clearly behind a surface where N·t < 0 and (N·t)² > BEHIND² t·t (t
# towards the light, unnormalised): N·L is then below −BEHIND, far beyond the rounding of
# the N·L that eq. (26) forms, which is <= 0 there too, so the light's terms are zero.
BEHIND = 1e-6


@njit(cache=True, error_model="numpy")  # (no zero-divisor test, which kept the loop scalar)
def visibility_batch(shadow, lights, P, N, visibility, everywhere):
    """visibility float64 (n_lights, n): how much of each light reaches each of the n
    points P, with unit normals N, float64 (3, n) each, by its shadow maps: 1 lit, 0
    occluded, between with PCF. P is lit by a light when its own window depth in the
    light's map, less the bias, is at most the map's.

    Three passes per light: each point's map (_map_of), the points in their maps run by
    run of one map (_in_map: one vector loop per run, the divisions and square roots four
    points at a time), the depth tests (_map_test). Unless ``everywhere`` (lx.explain,
    which records it), a point whose light is clearly behind its surface gets 1.0 without
    a look-up: that light's diffuse and specular terms are zero there, and the visibility
    scales nothing but them."""
    depth, matrices, params, maps_of, map_kind, filter_code = shadow
    n = P.shape[1]
    size = depth.shape[1]
    pcf = filter_code == PCF
    of = np.empty(n, np.int64)
    xw, yw, zw = np.empty(n), np.empty(n), np.empty(n)
    z = np.empty(n, np.float32)
    for k in range(lights.shape[0]):
        light = lights[k]
        orthographic = map_kind[k] == ORTHOGRAPHIC_MAP
        Q = (light[LIGHT_POSITION], light[LIGHT_POSITION + 1], light[LIGHT_POSITION + 2])
        toward = (-light[LIGHT_DIRECTION], -light[LIGHT_DIRECTION + 1],
                  -light[LIGHT_DIRECTION + 2])
        for j in range(n):
            of[j] = _map_of(maps_of, map_kind, k, light, (P[0, j], P[1, j], P[2, j]),
                            (N[0, j], N[1, j], N[2, j]), everywhere)
        start = 0
        while start < n:
            m, end = of[start], start + 1
            while end < n and of[end] == m:
                end += 1
            if m >= 0:  # the run's constants as scalars, so the loop is a vector loop
                A = matrices[m]
                M = (A[0, 0], A[0, 1], A[0, 2], A[0, 3], A[1, 0], A[1, 1], A[1, 2], A[1, 3],
                     A[2, 0], A[2, 1], A[2, 2], A[2, 3], A[3, 0], A[3, 1], A[3, 2], A[3, 3])
                perspective = params[m, PERSPECTIVE] != 0.0
                near, far, texel = params[m, NEAR], params[m, FAR], params[m, TEXEL]
                # An unsigned index: with a signed one every access carries Numba's
                # negative-index wraparound (docs/performance.md).
                for j in range(np.uint64(start), np.uint64(end)):
                    xw[j], yw[j], zw[j], z[j] = _in_map(
                        Q, toward, orthographic, M, perspective, near, far, texel, size, pcf,
                        (P[0, j], P[1, j], P[2, j]), (N[0, j], N[1, j], N[2, j]))
            start = end
        for j in range(n):
            visibility[k, j] = 1.0 if of[j] < 0 else _map_test(depth, of[j], xw[j], yw[j],
                                                               zw[j], z[j], pcf)
