"""The elementary illumination model of SPEC §3, written once.

Both renderers call these functions: the rasterizer per face (flat), per vertex
(Gouraud) or per pixel (Phong), the ray tracer per hit. Materials and lights reach
the kernels as packed float rows (layouts below, produced by ``Material.pack`` and
``Light.pack``), so light types are data, not separate kernels.

All vectors are unit 3-tuples: N the surface normal, L towards the light, V towards
the viewer.
"""

import math

import numpy as np
from numba import njit

from .vec import dot, normalize, reflect, sub

# Packed material row (float64[MATERIAL_SIZE]), per colour channel R, G, B.
MAT_KA = 0          # ka, ambient reflectance (3)
MAT_KD = 3          # kd, diffuse reflectance (3)
MAT_KS = 6          # ks, specular reflectance (3)
MAT_EMISSION = 9    # emitted colour (3)
MAT_SHININESS = 12  # n, the Phong exponent (1)
MAT_TEXTURE = 13    # index into the packed textures, −1 for none (SPEC §5)
MAT_WRAP_S = 14     # textures.WRAP_* for u
MAT_WRAP_T = 15     # textures.WRAP_* for v
MAT_FILTER = 16     # textures.FILTER_*
MAT_UV = 17         # the top two rows of the 3x3 (u, v) transform, row-major (6)
MAT_REFLECTIVITY = 23  # kr, mirror weight per channel (3); ray tracer (SPEC §6)
MAT_TRANSPARENCY = 26  # kt, refracted weight per channel (3); ray tracer
MAT_IOR = 29           # index of refraction of the material's inside (η of eq. 27)
MATERIAL_SIZE = 30

# Packed light row (float64[LIGHT_SIZE]).
LIGHT_TYPE = 0          # one of POINT, DIRECTIONAL, SPOT, AREA
LIGHT_POSITION = 1      # world position (3); point, spot and area (its centre)
LIGHT_DIRECTION = 4     # unit direction the light travels (3); directional and spot
LIGHT_INTENSITY = 7     # Ip per channel (3)
LIGHT_ATTENUATION = 10  # kc, kl, kq of 1 / (kc + kl d + kq d²) (3)
LIGHT_SPOT_COS = 13     # cosine of the spot cut-off angle
LIGHT_SPOT_EXPONENT = 14
LIGHT_AREA_U = 15       # an area light's edges (3 + 3), world vectors; centre at POSITION
LIGHT_AREA_V = 18
LIGHT_AREA_SAMPLES = 21  # n: its shadow is sampled at n x n points (area_point)
LIGHT_SIZE = 22

POINT = 0
DIRECTIONAL = 1
SPOT = 2
AREA = 3  # shaded as the point light at its centre; only its shadow is spread (area_point)

# Specular models, chosen at run time.
SPECULAR_PHONG = 0
SPECULAR_BLINN = 1

# The terms of eq. (26) one by one (SPEC §3 "Terms, one by one"; lx.explain), as rows of
# a float array per point: what the renderers' own kernels write beside the colour when
# they are handed such an array, and skip when it is empty (NO_TERMS, as a render hands
# them: the same argument types, so one compiled kernel serves both).
TERM_AMBIENT = 0        # ka Ia (3)
TERM_EMISSION = 3       # ke (3)
TERM_DIFFUSE = 6        # Σ lights' diffuse terms (3), as stored (after the texel)
TERM_SPECULAR = 9       # Σ lights' specular terms (3)
TERM_LIGHTS = 12        # then LIGHT_TERMS rows for each light, in the scene's order:
LT_DIFFUSE = 0          #   Ip kd (N·L) f · s (3), f = attenuation × spot factor
LT_SPECULAR = 3         #   Ip ks (R·V)^n f · s (3), zero where N·L <= 0
LT_ATTENUATION = 6      #   f (1)
LT_N_DOT_L = 7          #   max(N·L, 0), cos θ of eq. (21) (1)
LT_R_DOT_V = 8          #   what n raises: max(R·V, 0), or N·H (Blinn); 0 where f·(N·L) is 0 (1)
LIGHT_TERMS = 9
# then, where a frame has them, each light's visibility s (visibility_row): 3 rows per
# light in the ray tracer (its shadow rays' transmission per channel), 1 in the
# rasterizer with shadow maps, none without (rows nobody reads are bytes written per
# pixel: at 1920x1080 the writes are most of what an explain costs over a render).


