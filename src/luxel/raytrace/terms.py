"""lx.explain with the ray tracer: the first hit's terms of eq. (26) and the colour by
path (local, kr·I_refl, kt·I_refr: SPEC §6), written out of `trace.trace` itself.
"""

import numpy as np
from numba import njit

from ..shading.illumination import (LIGHT_TERMS, LT_ATTENUATION, LT_DIFFUSE, LT_N_DOT_L,
                                    LT_R_DOT_V, LT_SPECULAR, TERM_AMBIENT,
                                    TERM_DIFFUSE, TERM_EMISSION, TERM_LIGHTS, TERM_SPECULAR,
                                    direct_light, illuminate_parts, light_factors, term_rows,
                                    visibility_row, wants_terms)

BRANCH = 13  # the ray stack's field (trace.STACK_FIELDS) of which ray of the first hit a
PATH_LOCAL, PATH_REFLECTED, PATH_REFRACTED = 0, 1, 2  # ray descends from (or its own local colour)

VISIBILITY_ROWS = 3  # a light's shadow transmission, per channel
PATH_ROWS = 9  # the colour by path, last: local, reflected, refracted (3 each)

# Each helper takes ``terms``: float32 (H, W, path_rows(n_lights)), or in a render
# illumination.NO_TERMS, of the same type (so a render and lx.explain run one compiled
# kernel), for which trace does not call them.

def path_rows(n_lights):
    """Term rows of a traced pixel: eq. (26)'s terms (illumination.term_rows, each light's
    visibility per channel: VISIBILITY_ROWS), then the colour by path: local, kr·I_refl and
    kt·I_refr of the first hit (3 each, SPEC §6)."""
    return term_rows(n_lights, VISIBILITY_ROWS) + PATH_ROWS


@njit(cache=True)
def clear_terms(terms, pixel, n_lights):
    """Before a pixel's primary ray: what a pixel that sees no surface shows (colour terms
    and paths 0, a light's scalar factors NaN)."""
    r, c = pixel
    for t in range(terms.shape[2]):
        terms[r, c, t] = 0.0
    for li in range(n_lights):
        row = TERM_LIGHTS + LIGHT_TERMS * li
        for t in range(LT_ATTENUATION, LIGHT_TERMS):
            terms[r, c, row + t] = np.nan
    for t in range(visibility_row(n_lights, 0, VISIBILITY_ROWS), terms.shape[2] - PATH_ROWS):
        terms[r, c, t] = np.nan


@njit(cache=True)
def branch_of(terms, stack, sp):
    """The path (PATH_*) the ray at stack[sp] belongs to; 0 in a render."""
    if not wants_terms(terms):
        return 0
    return int(stack[sp, BRANCH])


@njit(cache=True)
def tag_branch(terms, stack, sp, depth, parent, path):
    """The ray just pushed at stack[sp] belongs to ``path`` when pushed by the first hit
    (depth 0), else to its parent's path."""
    if not wants_terms(terms):
        return
    stack[sp, BRANCH] = path if depth == 0 else parent


@njit(cache=True)
def add_to_path(terms, pixel, path, w, colour):
    """What trace adds to the pixel's colour (w · colour), added to its path too."""
    if not wants_terms(terms):
        return
    first = terms.shape[2] - PATH_ROWS + 3 * path  # the paths are the last rows
    for ch in range(3):
        terms[pixel[0], pixel[1], first + ch] += w[ch] * colour[ch]


@njit(cache=True)
def first_hit_terms(terms, pixel, P, n, V, material, lights, ambient, specular_model,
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
        visible = visibility_row(lights.shape[0], li, VISIBILITY_ROWS)
        diffuse, specular = direct_light(P, n, V, material, lights[li], specular_model)
        for ch in range(3):
            s = visibility[li, ch]
            d, e = texel[ch] * (s * diffuse[ch]), s * specular[ch]
            terms[r, c, row + LT_DIFFUSE + ch] = d
            terms[r, c, row + LT_SPECULAR + ch] = e
            terms[r, c, visible + ch] = s
            sums[ch] += d
            sums[3 + ch] += e
        f, ndotl, base_n = light_factors(P, n, V, lights[li], specular_model)
        terms[r, c, row + LT_ATTENUATION] = f
        terms[r, c, row + LT_N_DOT_L] = ndotl
        terms[r, c, row + LT_R_DOT_V] = base_n
    for ch in range(3):
        terms[r, c, TERM_DIFFUSE + ch], terms[r, c, TERM_SPECULAR + ch] = sums[ch], sums[3 + ch]

