"""Shading modes over the fragment buffer (SPEC §4, §5), all calling shading.illumination.

A fragment is a pixel and the face it sees; its perspective-correct barycentrics
b0, b1, b2 in that face are recovered from the face's clip coordinates
(interpolate.py: ``perspective_barycentrics``). Each mode is a small function of one fragment:

- flat:    the model once per face, at its centroid with its face normal (evaluated once
           per run of a row's pixels on the face: the same value every time);
- gouraud: the model at each vertex with the vertex normal, clamped to [0, 1],
           interpolated with the (perspective-correct) barycentrics;
- phong:   position and normal interpolated, the normal renormalised, the model at
           every pixel.

Shading runs on the fragments that won the depth test, so every mode shades only what
is visible: flat lights the faces, Gouraud the corners of faces, that own a pixel.

Textures (SPEC §5) are sampled per pixel in every mode, and multiply the model's
``base`` (ka Ia + diffuse) while the ``extra`` (emission + specular) is added after.
Flat and Gouraud therefore keep base and extra apart per face / vertex, each
clamped to [0, 1] as OpenGL clamps its primary and secondary colours; an untextured
material keeps the single clamped sum (extra = 0).
"""

import numpy as np
from numba import njit

from .._numba.prefetch import AHEAD, prefetch, prefetch_corners
from ..scene.camera import PACKED_EYE, PACKED_FORWARD, PACKED_ORTHOGRAPHIC
from ..scene.scene import VERTEX_NORMAL, VERTEX_POSITION
from ..shading.illumination import MAT_TEXTURE, illuminate_batch, modulate, wants_terms
from ..shading.vec import cross, normalize, sub
from .interpolate import (barycentrics, face_adjugate, interpolate, perspective_barycentrics,
                          pixel_ndc, texture_at)
from .explain_terms import (background_pattern, background_terms, carried_rows, store_terms,
                            term_rows_for)
from .shadows import visibility_batch

FLAT = 0
GOURAUD = 1
PHONG = 2
WIREFRAME = 3  # no surface shading: the background and the edges alone (edges.py)
SHADING_MODES = {"flat": FLAT, "gouraud": GOURAUD, "phong": PHONG, "wireframe": WIREFRAME}


@njit(cache=True, inline="always")
def _row3(a, i, first):
    return (a[i, first], a[i, first + 1], a[i, first + 2])


@njit(cache=True, inline="always")  # per fragment: no call, no reference counts
def view_vector(camera, P):
    """V, unit, from P towards the viewer; camera: Camera.pack()'s (PACKED_* offsets)."""
    if camera[PACKED_ORTHOGRAPHIC] != 0.0:
        f = PACKED_FORWARD
        return (-camera[f], -camera[f + 1], -camera[f + 2])
    e = PACKED_EYE
    return normalize((camera[e] - P[0], camera[e + 1] - P[1], camera[e + 2] - P[2]))


@njit(cache=True)
def _clamp01(c):
    return (min(max(c[0], 0.0), 1.0), min(max(c[1], 0.0), 1.0), min(max(c[2], 0.0), 1.0))


@njit(cache=True)
def _store_parts(out, i, material, base, extra):
    """out[i] = clamped base and extra (textured), or the clamped sum and zeros (untextured)."""
    if material[MAT_TEXTURE] >= 0:
        b, e = _clamp01(base), _clamp01(extra)
    else:
        b = _clamp01((base[0] + extra[0], base[1] + extra[1], base[2] + extra[2]))
        e = (0.0, 0.0, 0.0)
    out[i, 0], out[i, 1], out[i, 2] = b
    out[i, 3], out[i, 4], out[i, 5] = e