def term_rows(n_lights, visibility_rows=0):
    """How many term rows a point has with n_lights lights (TERM_*, LT_*), each light's
    visibility taking visibility_rows rows after them."""
    return TERM_LIGHTS + (LIGHT_TERMS + visibility_rows) * n_lights


@njit(cache=True, inline="always")
def visibility_row(n_lights, k, visibility_rows):
    """The first of light k's visibility rows (term_rows)."""
    return TERM_LIGHTS + LIGHT_TERMS * n_lights + visibility_rows * k


#: What a render hands the kernels for ``terms``: float32 (0, 0, 0), the type of lx.explain's
#: (H, W, rows) array, so a render and an explain run one compiled kernel (Numba compiles a
#: kernel once per argument type: a None here cost a second compile of every shading kernel
#: and of the ray tracer). Writable, as explain's array is
#: (Numba types a read-only array apart); with no element, nothing can be written to it.
NO_TERMS = np.empty((0, 0, 0), np.float32)


@njit(cache=True, inline="always")
def wants_terms(terms):
    """Whether the kernel is explaining: terms float (H, W, rows) or a point batch's
    float64 (rows, n) has elements (NO_TERMS and its (0, n) batches have none; a batch
    of no points has nothing to explain either)."""
    return terms.size != 0


@njit(cache=True)
def material_uv(material, u, v):
    """(u, v) through the material's 2D texture transform (rows MAT_UV: offset, rotation, scale)."""
    m = MAT_UV
    return (material[m] * u + material[m + 1] * v + material[m + 2],
            material[m + 3] * u + material[m + 4] * v + material[m + 5])


MAX_SQUARING_EXPONENT = 4096  # integer exponents up to this are raised by repeated squaring


@njit(cache=True, error_model="numpy")
def power(x, n):
    """x ** n for x >= 0. An integer n (the usual Phong exponent) is applied by repeated
    squaring — several times cheaper than pow, within a few ulp of it, and the same
    sequence of products as power_batch, so both renderers get identical highlights."""
    if n != math.floor(n) or not 0.0 <= n <= MAX_SQUARING_EXPONENT:
        return x ** n
    k = int(n)
    result = 1.0
    while k:
        if k & 1:
            result *= x
        x *= x
        k >>= 1
    return result


@njit(cache=True, error_model="numpy")
def attenuation(d, kc, kl, kq):
    """1 / (kc + kl d + kq d²); the notes' 1/(d + d0), eq. (22)(25), is kc = d0, kl = 1, kq = 0."""
    return 1.0 / (kc + kl * d + kq * d * d)


@njit(cache=True, error_model="numpy")
def lambert(N, L):
    """cos θ = N·L of eq. (21)(22), zero when the light is behind the surface."""
    return max(dot(N, L), 0.0)


@njit(cache=True, error_model="numpy")
def halfway(L, V):
    """H = normalize(L + V), Blinn's halfway vector."""
    return normalize((L[0] + V[0], L[1] + V[1], L[2] + V[2]))


@njit(cache=True, error_model="numpy")
def specular_base(N, L, V, blinn):
    """What the exponent n raises: R·V of eq. (24)(25) with R = 2N(N·L) − L (eq. 29), or
    Blinn–Phong's N·H with H = normalize(L + V) (SPEC §3 extensions)."""
    return dot(N, halfway(L, V)) if blinn else dot(reflect(L, N), V)


@njit(cache=True, error_model="numpy")
def point_incidence(Q, P, kc, kl, kq):
    """(L, d, att): the unit vector from P towards a light at Q, the distance, and the
    attenuation 1 / (kc + kl d + kq d²) there; zero L and att when P is at Q."""
    t = sub(Q, P)
    d = math.sqrt(dot(t, t))
    if d == 0.0:
        return (0.0, 0.0, 0.0), 0.0, 0.0
    inv = 1.0 / d
    return (t[0] * inv, t[1] * inv, t[2] * inv), d, attenuation(d, kc, kl, kq)


