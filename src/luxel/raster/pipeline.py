"""The rasterization pipeline, its stages in order (SPEC §1, §4):

    vertex → clip → viewport → rasterize → shade

Each stage is one function here; the per-triangle and per-pixel work is in Numba
kernels (clip.py, rasterize.py, shade.py). The boundary is the fragment buffer: the
rasterizer says which face each pixel sees and at what depth; shading modes are
functions over that buffer (each recovering the pixel's perspective-correct
barycentrics in its face) and never see a triangle's screen position.
"""

from dataclasses import dataclass

import numpy as np
from numba import njit

from .. import transforms as T
from .._numba.buffers import frame_buffers
from .._numba.schedule import interleaved, run_parts, thread_count
from .._numba.signatures import read_only
from ..shading.illumination import NO_TERMS, SPECULAR_BLINN, SPECULAR_PHONG
from . import clip as clipping
from .binning import RANGES, bin_triangles, setup_triangles
from .rasterize import SUBPIXEL, TILE_HEIGHT, rasterize_tiles, sample_tuple, tile_shift
from .edges import draw_edges
from .shade import BLOCK_ROWS, GOURAUD, SHADERS, WIREFRAME
from .shadows import shadow_maps

SPECULAR_MODELS = {"phong": SPECULAR_PHONG, "blinn": SPECULAR_BLINN}

# Window coordinates stay within ±GUARD_PIXELS so 8-bit sub-pixel edge products fit in int64.
GUARD_PIXELS = 1 << 15


@dataclass
class Fragments:
    """The rasterizer's output (row 0 at the top).

    face: int32 (H, W), the scene face seen, −1 for none; depth: float32 (H, W), window
    z in [0, 1], 1.0 for none — at the pixel's centre, or with N = samples > 1 its nearest
    sample's (the first on a tie); coverage: int32 (H, W), triangles covering any sample
    of the pixel before the depth test. multisample: None for one sample, else
    (sample_face int32 (H, W·N), mixed bool (H, W)): where a pixel's samples saw different
    faces (or a face and none), mixed is True and its samples' faces are sample_face's
    columns i·N + k (written only there: elsewhere every sample saw face). The per-sample
    depths stay in the rasterizer's tiles. The perspective-correct barycentrics of a pixel
    in its face follow from the face and the pixel (interpolate.perspective_barycentrics).
    """

    face: np.ndarray
    depth: np.ndarray
    coverage: np.ndarray
    samples: int = 1
    order: np.ndarray = None  # int8 (T,) per raster triangle, rasterize.SKIP where it drew nothing
    multisample: tuple = None


def guard_band(width, height):
    """g of the guard-band planes |x|, |y| <= g w: window coordinates then stay within
    ±GUARD_PIXELS, so 8-bit sub-pixel edge products fit in int64."""
    return max(1.0, GUARD_PIXELS / max(width, height) - 1.0)


@njit(cache=True, inline="always")
def _window(clip, v, viewport, limit, window, fixed):
    """window[v] = (x_w, y_w, z_w, 1/w) of clip[v]; fixed[v] = x_w, y_w snapped to
    1/SUBPIXEL pixel (clamped to ±limit: only vertices clipping discards go beyond), as
    int32: |fixed| <= 2 GUARD_PIXELS · SUBPIXEL = 2^24, half the bytes of int64 to fetch."""
    w = clip[v, 3]
    inv_w = 1.0 / w if w != 0.0 else 0.0
    for k in range(3):
        window[v, k] = viewport[k, k] * (clip[v, k] * inv_w) + viewport[k, 3]
    window[v, 3] = inv_w
    for k in range(2):
        fixed[v, k] = np.int32(np.rint(min(max(window[v, k], -limit), limit) * SUBPIXEL))


@njit(cache=True, nogil=True)
def _vertices(first, end, positions, M, guard, viewport, limit, clip, codes, window, fixed):
    for v in range(first, end):   # (run_parts: vertices in parallel)
        x, y, z = positions[v, 0], positions[v, 1], positions[v, 2]
        for r in range(4):
            clip[v, r] = M[r, 0] * x + M[r, 1] * y + M[r, 2] * z + M[r, 3]
        codes[v] = clipping.outcode(clip[v, 0], clip[v, 1], clip[v, 2], clip[v, 3], guard)
        _window(clip, v, viewport, limit, window, fixed)