@njit(cache=True)
def phong_inputs(frag_face, bary, faces, vertices, camera, P, N, V):
    """Phong's interpolation step for a batch of fragments: P (the interpolated world
    position), N (the interpolated normal, renormalised) and V (towards the viewer),
    float64 (3, n) each, from frag_face int32 (n,), bary float64 (3, n) and the
    DrawList's vertices (V, 8)."""
    count = frag_face.shape[0]
    for k in range(count):
        if k + AHEAD < count:
            prefetch_corners(vertices, faces, frag_face[k + AHEAD])
        f = frag_face[k]
        b0, b1, b2 = bary[0, k], bary[1, k], bary[2, k]
        p = interpolate(vertices, faces, f, b0, b1, b2, VERTEX_POSITION)
        n = normalize(interpolate(vertices, faces, f, b0, b1, b2, VERTEX_NORMAL))
        v = view_vector(camera, p)
        for c in range(3):
            P[c, k], N[c, k], V[c, k] = p[c], n[c], v[c]


@njit(cache=True)
def lights_visible(shadows, lights, P, N, terms):
    """None when the frame has no shadows (shadows is None: pruned as Numba compiles), else
    float64 (n_lights, n): each light's visibility at each point of P with normal N,
    float64 (3, n), by its shadow maps (shadows.visibility_batch: looked up at every point
    only when the point batch's terms, which record it, are wanted)."""
    if shadows is None:
        return None
    visibility = np.empty((lights.shape[0], P.shape[1]))
    visibility_batch(shadows, lights, P, N, visibility, wants_terms(terms))
    return visibility


@njit(cache=True)
def store_lit(P, N, V, material, materials, lights, ambient, specular_model, shadows, out,
              terms):
    """out[j], float64 (6,): base and extra of eq. (26) at point j of P with unit normal N
    and view vector V, float64 (3, m) each, and material int32 (m,), clamped as
    _store_parts does — the per-face (flat) or per-vertex (Gouraud) colours; each light
    weighted by its shadow maps' visibility at the point (shadows: None for none); terms:
    the unclamped terms float64 (rows, m) (illuminate_batch; no rows: none)."""
    m = P.shape[1]
    base, extra = np.empty((3, m)), np.empty((3, m))
    illuminate_batch(P, N, V, material, materials, lights, ambient, specular_model, base, extra,
                     terms, lights_visible(shadows, lights, P, N, terms))
    for j in range(m):
        _store_parts(out, j, materials[material[j]], (base[0, j], base[1, j], base[2, j]),
                     (extra[0, j], extra[1, j], extra[2, j]))