@njit(cache=True)
def incidence(light, P):
    """Where light ``light`` (a packed row) comes from, seen from point ``P``.

    Returns ``(L, d, factor)``: the unit vector towards the light, the distance to it
    (inf for a directional light) and the factor that scales Ip there — attenuation
    and, for a spot light, OpenGL's spot factor (cos of the angle off-axis)^exponent,
    zero outside the cut-off cone.
    """
    kind = int(light[LIGHT_TYPE])
    if kind == DIRECTIONAL:
        D = (light[LIGHT_DIRECTION], light[LIGHT_DIRECTION + 1], light[LIGHT_DIRECTION + 2])
        return (-D[0], -D[1], -D[2]), math.inf, 1.0
    L, d, factor = point_incidence(
        (light[LIGHT_POSITION], light[LIGHT_POSITION + 1], light[LIGHT_POSITION + 2]), P,
        light[LIGHT_ATTENUATION], light[LIGHT_ATTENUATION + 1], light[LIGHT_ATTENUATION + 2])
    if kind == SPOT and factor != 0.0:
        D = (light[LIGHT_DIRECTION], light[LIGHT_DIRECTION + 1], light[LIGHT_DIRECTION + 2])
        cos_off_axis = -dot(L, D)
        if cos_off_axis < light[LIGHT_SPOT_COS]:
            return L, d, 0.0
        factor *= cos_off_axis ** light[LIGHT_SPOT_EXPONENT]
    return L, d, factor


@njit(cache=True)
def shadow_rays(light):
    """How many shadow rays a light's visibility is the mean of: n x n (the points
    area_point gives) for an area light of ``samples: n``, else 1."""
    return int(light[LIGHT_AREA_SAMPLES]) ** 2 if int(light[LIGHT_TYPE]) == AREA else 1


@njit(cache=True)
def area_point(light, k):
    """Sample point k (0 <= k < n²) of an area light: the centre of cell (i, j) = divmod(k, n)
    of an n x n grid over its rectangle, centre + ((j + ½)/n − ½) u + ((i + ½)/n − ½) v —
    the strata of the ray tracer's pixel samples, without the jitter."""
    n = int(light[LIGHT_AREA_SAMPLES])
    i, j = divmod(k, n)
    a, b = (j + 0.5) / n - 0.5, (i + 0.5) / n - 0.5
    return (light[LIGHT_POSITION] + a * light[LIGHT_AREA_U] + b * light[LIGHT_AREA_V],
            light[LIGHT_POSITION + 1] + a * light[LIGHT_AREA_U + 1] + b * light[LIGHT_AREA_V + 1],
            light[LIGHT_POSITION + 2] + a * light[LIGHT_AREA_U + 2] + b * light[LIGHT_AREA_V + 2])


@njit(cache=True, error_model="numpy")
def _weights(N, L, V, factor, blinn):
    """What one light adds at one point, before the colours: (att · N·L, the specular
    base, and the factor its power is scaled by: att where the base is positive) — all
    zero where the light is behind the surface (no highlight from a hidden light)."""
    ndotl = lambert(N, L)
    lit = ndotl > 0.0 and factor != 0.0
    s = specular_base(N, L, V, blinn)
    if not lit:
        return 0.0, 0.0, 0.0
    if s <= 0.0:
        return factor * ndotl, 0.0, 0.0
    return factor * ndotl, s, factor


@njit(cache=True)
def light_factors(P, N, V, light, specular_model):
    """The scalar factors of one light at P (lx.explain): (f, max(N·L, 0), the specular
    base) — the attenuation × spot factor, the cos θ and the R·V (or N·H) that
    direct_light uses, from the same functions, so the terms are these factors' product."""
    L, _, factor = incidence(light, P)
    _, s, _ = _weights(N, L, V, factor, specular_model == SPECULAR_BLINN)
    return factor, lambert(N, L), s


