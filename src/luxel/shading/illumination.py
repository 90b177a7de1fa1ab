"""The elementary illumination model of SPEC §3, written once.

Both renderers call these functions: the rasterizer per face (flat), per vertex
(Gouraud) or per pixel (Phong), the ray tracer per hit. Materials and lights reach
the kernels as packed float rows (layouts below, produced by ``Material.pack`` and
``Light.pack``), so light types are data, not separate kernels.

All vectors are unit 3-tuples: N the surface normal, L towards the light, V towards
the viewer.
"""

import math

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
LIGHT_TYPE = 0          # one of POINT, DIRECTIONAL, SPOT
LIGHT_POSITION = 1      # world position (3); point and spot
LIGHT_DIRECTION = 4     # unit direction the light travels (3); directional and spot
LIGHT_INTENSITY = 7     # Ip per channel (3)
LIGHT_ATTENUATION = 10  # kc, kl, kq of 1 / (kc + kl d + kq d²) (3)
LIGHT_SPOT_COS = 13     # cosine of the spot cut-off angle
LIGHT_SPOT_EXPONENT = 14
LIGHT_SIZE = 15

POINT = 0
DIRECTIONAL = 1
SPOT = 2

# Specular models, chosen at run time.
SPECULAR_PHONG = 0
SPECULAR_BLINN = 1


@njit(cache=True)
def material_uv(material, u, v):
    """(u, v) through the material's 2D texture transform (rows MAT_UV: offset, rotation, scale)."""
    m = MAT_UV
    return (material[m] * u + material[m + 1] * v + material[m + 2],
            material[m + 3] * u + material[m + 4] * v + material[m + 5])


@njit(cache=True)
def attenuation(d, kc, kl, kq):
    """1 / (kc + kl d + kq d²); the notes' 1/(d + d0), eq. (22)(25), is kc = d0, kl = 1, kq = 0."""
    return 1.0 / (kc + kl * d + kq * d * d)


@njit(cache=True)
def lambert(N, L):
    """cos θ = N·L of eq. (21)(22), zero when the light is behind the surface."""
    return max(dot(N, L), 0.0)


@njit(cache=True)
def phong_specular(N, L, V, n):
    """(R·V)^n of eq. (24)(25) with R = 2N(N·L) − L (eq. 29); zero when R·V < 0."""
    rv = dot(reflect(L, N), V)
    if rv <= 0.0:
        return 0.0
    return rv ** n


@njit(cache=True)
def blinn_specular(N, L, V, n):
    """Blinn–Phong (N·H)^n with H = normalize(L + V) (SPEC §3 extensions)."""
    H = normalize((L[0] + V[0], L[1] + V[1], L[2] + V[2]))
    nh = dot(N, H)
    if nh <= 0.0:
        return 0.0
    return nh ** n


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
    to_light = sub((light[LIGHT_POSITION], light[LIGHT_POSITION + 1], light[LIGHT_POSITION + 2]), P)
    d = math.sqrt(dot(to_light, to_light))
    if d == 0.0:
        return (0.0, 0.0, 0.0), 0.0, 0.0
    L = (to_light[0] / d, to_light[1] / d, to_light[2] / d)
    factor = attenuation(d, light[LIGHT_ATTENUATION], light[LIGHT_ATTENUATION + 1],
                         light[LIGHT_ATTENUATION + 2])
    if kind == SPOT:
        D = (light[LIGHT_DIRECTION], light[LIGHT_DIRECTION + 1], light[LIGHT_DIRECTION + 2])
        cos_off_axis = -dot(L, D)
        if cos_off_axis < light[LIGHT_SPOT_COS]:
            return L, d, 0.0
        factor *= cos_off_axis ** light[LIGHT_SPOT_EXPONENT]
    return L, d, factor


@njit(cache=True)
def direct_light(P, N, V, material, light, specular_model):
    """One light's terms of eq. (26) at ``P``, per channel, as ``(diffuse, specular)``:

        diffuse = Ip kd (N·L) · att(d),   specular = Ip ks (R·V)^n · att(d)

    Both are zero when N·L <= 0 (no specular from a light behind the surface). They
    are kept apart because a texture modulates only the diffuse part (SPEC §5); the
    ray tracer multiplies both by the light's shadow transmission.
    """
    L, d, factor = incidence(light, P)
    ndotl = dot(N, L)
    if ndotl <= 0.0 or factor == 0.0:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    n = material[MAT_SHININESS]
    if specular_model == SPECULAR_BLINN:
        spec = blinn_specular(N, L, V, n)
    else:
        spec = phong_specular(N, L, V, n)
    ip = factor * ndotl
    isp = factor * spec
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