@njit(cache=True)
def flat_parts(frag_face, frag_material, faces, vertices, camera, materials, lights, ambient,
               specular_model, shadows, base, extra, terms):
    """Flat's step for a batch of fragments, faces frag_face int32 (n,) of material
    frag_material: base and extra, float64 (3, n), of eq. (26) at each fragment's face
    centroid with the face normal, clamped as _store_parts does — the same for every pixel
    of a face. The model is evaluated once per run of fragments on one face, not once
    per visible face found beforehand: on the dragon nearly every pixel is a face of its
    own, and listing the visible faces cost more than lighting them where they are.
    terms: float64 (rows, 0), rows as in the frame's terms (none in a render). Returns the
    runs' unclamped terms, float64 (rows, runs), and each fragment's run, int32 (n,): a
    fragment's terms are its run's column (copied to every fragment, they cost more than
    the store itself)."""
    n = frag_face.shape[0]
    run = np.empty(n, np.int32)  # the run each fragment belongs to
    runs = np.int64(0)  # (not a literal 0: see shade_fragments' n)
    for k in range(n):
        if k == 0 or frag_face[k] != frag_face[k - 1]:
            runs += 1
        run[k] = runs - 1
    run_face, run_material = np.empty(runs, np.int32), np.empty(runs, np.int32)
    for k in range(n):
        run_face[run[k]], run_material[run[k]] = frag_face[k], frag_material[k]
    P, N, V = np.empty((3, runs)), np.empty((3, runs)), np.empty((3, runs))
    for j in range(runs):
        if j + 2 * AHEAD < runs:  # the face's row, which the corner prefetch below reads
            prefetch(faces, run_face[j + 2 * AHEAD])
        if j + AHEAD < runs:
            prefetch_corners(vertices, faces, run_face[j + AHEAD])
        f = run_face[j]
        a = _row3(vertices, faces[f, 0], VERTEX_POSITION)
        b = _row3(vertices, faces[f, 1], VERTEX_POSITION)
        c = _row3(vertices, faces[f, 2], VERTEX_POSITION)
        p = ((a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0, (a[2] + b[2] + c[2]) / 3.0)
        normal = normalize(cross(sub(b, a), sub(c, a)))
        v = view_vector(camera, p)
        for ch in range(3):
            P[ch, j], N[ch, j], V[ch, j] = p[ch], normal[ch], v[ch]
    parts = np.empty((runs, 6))
    run_terms = term_rows_for(terms, runs)
    store_lit(P, N, V, run_material, materials, lights, ambient, specular_model, shadows, parts,
              run_terms)
    for k in range(n):
        for ch in range(3):
            base[ch, k], extra[ch, k] = parts[run[k], ch], parts[run[k], 3 + ch]
    return run_terms, run


# Gouraud's slot_of entries: block << ROW_BITS | row in that block's table. A block lists
# at most 3 corners for each of its BLOCK_ROWS x 16384 pixels (< 2^19 rows), and an image
# has at most 16384 / BLOCK_ROWS = 2048 blocks (2^11), so both fit in an int32: half the
# memory of int64 to look up (docs/performance.md).
ROW_BITS = 19
ROW_MASK = (1 << ROW_BITS) - 1


@njit(cache=True)
def gouraud_parts(frag_face, frag_material, bary, faces, vertices, camera, materials, lights,
                  ambient, specular_model, shadows, block, slot_of, base, extra, terms):
    """Gouraud's step for a batch of fragments (block number ``block``), faces frag_face
    int32 (n,) of material frag_material, barycentrics bary float64 (3, n): base and
    extra, float64 (3, n), of eq. (26) at the face's three vertices with their vertex
    normals, each clamped as _store_parts does, interpolated with the barycentrics.

    Each vertex the batch needs is lit once, into the batch's own table lit (m, 6), in
    the order the fragments first need them; slot_of (V,) int32 (−1 on a frame's first
    call) says where: block << ROW_BITS | its row in that block's table. A vertex another
    block put is lit again here. slot_of may be written meanwhile by another thread:
    then a vertex is just lit once more, to the same value. (A (V, 6) table of every
    vertex's colours, written and read by vertex, waited on memory at every row: on the
    dragon the writes alone were a fifth of the step.)

    terms: float64 (rows, n) (no rows: none): each term lit unclamped at the vertices and
    interpolated as the colours are (carried_rows) (so their sum differs from the colour where a vertex
    colour was clamped, SPEC §4)."""
    n = frag_face.shape[0]
    slot = np.empty((3, n), np.int32)  # each corner's row in lit
    todo, todo_material = np.empty(3 * n, np.int32), np.empty(3 * n, np.int32)
    tag = block << ROW_BITS
    m = np.int64(0)  # (not a literal 0: see shade_fragments' n)
    for k in range(n):
        if k + AHEAD < n:
            prefetch_corners(slot_of, faces, frag_face[k + AHEAD])
        f = frag_face[k]
        for corner in range(3):
            v = faces[f, corner]
            where = slot_of[v]
            if where >> ROW_BITS == block:  # (−1 >> ROW_BITS is −1: no block)
                slot[corner, k] = where & ROW_MASK
            else:
                slot_of[v] = tag | m
                slot[corner, k] = m
                todo[m], todo_material[m] = v, frag_material[k]
                m += 1
    P, N, V = np.empty((3, m)), np.empty((3, m)), np.empty((3, m))
    for j in range(m):
        if j + AHEAD < m:
            prefetch(vertices, todo[j + AHEAD])
        p = _row3(vertices, todo[j], VERTEX_POSITION)
        normal = _row3(vertices, todo[j], VERTEX_NORMAL)
        view = view_vector(camera, p)
        for ch in range(3):
            P[ch, j], N[ch, j], V[ch, j] = p[ch], normal[ch], view[ch]
    lit = np.empty((m, 6))
    lit_terms = term_rows_for(terms, m)
    store_lit(P, N, V, todo_material[:m], materials, lights, ambient, specular_model, shadows,
              lit, lit_terms)
    for k in range(n):
        i, j, l = slot[0, k], slot[1, k], slot[2, k]
        b0, b1, b2 = bary[0, k], bary[1, k], bary[2, k]
        for ch in range(3):
            base[ch, k] = b0 * lit[i, ch] + b1 * lit[j, ch] + b2 * lit[l, ch]
            extra[ch, k] = b0 * lit[i, 3 + ch] + b1 * lit[j, 3 + ch] + b2 * lit[l, 3 + ch]
    if wants_terms(terms):
        carried = carried_rows(terms.shape[0])
        for k in range(n):
            i, j, l = slot[0, k], slot[1, k], slot[2, k]
            b0, b1, b2 = bary[0, k], bary[1, k], bary[2, k]
            for t in carried:
                terms[t, k] = b0 * lit_terms[t, i] + b1 * lit_terms[t, j] + b2 * lit_terms[t, l]


BLOCK_ROWS = 8  # image rows shaded as one batch


@njit(cache=True, inline="always")
def _resolve(color, resolve, resolve_row, resolve_column, n_resolve, n_samples):
    """The multisample resolve (SPEC §1) of the pixels whose samples saw more than one
    thing: color[row, column] = the mean of the pixel's samples, resolve (n, 3) holding
    their sum (Σ weight · colour). (A pixel whose samples all saw one face, or all none,
    is that colour itself: N · c / N is c exactly, N a power of two.)"""
    for p in range(n_resolve):
        r, c = resolve_row[p], resolve_column[p]
        for ch in range(3):
            color[r, c, ch] = resolve[p, ch] / n_samples


@njit(cache=True, inline="always")  # into one kernel per mode (SHADERS), which fixes ``mode``
def shade_fragments(mode, first_block, end_block, blocks, color, face, multisample, mesh,
                    lighting, slot_of, texels, table, n_levels, background, terms, band):
    """Colour every pixel of the fragment buffer face (H, W) in ``mode`` into color,
    float32 (H, W, 3), in [0, 1], blocks of BLOCK_ROWS rows in parallel, in the order
    ``blocks`` (schedule.interleaved): a call shades blocks[first_block:end_block]
    (schedule.run_parts runs the parts at once).

    multisample: None (one sample, the pixel's centre), or (sample_face (H, W·N), mixed
    (H, W)) as pipeline.Fragments has them, and the N sample points (rasterize.sample_tuple:
    N a constant of the compiled kernel): each face seen by some sample of a pixel is
    shaded once, at the pixel centre (even where the centre lies outside it, as GL
    without sample shading), and the pixel gets the mean over its samples of their face's
    colour or the background (SPEC §1), summed in a resolve entry where the samples saw
    different faces (mixed); where all saw one, it is that colour (N · c / N = c).

    mesh = (faces, vertices, clip, face_material): the DrawList's, and clip
    (V, 4) the vertices' clip coordinates, from which each pixel's perspective-correct
    barycentrics are recovered (perspective_barycentrics); lighting = (materials, lights,
    ambient, camera, specular_model, shadows: None or the shadow maps, shadows.shadow_maps);
    slot_of int32 (V,), all −1, is Gouraud's
    per-vertex scratch (gouraud_parts); texels is None for a frame
    without textures.

    BLOCK_ROWS rows at a time, in three steps: the block's fragments and their
    barycentrics; base and extra of eq. (26) for all of them at once (Phong:
    illuminate_batch, whose loops are SIMD); then texture, clamp and store.

    terms: illumination.NO_TERMS (a render), or float32 (H, W, term_rows(n_lights)) for
    lx.explain (one sample): every term apart, unclamped, from the same steps (see
    term_rows_for); 0 and NaN on pixels that see no surface.

    band = (first, height): color and face hold image rows first ... first + H − 1 of a
    frame ``height`` rows tall (the whole frame: (0, H)); pixels keep the frame's NDC.
    """
    faces, vertices, clip, face_material = mesh
    materials, lights, ambient, camera, specular_model, shadows = lighting
    H, W = color.shape[0], color.shape[1]
    first, frame_height = band
    n_samples = 1 if multisample is None else len(multisample[2])  # a constant: loops unroll
    screen = (float(W), float(frame_height))
    bg = _clamp01((background[0], background[1], background[2]))
    ndc_x, ndc_y = pixel_ndc(W, frame_height)
    ndc_y = ndc_y[first:first + H]
    pattern = background_pattern(terms, lights.shape[0])
    for b in range(first_block, end_block):
        top, bottom = blocks[b] * BLOCK_ROWS, min(H, (blocks[b] + 1) * BLOCK_ROWS)
        # 1. The fragments: pixel, face, material, perspective barycentrics. One pass over
        # the block's pixels lists the covered ones and writes the background elsewhere.
        # Multisampled: a pixel whose samples all saw one face is one fragment, as with
        # one sample; else one fragment per distinct face among its samples, with how
        # many samples it won (weight) and the pixel's resolve entry (slot), which starts
        # at the background's share.
        size = (bottom - top) * W * n_samples
        row, column = np.empty(size, np.int32), np.empty(size, np.int32)
        frag_face = np.empty(size, np.int32)
        many = multisample is not None
        weight = np.empty(size if many else 0, np.int32)
        slot = np.empty(size if many else 0, np.int32)
        resolve = np.empty(((bottom - top) * W if many else 0, 3))
        resolve_row = np.empty((bottom - top) * W if many else 0, np.int32)
        resolve_column = np.empty((bottom - top) * W if many else 0, np.int32)
        n = n_resolve = np.int64(0)  # (a literal 0 would type the kernels called with n twice)
        for r in range(top, bottom):
            for c in range(W):
                f = face[r, c]
                if multisample is None or not multisample[1][r, c]:  # every sample saw f
                    if f >= 0:
                        row[n], column[n], frag_face[n] = r, c, f
                        if many:
                            slot[n] = -1
                        n += 1
                    else:
                        color[r, c, 0], color[r, c, 1], color[r, c, 2] = bg
                        background_terms(terms, pattern, r, c)
                    continue
                first, empty = n, 0
                for k in range(c * n_samples, (c + 1) * n_samples):
                    f = multisample[0][r, k]
                    if f < 0:
                        empty += 1
                        continue
                    q = first
                    while q < n and frag_face[q] != f:
                        q += 1
                    if q == n:
                        row[n], column[n], frag_face[n] = r, c, f
                        weight[n], slot[n] = 0, n_resolve
                        n += 1
                    weight[q] += 1
                resolve_row[n_resolve], resolve_column[n_resolve] = r, c
                for ch in range(3):
                    resolve[n_resolve, ch] = empty * bg[ch]
                n_resolve += 1
        if n == 0:
            continue
        row, column, frag_face = row[:n], column[:n], frag_face[:n]
        frag_material = np.empty(n, np.int32)
        for k in range(n):
            frag_material[k] = face_material[frag_face[k]]
        bary = np.empty((3, n if mode != FLAT else 0))  # a flat colour needs none
        if mode != FLAT:
            barycentrics(frag_face, row, column, ndc_x, ndc_y, faces, clip, bary)
        # 2. base and extra of eq. (26) per fragment.
        base = np.empty((3, n))
        extra = np.empty((3, n))
        block_terms = term_rows_for(terms, n if mode != FLAT else np.int64(0))
        term_column = np.empty(0, np.int32)  # flat: each fragment's column of block_terms
        if mode == PHONG:
            P, N, V = np.empty((3, n)), np.empty((3, n)), np.empty((3, n))
            phong_inputs(frag_face, bary, faces, vertices, camera, P, N, V)
            illuminate_batch(P, N, V, frag_material, materials, lights, ambient, specular_model,
                             base, extra, block_terms,
                             lights_visible(shadows, lights, P, N, block_terms))
        elif mode == FLAT:
            block_terms, term_column = flat_parts(
                frag_face, frag_material, faces, vertices, camera, materials, lights, ambient,
                specular_model, shadows, base, extra, block_terms)
        else:
            gouraud_parts(frag_face, frag_material, bary, faces, vertices, camera, materials,
                          lights, ambient, specular_model, shadows, b, slot_of, base, extra,
                          block_terms)
        # 3. Texture (modulates base, SPEC §5), clamp, store.
        for k in range(n):
            r, c, f = row[k], column[k], frag_face[k]
            lo = (base[0, k], base[1, k], base[2, k])
            hi = (extra[0, k], extra[1, k], extra[2, k])
            col = _clamp01((lo[0] + hi[0], lo[1] + hi[1], lo[2] + hi[2]))
            texel = (1.0, 1.0, 1.0, 1.0)
            if texels is not None:  # None: a frame without textures (compiled out)
                if materials[frag_material[k], MAT_TEXTURE] >= 0:
                    material = materials[frag_material[k]]
                    adj = face_adjugate(clip, faces, f)
                    b0, b1, b2, s = perspective_barycentrics(adj, ndc_x[c], ndc_y[r])
                    texel = texture_at(f, b0, b1, b2, adj, s, faces, vertices, material, texels,
                                       table, n_levels, screen)
                    col = _clamp01(modulate(texel, lo, hi))
            if not many or slot[k] < 0:
                color[r, c, 0], color[r, c, 1], color[r, c, 2] = col
                store_terms(terms, block_terms, term_column[k] if mode == FLAT else k, r, c,
                             texel, lights.shape[0])
            else:
                for ch in range(3):
                    resolve[slot[k], ch] += weight[k] * col[ch]
        if many:
            _resolve(color, resolve, resolve_row, resolve_column, n_resolve, n_samples)


# One parallel kernel per mode: inlined with its mode a constant, shade_fragments keeps only
# that mode's step, so a program that renders in one mode compiles one (on the first run,
# compiling all three steps into one kernel cost seconds of a cold start). Each shades the
# blocks first ... end − 1 (schedule.run_parts).
@njit(cache=True, nogil=True)
def shade_flat(first, end, blocks, color, face, multisample, mesh, lighting, slot_of, texels,
               table, n_levels, background, terms, band):
    shade_fragments(FLAT, first, end, blocks, color, face, multisample, mesh, lighting, slot_of,
                    texels, table, n_levels, background, terms, band)


@njit(cache=True, nogil=True)
def shade_gouraud(first, end, blocks, color, face, multisample, mesh, lighting, slot_of, texels,
                  table, n_levels, background, terms, band):
    shade_fragments(GOURAUD, first, end, blocks, color, face, multisample, mesh, lighting,
                    slot_of, texels, table, n_levels, background, terms, band)


@njit(cache=True, nogil=True)
def shade_phong(first, end, blocks, color, face, multisample, mesh, lighting, slot_of, texels,
                table, n_levels, background, terms, band):
    shade_fragments(PHONG, first, end, blocks, color, face, multisample, mesh, lighting, slot_of,
                    texels, table, n_levels, background, terms, band)


SHADERS = {FLAT: shade_flat, GOURAUD: shade_gouraud, PHONG: shade_phong}