@njit(cache=True)
def direct_light(P, N, V, material, light, specular_model):
    """One light's terms of eq. (26) at ``P``, per channel, as ``(diffuse, specular)``:

        diffuse = Ip kd (N·L) · att(d),   specular = Ip ks (R·V)^n · att(d)

    Both are zero when N·L <= 0 (no specular from a light behind the surface). They
    are kept apart because a texture modulates only the diffuse part (SPEC §5); the
    ray tracer multiplies both by the light's shadow transmission.
    """
    L, _, factor = incidence(light, P)
    ip, s, isp = _weights(N, L, V, factor, specular_model == SPECULAR_BLINN)
    if isp != 0.0:
        isp *= power(s, material[MAT_SHININESS])
    r, g, b = light[LIGHT_INTENSITY], light[LIGHT_INTENSITY + 1], light[LIGHT_INTENSITY + 2]
    return ((r * material[MAT_KD] * ip, g * material[MAT_KD + 1] * ip, b * material[MAT_KD + 2] * ip),
            (r * material[MAT_KS] * isp, g * material[MAT_KS + 1] * isp, b * material[MAT_KS + 2] * isp))


@njit(cache=True)
def illuminate_parts(P, N, V, material, lights, ambient, specular_model, visibility):
    """eq. (26) split the way texturing needs it (SPEC §5): ``(base, extra)`` with

        base  = ka Ia + Σ_lights s_l Ip kd (N·L) att     (what a texel multiplies)
        extra = emission + Σ_lights s_l Ip ks (R·V)^n att (added after, untextured)

    visibility: float64 (n_lights, 3), s_l per light and channel — how much of the light
    reaches P (the ray tracer's shadow transmission, SPEC §6; all ones in the rasterizer).
    """
    br = material[MAT_KA] * ambient[0]
    bg = material[MAT_KA + 1] * ambient[1]
    bb = material[MAT_KA + 2] * ambient[2]
    er, eg, eb = material[MAT_EMISSION], material[MAT_EMISSION + 1], material[MAT_EMISSION + 2]
    for i in range(lights.shape[0]):
        diffuse, specular = direct_light(P, N, V, material, lights[i], specular_model)
        sr, sg, sb = visibility[i, 0], visibility[i, 1], visibility[i, 2]
        br += sr * diffuse[0]
        bg += sg * diffuse[1]
        bb += sb * diffuse[2]
        er += sr * specular[0]
        eg += sg * specular[1]
        eb += sb * specular[2]
    return (br, bg, bb), (er, eg, eb)


@njit(cache=True)
def illuminate(P, N, V, material, lights, ambient, specular_model, visibility):
    """The whole model, eq. (26), at point ``P`` for every light in ``lights``:

        I = ke + ka Ia + Σ_lights s_l Ip [kd (N·L) + ks (R·V)^n] · att(d)

    P, N, V: 3-tuples (N, V unit); material: float64[MATERIAL_SIZE];
    lights: float64[n_lights, LIGHT_SIZE]; ambient: Ia, float64[3]; visibility: s_l,
    float64[n_lights, 3] (ones when nothing is in the way). Returns the unclamped (r, g, b).
    """
    base, extra = illuminate_parts(P, N, V, material, lights, ambient, specular_model, visibility)
    return (base[0] + extra[0], base[1] + extra[1], base[2] + extra[2])


@njit(cache=True)
def modulate(texel, base, extra):
    """texel · base + extra: OpenGL's modulate with a separate specular colour (SPEC §5)."""
    return (texel[0] * base[0] + extra[0], texel[1] * base[1] + extra[1],
            texel[2] * base[2] + extra[2])


# --- The same model over a batch of points, laid out for SIMD --------------------------
#
# The rasterizer's Phong mode evaluates eq. (26) at every visible pixel. One call of
# illuminate_parts per pixel is scalar code; the same terms over a batch of points in
# structure-of-arrays form (x, y, z in separate rows) compile to vector loops. Each loop
# below composes the scalar functions above (attenuation, lambert, reflect, halfway,
# power's squaring), so the equations still exist once.