def vertex_stage(positions, view_projection, width, height):
    """World positions (V, 3) → clip coordinates (V, 4), clip = P · V · p; each vertex's
    outcode (V,) for clipping; and already its window coordinates (viewport_stage), which
    every vertex of a face that needs no clipping uses — one pass over the vertices."""
    n = len(positions)
    out = (frame_buffers.empty((n, 4), np.float64), frame_buffers.empty(n, np.uint8),
           frame_buffers.empty((n, 4), np.float64), frame_buffers.empty((n, 2), np.int32))
    run_parts(_vertices, n, positions, np.ascontiguousarray(view_projection, dtype=np.float64),
              guard_band(width, height), T.viewport(width, height), 2.0 * GUARD_PIXELS, *out)
    return out


def clip_stage(clip, codes, faces, width, height):
    """Cut faces that cross the near/far planes or the guard band (clip.py).

    Returns (new vertices (K, 4), triangles (T, 3), skip (T,), corner_bary (K, 3),
    source (C,)): the original faces first (those not wholly inside are skipped), then
    the clipped pieces, whose K new vertices follow the original ones.
    """
    if codes.any():  # some vertex is outside some plane: classify the faces
        status = clipping.classify_triangles(codes, faces)
        skip = status != clipping.INSIDE
    else:  # every vertex is inside every plane, so every face is
        skip = np.zeros(len(faces), np.bool_)
    if not skip.any():
        return np.zeros((0, 4)), faces, skip, np.zeros((0, 3)), np.zeros(0, np.int32)
    new_vertices, corner_bary, pieces, source = clipping.clip_triangles(
        clip, faces, status, guard_band(width, height))
    triangles = np.concatenate([faces, pieces + np.int32(len(clip))])
    skip = np.concatenate([skip, np.zeros(len(pieces), np.bool_)])
    return new_vertices, triangles, skip, corner_bary, source


@njit(cache=True, nogil=True)
def _to_window(first, end, clip, viewport, limit, window, fixed):
    for v in range(first, end):   # (run_parts)
        _window(clip, v, viewport, limit, window, fixed)


def viewport_stage(clip, width, height):
    """Clip (N, 4) → window (N, 4): x_w, y_w (y up), z_w in [0, 1] by ``transforms.viewport``
    after the divide by w, and 1/w (SPEC §1); plus x_w, y_w snapped to 1/SUBPIXEL of a pixel
    as int32 (N, 2), the coordinates coverage is decided on. (The vertex stage does this for
    the mesh's own vertices; here it is done for the vertices clipping adds.)"""
    window, fixed = np.empty_like(clip), np.empty((len(clip), 2), np.int32)
    run_parts(_to_window, len(clip), clip, T.viewport(width, height), 2.0 * GUARD_PIXELS,
              window, fixed)
    return window, fixed


def raster_attributes(draw, faces_and_pieces, n_vertices, corner_bary, source):
    """What the alpha test needs per raster triangle and vertex: material int32 (T,) and
    (u, v) float64 (N, 2) — the mesh's, and for clipped vertices Σ bk · uv of the source
    face's corners. Without a texture with alpha there is no alpha test, and nothing
    reads them: the mesh's own then (gathering them took 0.5 ms of each clipped shadow
    map of the bunny, docs/performance.md)."""
    n_faces = len(draw.faces)
    if not len(source) or not draw.packed_textures[3].any():
        return draw.face_material, draw.uvs
    material = np.concatenate([draw.face_material, draw.face_material[source]])
    pieces = faces_and_pieces[n_faces:] - n_vertices
    vertex_face = np.empty(len(corner_bary), np.int64)
    vertex_face[pieces.ravel()] = np.repeat(source, 3)
    corner_uv = draw.uvs[draw.faces[vertex_face]]  # (K, 3, 2)
    uv = np.concatenate([draw.uvs, np.einsum("kc,kcd->kd", corner_bary, corner_uv)])
    return material, uv


