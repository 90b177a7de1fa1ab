"""lx.explain's terms of eq. (26), one by one, out of the shading kernels that render
(shade.py).

Every shading step (shade.py) takes a ``terms`` argument: in a render one with no rows
(illumination.NO_TERMS, and (0, n) batches of it), which each step skips at run time, or
float64 (term_rows, n) rows (illumination.TERM_*, LT_*) that the step fills for its
points beside base and extra, unclamped; shade_fragments stores them per pixel
(store_terms, background_terms). The
argument types are the same either way, so a render and lx.explain share one compiled
kernel per mode.
"""

import numpy as np
from numba import njit

from ..shading.illumination import (LIGHT_TERMS, LT_ATTENUATION, LT_DIFFUSE, LT_SPECULAR,
                                    TERM_AMBIENT, TERM_DIFFUSE, TERM_EMISSION, TERM_LIGHTS,
                                    TERM_SPECULAR, wants_terms)


@njit(cache=True)
def term_rows_for(terms, n):
    """Scratch term rows for n points, float64 (rows, n), where terms (.., rows) is the
    output they go to: (0, n) in a render."""
    return np.empty((terms.shape[-1] if terms.ndim == 3 else terms.shape[0], n))


@njit(cache=True)
def carried_rows(rows):
    """The rows of a point's terms that the steps compute and Gouraud interpolates to its
    fragments, int64: all but the sums over lights (store_terms adds those up)."""
    carried = np.empty(max(rows - (TERM_LIGHTS - TERM_DIFFUSE), 0), np.int64)
    for i in range(carried.shape[0]):
        carried[i] = i if i < TERM_DIFFUSE else i + TERM_LIGHTS - TERM_DIFFUSE
    return carried


@njit(cache=True)
def background_pattern(terms, n_lights):
    """What a pixel that sees no surface holds, float32 (rows,): colour terms 0, each
    light's scalar factors and visibility NaN (no rows in a render)."""
    rows = terms.shape[2] if wants_terms(terms) else 0
    pattern = np.zeros(rows, np.float32)
    if rows:
        for k in range(n_lights):
            row = TERM_LIGHTS + LIGHT_TERMS * k
            pattern[row + LT_ATTENUATION:row + LIGHT_TERMS] = np.nan
        pattern[TERM_LIGHTS + LIGHT_TERMS * n_lights:] = np.nan
    return pattern


@njit(cache=True, inline="always")
def background_terms(terms, pattern, r, c):
    """Pixel (r, c) sees no surface: its terms are the pattern (background_pattern), one
    element loop the compiler turns into vector stores (slices per pixel cost several
    times as much: most of a 1920x1080 frame is background)."""
    for t in range(pattern.shape[0]):
        terms[r, c, t] = pattern[t]


@njit(cache=True, inline="always")  # per pixel: no call, no reference counts
def store_terms(terms, block, k, r, c, texel, n_lights):
    """Pixel (r, c)'s terms from row k of block (float64 (rows, n)), the texel
    multiplying ka Ia and the diffuse terms as it multiplies base (modulate), and the
    sums over lights of the diffuse and specular terms as stored."""
    if not wants_terms(terms):
        return
    last = TERM_LIGHTS + LIGHT_TERMS * n_lights
    for row in range(TERM_LIGHTS, last, LIGHT_TERMS):
        for t in range(row + LT_ATTENUATION, row + LIGHT_TERMS):
            terms[r, c, t] = block[t, k]
    for t in range(last, terms.shape[2]):  # the lights' visibility (shadow maps)
        terms[r, c, t] = block[t, k]
    for ch in range(3):
        t = texel[ch]
        terms[r, c, TERM_AMBIENT + ch] = t * block[TERM_AMBIENT + ch, k]
        terms[r, c, TERM_EMISSION + ch] = block[TERM_EMISSION + ch, k]
        diffuse = specular = 0.0
        for row in range(TERM_LIGHTS, last, LIGHT_TERMS):
            d = t * block[row + LT_DIFFUSE + ch, k]
            s = block[row + LT_SPECULAR + ch, k]
            terms[r, c, row + LT_DIFFUSE + ch], terms[r, c, row + LT_SPECULAR + ch] = d, s
            diffuse += d
            specular += s
        terms[r, c, TERM_DIFFUSE + ch], terms[r, c, TERM_SPECULAR + ch] = diffuse, specular