@njit(cache=True, error_model="numpy")
def _light_weights(light, P, N, V, specular_model, diffuse, specular, specular_factor):
    """_weights for one light at every point of a batch. P, N, V: float64 (3, n);
    outputs float64 (n,). Point, area and directional lights are vector loops; a spot
    light goes through incidence point by point."""
    kind = int(light[LIGHT_TYPE])
    blinn = specular_model == SPECULAR_BLINN
    Q = (light[LIGHT_POSITION], light[LIGHT_POSITION + 1], light[LIGHT_POSITION + 2])
    D = (light[LIGHT_DIRECTION], light[LIGHT_DIRECTION + 1], light[LIGHT_DIRECTION + 2])
    kc, kl, kq = light[LIGHT_ATTENUATION], light[LIGHT_ATTENUATION + 1], light[LIGHT_ATTENUATION + 2]
    n = P.shape[1]
    if kind == POINT or kind == AREA:  # (an area light shades as the point at its centre)
        for i in range(n):
            L, _, att = point_incidence(Q, (P[0, i], P[1, i], P[2, i]), kc, kl, kq)
            diffuse[i], specular[i], specular_factor[i] = _weights(
                (N[0, i], N[1, i], N[2, i]), L, (V[0, i], V[1, i], V[2, i]), att, blinn)
    elif kind == DIRECTIONAL:
        L = (-D[0], -D[1], -D[2])
        for i in range(n):
            diffuse[i], specular[i], specular_factor[i] = _weights(
                (N[0, i], N[1, i], N[2, i]), L, (V[0, i], V[1, i], V[2, i]), 1.0, blinn)
    else:
        for i in range(n):
            L, _, factor = incidence(light, (P[0, i], P[1, i], P[2, i]))
            diffuse[i], specular[i], specular_factor[i] = _weights(
                (N[0, i], N[1, i], N[2, i]), L, (V[0, i], V[1, i], V[2, i]), factor, blinn)


@njit(cache=True, error_model="numpy")
def power_batch(x, exponent, result):
    """result = x ** exponent, float64 (n,) each, x overwritten: by power's repeated
    squaring (so the same products), one pass over the points per bit of the exponent,
    when it is a small integer; else by power itself."""
    n = x.shape[0]
    if exponent != math.floor(exponent) or not 0.0 <= exponent <= MAX_SQUARING_EXPONENT:
        for i in range(n):
            result[i] = power(x[i], exponent)
        return
    k = int(exponent)
    for i in range(n):
        result[i] = 1.0
    while k:
        if k & 1:
            for i in range(n):
                result[i] *= x[i]
        if k > 1:  # (the last square would not be used)
            for i in range(n):
                x[i] *= x[i]
        k >>= 1


@njit(cache=True)
def material_runs(material):
    """Where the runs of equal entries of material int (n,) start, and n: int64 (runs + 1,)."""
    n = material.shape[0]
    bounds = np.empty(n + 1, np.int64)
    runs = 0
    for i in range(n):
        if i == 0 or material[i] != material[i - 1]:
            bounds[runs] = i
            runs += 1
    bounds[runs] = n
    return bounds[:runs + 1]