def rasterize(window, fixed, triangles, skip, n_faces, source, width, height, cull_backfaces,
              tri_material, materials, uv, textures, samples=1, rows=None, depth=None):
    """Coverage and depth test of every triangle at ``samples`` points per pixel (SPEC §1,
    multisampling) → Fragments, the pieces of clipped faces reported as their source face;
    ``textures`` = (texels, table, n_levels, has_alpha). rows = (first, end): only image
    rows [first, end) of the width x height frame (a band: the same fragments as those
    rows of the whole frame, which the window coordinates already are), None: all.
    depth: None, or float32 (height, width) to draw the depth into alone (one sample, the
    whole frame: a shadow map; the Fragments' face and coverage are then None)."""
    first, end = (0, height) if rows is None else rows
    bottom, top = height - end, height - first  # the band in pixel rows, y up
    offsets = sample_tuple(samples)
    n = len(triangles)
    order, box = frame_buffers.empty(n, np.int8), frame_buffers.empty((n, 4), np.int32)
    drawn, n_drawn = frame_buffers.empty(n, np.int32), np.empty(RANGES, np.int64)
    shift = tile_shift(samples)
    tiles_x = (width + (1 << shift) - 1) >> shift
    tiles_y = (end - first + TILE_HEIGHT - 1) // TILE_HEIGHT
    tile_count = np.zeros((RANGES, tiles_x * tiles_y), np.int64)
    reach = max(abs(c) for point in offsets for c in point)
    setup_triangles(fixed, triangles, skip, width, height, cull_backfaces, order, box, drawn,
                    n_drawn, tiles_x, tile_count, reach, bottom, top, shift)
    start, items = bin_triangles(drawn, n_drawn, tile_count, box, tiles_x, bottom, top, shift)
    rows = end - first
    face = coverage = None
    if depth is None:
        face = frame_buffers.empty((rows, width), np.int32)
        depth = frame_buffers.empty((rows, width), np.float32)
        coverage = frame_buffers.empty((rows, width), np.int32)
    multisample = None
    if samples > 1:
        multisample = (frame_buffers.empty((rows, width * samples), np.int32),
                       frame_buffers.empty((rows, width), np.bool_))
    texels, table, n_levels, has_alpha = textures
    cutouts = texels if has_alpha.any() else None  # None: the alpha test is compiled out
    threads = thread_count(len(start) - 1)
    run_parts(rasterize_tiles, threads, threads, triangles, fixed, window, order, box, start,
              items, tiles_x, shift, width, bottom, top, n_faces, source, face, depth, coverage,
              multisample, tri_material, materials, uv, cutouts, table, n_levels, has_alpha,
              offsets)
    return Fragments(face, depth, coverage, samples, order, multisample)


