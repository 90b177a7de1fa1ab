"""SPEC §3's eq. (26) written again in NumPy, from the SPEC alone (no luxel code): the
reference the renderers' pixels are checked against, with the lights as plain tuples."""

import math

import numpy as np

import luxel as lx


def unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def dot(a, b):
    return np.sum(np.asarray(a) * np.asarray(b), axis=-1)


def light_factors(P, N, V, light, model="phong"):
    """One light's factors at points P (..., 3) with unit normals N and view vectors V:
    (attenuation × spot, N·L, the specular base: R·V for 'phong', N·H for 'blinn', 0 where
    it is not > 0). A point exactly at the light gets no light (L is undefined there).

    light: ("point", position, Ip, (kc, kl, kq)), ("dir", direction_travelled, Ip) or
    ("spot", position, spot_direction, Ip, cutoff_radians, exponent, (kc, kl, kq)).
    """
    shape = P.shape[:-1]
    if light[0] == "dir":
        L = np.broadcast_to(-unit(light[1]), P.shape)
        att = np.ones(shape)
    else:
        to_light = np.asarray(light[1], float) - P
        d = np.linalg.norm(to_light, axis=-1)
        with np.errstate(invalid="ignore", divide="ignore"):
            L = np.where(d[..., None] > 0, to_light / d[..., None], 0.0)
            kc, kl, kq = light[-1]
            if light[0] == "point":
                att = 1.0 / (kc + kl * d + kq * d * d)
            else:  # spot, as OpenGL: (cos phi)^e inside the cut-off cone, 0 outside
                cutoff, expo = light[4], light[5]
                cos_phi = dot(-L, unit(light[2]))
                spot = np.where(cos_phi >= math.cos(cutoff),
                                np.maximum(cos_phi, 0.0) ** expo, 0.0)
                att = spot / (kc + kl * d + kq * d * d)
            att = np.where(d > 0, att, 0.0)
    ndl = dot(N, L)
    with np.errstate(invalid="ignore"):
        if model == "phong":
            s = dot(2.0 * N * ndl[..., None] - L, V)      # R·V, R from eq. (29)
        else:
            s = dot(N, unit(L + V))
        return att, ndl, np.where(s > 0, s, 0.0)


def eq26(P, N, V, mat, lights, Ia, model="phong", visibility=None, parts=False):
    """SPEC §3 eq. (26) per colour channel, vectorised over leading axes.

    mat: dict ka, kd, ks, n, (ke), each one value or one per point; lights: list of the
    tuples `light_factors` takes. visibility: None, or one array per light, (..., 3) or
    scalar, multiplying that light's terms (the ray tracer's shadow transmission).
    I = ke + ka Ia + sum s Ip [kd (N.L) + ks (R.V)^n] att, nothing when N.L <= 0.
    With ``parts=True``, (base, extra): ka Ia + the diffuse terms, ke + the specular terms.
    """
    P = np.asarray(P, float)
    N = unit(np.broadcast_to(N, P.shape))
    V = unit(np.broadcast_to(V, P.shape))
    shape = P.shape[:-1]
    ka = np.asarray(mat.get("ka", mat["kd"]), float)
    kd = np.asarray(mat["kd"], float)
    ks = np.asarray(mat.get("ks", 0.0), float) * np.ones(3)
    ke = np.asarray(mat.get("ke", 0.0), float) * np.ones(3)
    n = mat.get("n", 32.0)
    n = float(n) if np.ndim(n) == 0 else np.asarray(n, float)
    I = np.broadcast_to(ke + ka * np.asarray(Ia, float), shape + (3,)).copy()
    base = np.broadcast_to(ka * np.asarray(Ia, float), shape + (3,)).copy()
    extra = np.broadcast_to(ke, shape + (3,)).copy()
    for k, light in enumerate(lights):
        att, ndl, s = light_factors(P, N, V, light, model)
        s = np.where(s > 0, s ** n, 0.0)
        Ip = np.asarray(light[3] if light[0] == "spot" else light[2], float) * np.ones(3)
        lit = (ndl > 0)[..., None]
        seen = 1.0 if visibility is None else visibility[k]
        term = Ip * (kd * np.maximum(ndl, 0.0)[..., None] + ks * s[..., None]) * att[..., None]
        I += np.where(lit, term * seen if visibility is not None else term, 0.0)
        base += np.where(lit, Ip * kd * att[..., None] * ndl[..., None] * seen, 0.0)
        extra += np.where(lit, Ip * ks * att[..., None] * s[..., None] * seen, 0.0)
    return (base, extra) if parts else I


def light_tuple(light):
    """eq26's tuple of a luxel light (PointLight, DirectionalLight, SpotLight)."""
    if isinstance(light, lx.DirectionalLight):
        return ("dir", light.direction, light.intensity)
    k = tuple(light.attenuation)
    if isinstance(light, lx.SpotLight):
        return ("spot", light.position, light.direction, light.intensity, light.cutoff,
                light.exponent, k)
    return ("point", light.position, light.intensity, k)


def point(position, Ip=1.0, d0=1.0):
    """The notes' point light: 1/(d + d0) is kc = d0, kl = 1, kq = 0."""
    return ("point", position, Ip, (d0, 1.0, 0.0))


def lx_light(light):
    """The luxel light of one of eq26's light tuples."""
    if light[0] == "dir":
        return lx.DirectionalLight(direction=light[1], intensity=light[2])
    if light[0] == "spot":
        return lx.SpotLight(position=light[1], direction=light[2], intensity=light[3],
                            cutoff=light[4], exponent=light[5], attenuation=light[6])
    return lx.PointLight(position=light[1], intensity=light[2], attenuation=light[3])


def lx_material(mat, **kw):
    """The luxel Material of one of eq26's material dicts."""
    return lx.Material(ambient=mat.get("ka"), diffuse=mat["kd"], specular=mat.get("ks", 0.0),
                       shininess=mat.get("n", 32.0), emission=mat.get("ke", 0.0), **kw)