@njit(cache=True, error_model="numpy")
def illuminate_batch(P, N, V, material, materials, lights, ambient, specular_model, base, extra,
                     terms, visibility=None):
    """illuminate_parts at n points at once.

    P, N, V: float64 (3, n) (N, V unit); material: int (n,) rows of materials (M,
    MATERIAL_SIZE); lights (n_lights, LIGHT_SIZE); ambient (3,). Writes base and extra,
    float64 (3, n), as illuminate_parts returns them. visibility: None (every light
    reaches every point: no shadows), or float64 (n_lights, n), s_l per light and point
    (the rasterizer's shadow maps), which scales that light's diffuse and specular terms
    as a shadow ray's transmission does in illuminate_parts.

    terms: float64 (0, n) (a render: skipped), or float64 (term_rows(n_lights, v), n) that
    gets each term apart (TERM_*, LT_*; the sums over lights are left to the caller): the
    same products _add_light adds into base and extra, added into zeroed rows, so base is
    exactly ambient + Σ diffuse in this order; with visibility, v = 1 and each light's
    visibility row (visibility_row) gets it (without, v = 0).

    The material's terms are applied run by run of points with one material (a batch of
    fragments is usually one run), on slices of the rows: its constants are then scalars
    and the loops vector loops (looked up point by point, they kept the loops scalar).
    """
    n = P.shape[1]
    diffuse, specular, specular_factor = np.empty(n), np.empty(n), np.empty(n)
    highlight = np.empty(n)
    runs = material_runs(material)
    for r in range(runs.shape[0] - 1):
        a, b = runs[r], runs[r + 1]
        mat = materials[material[a]]
        for c in range(3):
            base[c][a:b] = mat[MAT_KA + c] * ambient[c]
            extra[c][a:b] = mat[MAT_EMISSION + c]
    explaining = wants_terms(terms)
    if explaining:
        for c in range(3):   # element loops: see clip._clip_polygon
            for i in range(n):
                terms[TERM_AMBIENT + c, i] = base[c, i]
                terms[TERM_EMISSION + c, i] = extra[c, i]
    for k in range(lights.shape[0]):
        light = lights[k]
        _light_weights(light, P, N, V, specular_model, diffuse, specular, specular_factor)
        row = TERM_LIGHTS + LIGHT_TERMS * k
        if explaining:
            _light_factor_rows(light, P, N, specular, terms, row)
        if visibility is not None:  # (None: pruned when Numba compiles, so no cost)
            for i in range(n):
                diffuse[i] *= visibility[k, i]
                specular_factor[i] *= visibility[k, i]
            if explaining:
                row_v = visibility_row(lights.shape[0], k, 1)
                for i in range(n):
                    terms[row_v, i] = visibility[k, i]
        for r in range(runs.shape[0] - 1):
            a, b = runs[r], runs[r + 1]
            mat = materials[material[a]]
            power_batch(specular[a:b], mat[MAT_SHININESS], highlight[a:b])
            for c in range(3):
                ip_kd = light[LIGHT_INTENSITY + c] * mat[MAT_KD + c]
                ip_ks = light[LIGHT_INTENSITY + c] * mat[MAT_KS + c]
                _add_light(base[c][a:b], extra[c][a:b], diffuse[a:b], specular_factor[a:b],
                           highlight[a:b], ip_kd, ip_ks)
                if explaining:  # this light's own share, into its zeroed rows
                    _add_light(terms[row + LT_DIFFUSE + c][a:b], terms[row + LT_SPECULAR + c][a:b],
                               diffuse[a:b], specular_factor[a:b], highlight[a:b], ip_kd, ip_ks)


@njit(cache=True, error_model="numpy")
def _light_factor_rows(light, P, N, specular, terms, row):
    """One light's rows of terms (float64 (term_rows, n)) before its colours are added: the
    scalar factors at every point as light_factors gives them — f and max(N·L, 0) from
    the L and factor _light_weights took (the same functions, per kind of light), the
    specular base it kept, float64 (n,) — and zeroed colour rows. (light_factors itself,
    called per point, was most of an explained Phong pixel's cost: 65 ns per light.)"""
    kind = int(light[LIGHT_TYPE])
    Q = (light[LIGHT_POSITION], light[LIGHT_POSITION + 1], light[LIGHT_POSITION + 2])
    D = (light[LIGHT_DIRECTION], light[LIGHT_DIRECTION + 1], light[LIGHT_DIRECTION + 2])
    kc, kl, kq = light[LIGHT_ATTENUATION], light[LIGHT_ATTENUATION + 1], light[LIGHT_ATTENUATION + 2]
    for i in range(P.shape[1]):
        p = (P[0, i], P[1, i], P[2, i])
        if kind == POINT or kind == AREA:
            L, _, factor = point_incidence(Q, p, kc, kl, kq)
        elif kind == DIRECTIONAL:
            L, factor = (-D[0], -D[1], -D[2]), 1.0
        else:
            L, _, factor = incidence(light, p)
        terms[row + LT_ATTENUATION, i] = factor
        terms[row + LT_N_DOT_L, i] = lambert((N[0, i], N[1, i], N[2, i]), L)
        terms[row + LT_R_DOT_V, i] = specular[i]
    for c in range(3):
        terms[row + LT_DIFFUSE + c][:] = 0.0
        terms[row + LT_SPECULAR + c][:] = 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _add_light(base, extra, diffuse, specular_factor, highlight, ip_kd, ip_ks):
    """One light's share of one channel over a run of one material, float64 (m,) each:
    base += Ip kd · diffuse, extra += Ip ks · factor · highlight."""
    for i in range(base.shape[0]):
        base[i] += ip_kd * diffuse[i]
        extra[i] += ip_ks * (specular_factor[i] * highlight[i])