def shade(mode, fragments, draw, clip, camera, specular_model, textures, background, terms=None,
          shadows=None, band=None):
    """Colour every fragment in ``mode`` (shade.py) → float32 (H, W, 3); the wireframe mode
    leaves the background alone, for its edges. terms: None, or float32 (H, W, term_rows)
    that lx.explain has the same kernel fill with each term of eq. (26). shadows: None, or
    the shadow maps (shadows.shadow_maps). band = (first, height): the fragments are image
    rows first ... of a frame ``height`` rows tall (None: the whole frame)."""
    if mode == WIREFRAME:
        color = frame_buffers.empty(fragments.coverage.shape + (3,), np.float32)
        color[...] = np.clip(background, 0.0, 1.0)
        return color
    slot_of = np.zeros(1, np.int32)
    if mode == GOURAUD:  # per-vertex scratch: where a block put the vertex's colours
        slot_of = frame_buffers.empty(len(draw.positions), np.int32)
        slot_of.fill(-1)
    texels, table, n_levels, _ = textures
    texels = texels if len(draw.textures) else None  # None: texturing is compiled out
    color = frame_buffers.empty(fragments.coverage.shape + (3,), np.float32)
    mesh = (draw.faces, draw.vertices, clip, draw.face_material)
    lighting = (draw.materials, draw.lights, draw.ambient, camera, specular_model, shadows)
    blocks = interleaved((len(color) + BLOCK_ROWS - 1) // BLOCK_ROWS)
    first, height = (0, len(color)) if band is None else band
    multisample = fragments.multisample  # + the sample points: their count a constant
    if multisample is not None:
        multisample = multisample + (sample_tuple(fragments.samples),)
    run_parts(SHADERS[mode], len(blocks), blocks, color, fragments.face, multisample,
              mesh, lighting, slot_of, texels, table, n_levels, background,
              NO_TERMS if terms is None else terms, (first, height))
    return color


def window_stage(draw, view_projection, width, height):
    """vertex → clip → viewport for one DrawList through view_projection → (clip
    coordinates (V, 4), and what rasterize takes of the raster triangles: window (N, 4)
    and snapped (N, 2) coordinates, triangles (T, 3) with the clipped pieces, skip (T,),
    source (C,), material (T,) and uv (N, 2))."""
    clip, codes, window, fixed = vertex_stage(draw.positions, view_projection, width, height)
    new_vertices, triangles, skip, corner_bary, source = clip_stage(clip, codes, draw.faces,
                                                                    width, height)
    if len(new_vertices):
        new_window, new_fixed = viewport_stage(new_vertices, width, height)
        window, fixed = np.concatenate([window, new_window]), np.concatenate([fixed, new_fixed])
    tri_material, uv = raster_attributes(draw, triangles, len(clip), corner_bary, source)
    # Unclipped, these are the DrawList's read-only arrays, clipped fresh ones: read-only
    # either way, so the raster kernels compile once (_numba/signatures.py).
    triangles, tri_material, uv = read_only(triangles, tri_material, uv)
    return clip, (window, fixed, triangles, skip, source, tri_material, uv)


def _rasterize_staged(draw, staged, width, height, cull_backfaces, samples=1, rows=None,
                      depth=None):
    window, fixed, triangles, skip, source, tri_material, uv = staged
    return rasterize(window, fixed, triangles, skip, len(draw.faces), source, width, height,
                     cull_backfaces, tri_material, draw.materials, uv, draw.packed_textures,
                     samples, rows, depth)


def depth_only(draw, view_projection, depth):
    """vertex → clip → viewport → rasterize for one DrawList through view_projection, both
    faces drawn (no culling), into depth float32 (H, W) alone: each pixel's nearest window
    z, 1.0 where nothing is drawn, as the image's own depth buffer would hold it (a shadow
    map, shadows.py)."""
    height, width = depth.shape
    _, staged = window_stage(draw, view_projection, width, height)
    _rasterize_staged(draw, staged, width, height, False, depth=depth)


def raster_bands(draw, camera, width, height, mode, specular_model, cull_backfaces, background,
                 bands, samples=1, edges=None, terms=None, shadows=None):
    """The whole pipeline for one DrawList, ``samples`` per pixel, band by band: yields
    (color, Fragments) of image rows [first, end) for each (first, end) of ``bands``, each
    bit for bit those rows of the whole frame (the vertices, clipping and shadow maps are
    the frame's, computed once; each band rasterizes and shades only its rows, with the
    frame's pixel coordinates). edges, an RGB colour or None: each drawn triangle's edges
    over the image in it (edges.py); terms as for shade (one band: the whole frame);
    shadows, None or (map size, filter code): shadow maps (shadows.py)."""
    view_projection = camera.projection_matrix(width / height) @ camera.view_matrix()
    clip, staged = window_stage(draw, view_projection, width, height)
    if shadows is not None and len(draw.lights):
        shadows = shadow_maps(draw, *shadows, lambda vp, depth: depth_only(draw, vp, depth))
    else:
        shadows = None
    for first, end in bands:
        fragments = _rasterize_staged(draw, staged, width, height, cull_backfaces, samples,
                                      (first, end))
        color = shade(mode, fragments, draw, clip, camera.pack(), specular_model,
                      draw.packed_textures, background, terms, shadows, (first, height))
        if edges is not None or mode == WIREFRAME:
            run_parts(draw_edges, len(staged[2]), color, fragments.depth, staged[0], staged[2],
                      fragments.order, tuple(np.float32(c) for c in edges), height - first)
        yield color, fragments
        del color, fragments  # the pool reuses a band's buffers once its consumer drops them


def render_raster(draw, camera, width, height, mode, specular_model, cull_backfaces, background,
                  samples=1, edges=None, terms=None, shadows=None, rows=None):
    """The whole pipeline for one DrawList, ``samples`` per pixel → (color, Fragments) of
    the frame, or of its image rows rows = (first, end) (raster_bands)."""
    return next(raster_bands(draw, camera, width, height, mode, specular_model,
                             cull_backfaces, background, [rows or (0, height)], samples, edges,
                             terms, shadows))
