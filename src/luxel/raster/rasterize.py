"""The rasterizer: triangles in window space → a fragment buffer (SPEC §1).

Three named steps, each a Numba kernel (the first two in binning.py):

1. ``setup_triangles`` — per triangle: the signed area of its snapped window vertices
   (zero: skip; negative: back-facing, culled or turned counter-clockwise) and its
   pixel bounding box, scissored to the viewport; and the list of triangles that draw.
2. ``bin_triangles`` — each drawn triangle is listed, in submission order, in every
   TILE_WIDTH x TILE_HEIGHT screen tile its box touches.
3. ``rasterize_tiles`` — tiles in parallel; each clears its pixels and draws its
   triangles in order: exact integer edge tests at pixel centres with the left/bottom
   fill rule, the z-buffer test (GL_LESS), and, for the fragment that wins, the scene
   face it belongs to. Multisampled, a tile draws into buffers of its own, one face and
   depth per sample, and at its end writes out each sample's face and each pixel's
   nearest sample: the per-sample depths never leave the core's cache.

Coverage uses window x, y snapped to 1/256 pixel (8 sub-pixel bits, as Mesa's
llvmpipe); depth and barycentrics are interpolated from the unsnapped values.
Window y points up: pixel row j (from the bottom) is image row H − 1 − j.

Depth z_w is affine in the window, so it is interpolated with the screen-space
barycentrics λi directly (as one plane per triangle). The perspective-correct
barycentrics that shading needs are not stored: interpolate.py recomputes them from the
face and the pixel (``perspective_barycentrics``), so the fragment buffer stays small.
"""

import numpy as np
from numba import njit

from .._numba.prefetch import AHEAD, prefetch, prefetch_corners
from .._numba.schedule import tile_owner
from ..shading.illumination import MAT_FILTER, MAT_TEXTURE, MAT_WRAP_S, MAT_WRAP_T, material_uv
from ..shading.textures import sample

SUBPIXEL_BITS = 8
SUBPIXEL = 1 << SUBPIXEL_BITS

# Tiles are wide bands: up to TILE_WIDTH pixels of TILE_HEIGHT rows. A tile's buffers
# (face, depth, coverage: 12 bytes a pixel, 368 KB at 1920 wide) stay in the core's cache
# from its clear to its last triangle, and its rows are whole runs of memory, which the CPU
# streams; 64x64 tiles touched 64 short pieces of rows each, every piece a wait on memory
# (clearing them tile by tile was several times slower than row by row, so they needed a
# pass of their own; docs/performance.md).
# Multisampled, a tile is TILE_WIDTH samples wide (TILE_WIDTH / N pixels), so that its
# buffers take the same bytes: 1920 pixels x 4 samples x 16 rows of faces and depths
# (1 MB) overflowed the 512 KB cache, and the multisampled frame waited on memory.
TILE_SHIFT = 11
TILE_WIDTH = 1 << TILE_SHIFT
TILE_HEIGHT = 16

SKIP = 0
AS_IS = 1
SWAPPED = 2  # back face drawn with culling off: vertices 1 and 2 swapped to run counter-clockwise



# Multisampling (SPEC §1): GL's standard sample positions, which are D3D's standard tables
# (offsets from the pixel centre in 1/16 pixel) read with window y up, as Mesa places them:
# its 4x samples sit at (0.375, 0.125), (0.875, 0.375), (0.125, 0.625), (0.625, 0.875)
# from the pixel's bottom-left corner. One sample is the pixel centre.
STANDARD_SAMPLES = {
    1: ((0, 0),),
    2: ((4, 4), (-4, -4)),
    4: ((-2, -6), (6, -2), (-6, 2), (2, 6)),
    8: ((1, -3), (-1, 3), (5, 1), (-3, -5), (-5, 5), (-7, -1), (3, 7), (7, -7)),
    16: ((1, 1), (-1, -3), (-3, 2), (4, -1), (-5, -2), (2, 5), (5, 3), (3, -5),
         (-2, 6), (0, -7), (-4, -6), (-6, 4), (-8, 0), (7, -4), (6, 7), (-7, -8)),
}
SAMPLE_COUNTS = tuple(STANDARD_SAMPLES)


def sample_offsets(samples):
    """int64 (N, 2): sample k's (x, y) offset from the pixel centre in 1/SUBPIXEL pixel,
    window y up (exact: the tables are in 1/16 pixel)."""
    return np.array(STANDARD_SAMPLES[samples], np.int64) * (SUBPIXEL // 16)


def sample_tuple(samples):
    """sample_offsets as a tuple of N (x, y) pairs, what rasterize_tiles takes: its length
    is part of the kernel's type, so each sample count compiles a kernel of its own whose
    per-sample loops have a constant trip count and unroll (docs/performance.md)."""
    return tuple((int(x), int(y)) for x, y in sample_offsets(samples))


def tile_shift(samples):
    """log2 of the tile width in pixels for ``samples`` per pixel: TILE_WIDTH samples."""
    return TILE_SHIFT - (samples.bit_length() - 1)


def sample_positions(samples):
    """float64 (N, 2): the sample points from the pixel's bottom-left corner, in pixels
    (window y up): 0.5 + offset."""
    return 0.5 + sample_offsets(samples) / SUBPIXEL


@njit(cache=True, inline="always")
def _edge_bias(dx, dy):
    """0 when a centre exactly on this edge is inside (a left or bottom edge, y up), else −1.

    For a counter-clockwise triangle, left edges run downwards and bottom edges run
    in +x; adding the bias to the integer edge value turns E >= 0 into the fill rule.
    """
    if dy < 0 or (dy == 0 and dx > 0):
        return 0
    return -1


@njit(cache=True, inline="always")  # per fragment: a call passed 5 arrays and 14 numbers
def _cut_out(cutout, i0, i1, i2, l0, l1, l2, q0, q1, q2, a0, a1, b0, b1):
    """The alpha test (SPEC §5): True when the texel under this fragment has alpha < 0.5.

    cutout = (material row, uv (N, 2), texels, table, n_levels). (u, v) is interpolated
    perspective-correctly, u = Σ li qi ui / Σ li qi with qi = 1/wi; its screen
    derivatives (for trilinear) follow from the constant ∂li/∂x = ai, ∂li/∂y = bi.
    """
    material, uv, texels, table, n_levels = cutout
    u0, v0 = material_uv(material, uv[i0, 0], uv[i0, 1])
    u1, v1 = material_uv(material, uv[i1, 0], uv[i1, 1])
    u2, v2 = material_uv(material, uv[i2, 0], uv[i2, 1])
    S = l0 * q0 + l1 * q1 + l2 * q2
    u = (l0 * q0 * u0 + l1 * q1 * u1 + l2 * q2 * u2) / S
    v = (l0 * q0 * v0 + l1 * q1 * v1 + l2 * q2 * v2) / S
    a2, b2 = -a0 - a1, -b0 - b1
    Sx = a0 * q0 + a1 * q1 + a2 * q2
    Sy = b0 * q0 + b1 * q1 + b2 * q2
    dudx = (a0 * q0 * u0 + a1 * q1 * u1 + a2 * q2 * u2 - u * Sx) / S
    dvdx = (a0 * q0 * v0 + a1 * q1 * v1 + a2 * q2 * v2 - v * Sx) / S
    dudy = (b0 * q0 * u0 + b1 * q1 * u1 + b2 * q2 * u2 - u * Sy) / S
    dvdy = (b0 * q0 * v0 + b1 * q1 * v1 + b2 * q2 * v2 - v * Sy) / S
    texel = sample(texels, table, n_levels, int(material[MAT_TEXTURE]), int(material[MAT_FILTER]),
                   int(material[MAT_WRAP_S]), int(material[MAT_WRAP_T]), u, v,
                   dudx, dvdx, dudy, dvdy)
    return texel[3] < 0.5


@njit(cache=True, inline="always")  # called per triangle: no call overhead
def _rasterize_triangle(tri, flip, face, fixed, window, bx0, by0, bx1, by1, top, left,
                        face_id, depth, coverage, material, uv, texels, table, n_levels,
                        alpha_test, offsets, at_sample, full):
    """Draw one triangle (corners ``tri``, of scene face ``face``) into the pixels
    [bx0, bx1] x [by0, by1] (y up); with ``alpha_test``, fragments whose texel alpha is
    below 0.5 are discarded. The buffers' row 0 is window row ``top`` and their column 0
    window column ``left`` (the image's buffers: top = the band's top pixel row, H − 1 for
    the whole frame, left = 0; a tile's own: its top row and first column).

    offsets: the N sample points' offsets from the pixel centre (1/SUBPIXEL pixel,
    sample_tuple), N a constant of the compiled kernel; face_id and depth hold N columns a
    pixel, sample k of pixel i at column i·N + k. Coverage and depth are tested per sample, on the same snapped edges
    with the same fill rule; the alpha test, like GL's fragment shader, once per pixel at
    its centre; coverage[row, i] counts the triangles that cover any sample. Scratch:
    at_sample int64 (3, N), each edge's value at each sample relative to the centre;
    full int64 (3,), the least edge values at the centre for which every sample is inside."""
    i0 = tri[0]
    i1 = tri[2] if flip else tri[1]
    i2 = tri[1] if flip else tri[2]
    X0, Y0 = np.int64(fixed[i0, 0]), np.int64(fixed[i0, 1])
    X1, Y1 = np.int64(fixed[i1, 0]), np.int64(fixed[i1, 1])
    X2, Y2 = np.int64(fixed[i2, 0]), np.int64(fixed[i2, 1])
    # Integer edge functions E_k(p) for the edge opposite vertex k, positive inside.
    # E(p) = (bx − ax)(py − ay) − (by − ay)(px − ax) for the edge a → b.
    px = np.int64(bx0) * SUBPIXEL + SUBPIXEL // 2
    py = np.int64(by0) * SUBPIXEL + SUBPIXEL // 2
    e0_row = (X2 - X1) * (py - Y1) - (Y2 - Y1) * (px - X1) + _edge_bias(X2 - X1, Y2 - Y1)
    e1_row = (X0 - X2) * (py - Y2) - (Y0 - Y2) * (px - X2) + _edge_bias(X0 - X2, Y0 - Y2)
    e2_row = (X1 - X0) * (py - Y0) - (Y1 - Y0) * (px - X0) + _edge_bias(X1 - X0, Y1 - Y0)
    e0_dx, e0_dy = -(Y2 - Y1) * SUBPIXEL, (X2 - X1) * SUBPIXEL
    e1_dx, e1_dy = -(Y0 - Y2) * SUBPIXEL, (X0 - X2) * SUBPIXEL
    e2_dx, e2_dy = -(Y1 - Y0) * SUBPIXEL, (X1 - X0) * SUBPIXEL

    # Screen-space barycentrics from the unsnapped window positions (plane equations
    # l_k = a_k x + b_k y + c_k); fall back to the snapped ones for slivers whose
    # unsnapped area has collapsed or flipped.
    x0, y0 = window[i0, 0], window[i0, 1]
    x1, y1 = window[i1, 0], window[i1, 1]
    x2, y2 = window[i2, 0], window[i2, 1]
    area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0)
    snapped_area = float((X1 - X0) * (Y2 - Y0) - (Y1 - Y0) * (X2 - X0)) / (SUBPIXEL * SUBPIXEL)
    if not area > 1e-3 * snapped_area:
        x0, y0 = X0 / SUBPIXEL, Y0 / SUBPIXEL
        x1, y1 = X1 / SUBPIXEL, Y1 / SUBPIXEL
        x2, y2 = X2 / SUBPIXEL, Y2 / SUBPIXEL
        area = snapped_area
    inv = 1.0 / area
    a0, b0 = -(y2 - y1) * inv, (x2 - x1) * inv
    a1, b1 = -(y0 - y2) * inv, (x0 - x2) * inv
    c0 = ((x2 - x1) * (-y1) - (y2 - y1) * (-x1)) * inv
    c1 = ((x0 - x2) * (-y2) - (y0 - y2) * (-x2)) * inv
    z0, z1, z2 = window[i0, 2], window[i1, 2], window[i2, 2]
    # Window z is affine in x, y: z = z2 + l0 (z0 − z2) + l1 (z1 − z2), as one plane.
    zx = a0 * (z0 - z2) + a1 * (z1 - z2)
    zy = b0 * (z0 - z2) + b1 * (z1 - z2)
    zc = z2 + c0 * (z0 - z2) + c1 * (z1 - z2)
    q0, q1, q2 = window[i0, 3], window[i1, 3], window[i2, 3]  # 1/w

    n_samples = len(offsets)  # a constant of the compiled kernel
    every = (1 << n_samples) - 1
    if n_samples > 1:
        full[0], full[1], full[2] = 0, 0, 0
        for k in range(n_samples):  # E at a sample = E at the centre + these (E is affine)
            ox, oy = offsets[k]
            at_sample[0, k] = -(Y2 - Y1) * ox + (X2 - X1) * oy
            at_sample[1, k] = -(Y0 - Y2) * ox + (X0 - X2) * oy
            at_sample[2, k] = -(Y1 - Y0) * ox + (X1 - X0) * oy
            for e in range(3):
                full[e] = max(full[e], -at_sample[e, k])
    f0, f1, f2 = full[0], full[1], full[2]

    for j in range(by0, by1 + 1):
        e0, e1, e2 = e0_row, e1_row, e2_row
        row = top - j
        yc = j + 0.5
        z_row = zy * yc + zc
        for i in range(bx0, bx1 + 1):
            if n_samples == 1:  # all three non-negative: covered
                covered = 1 if (e0 | e1 | e2) >= 0 else 0
            elif e0 >= f0 and e1 >= f1 and e2 >= f2:  # every sample inside (exact, integer)
                covered = every
            else:
                covered = 0
                for k in range(n_samples):
                    if ((e0 + at_sample[0, k]) | (e1 + at_sample[1, k])
                            | (e2 + at_sample[2, k])) >= 0:
                        covered |= 1 << k
            if covered != 0:
                xc = i + 0.5
                # texels is None when no texture of the frame has alpha: then the alpha
                # test is not even compiled.
                if texels is not None:
                    if alpha_test:
                        l0 = a0 * xc + b0 * yc + c0
                        l1 = a1 * xc + b1 * yc + c1
                        if _cut_out((material, uv, texels, table, n_levels), i0, i1, i2,
                                    l0, l1, 1.0 - l0 - l1, q0, q1, q2, a0, a1, b0, b1):
                            e0 += e0_dx
                            e1 += e1_dx
                            e2 += e2_dx
                            continue
                column = i - left
                if coverage is not None:  # (None: a depth-only draw, pruned as Numba compiles)
                    coverage[row, column] += 1
                if n_samples == 1:
                    z = np.float32(zx * xc + z_row)
                    if z < depth[row, column]:
                        depth[row, column] = z
                        if face_id is not None:
                            face_id[row, column] = face
                else:
                    first = column * n_samples
                    for k in range(n_samples):
                        if covered >> k & 1:
                            z = np.float32(zx * (xc + offsets[k][0] / SUBPIXEL)
                                           + zy * (yc + offsets[k][1] / SUBPIXEL) + zc)
                            if z < depth[row, first + k]:
                                depth[row, first + k] = z
                                if face_id is not None:
                                    face_id[row, first + k] = face
            e0 += e0_dx
            e1 += e1_dx
            e2 += e2_dx
        e0_row += e0_dy
        e1_row += e1_dy
        e2_row += e2_dy


@njit(cache=True, nogil=True)
def rasterize_tiles(first, end, threads, tris, fixed, window, order, box, start, items, tiles_x,
                    shift, width, bottom, top, n_faces, source, face_id, depth, coverage,
                    multisample, tri_material, materials, uv, texels, table, n_levels,
                    texture_alpha, offsets):
    """Tiles in parallel (each owns its pixels, so no two threads write one pixel), dealt
    to the ``threads`` threads like cards, diagonally (schedule.tile_owner);
    a call draws the tiles of threads first ... end − 1 (run_parts runs one per thread);
    each first clears its pixels (face −1, depth 1.0 the far plane, coverage 0), which then
    stay in cache for its triangles. Tiles are 1 << shift pixels wide (tile_shift).

    face_id int32 (H, W) (the scene face seen: triangle t < n_faces is face t, a clipped
    piece t is face source[t − n_faces]), depth float32 (H, W) and coverage int32 (H, W)
    (how many triangles covered the pixel, before the depth test) are written in place;
    face_id and coverage None (one sample): depth alone (a shadow map), with no face or
    coverage buffer to clear and write.
    A triangle whose material (tri_material (T,) into materials) has a texture with alpha
    (texture_alpha (n_textures,) bool) is alpha-tested, with the per-vertex uv (N, 2) and
    the packed textures. offsets: the N sample points (sample_tuple), N a constant of the
    compiled kernel (one kernel per sample count).

    multisample: None for one sample (pruned as Numba compiles), else (sample_face int32
    (H, W·N), mixed bool (H, W)) for N > 1: each thread draws its tiles into buffers of
    its own, a face and a depth per sample (_rasterize_triangle), over the box its
    triangles cover, and then writes per pixel the nearest sample's face and depth (the
    first such sample on a tie; −1 and 1.0 where none is covered), and whether its
    samples saw different faces (mixed); only there are its samples' faces written
    (sample k of pixel i at column i·N + k of sample_face).

    The image's buffers hold the band of pixel rows [bottom, top) (y up; the whole frame:
    0 and its height), tiles counted from its bottom (setup_triangles).
    """
    n_samples = len(offsets)
    tile_w = 1 << shift
    n_tiles = start.shape[0] - 1
    for thread in range(first, end):   # (run_parts: threads first ... end − 1 of threads)
        at_sample = np.empty((3, n_samples), np.int64)
        full = np.zeros(3, np.int64)
        if multisample is not None:  # this thread's tile buffers, reused tile after tile
            own_face = np.empty(TILE_HEIGHT * tile_w * n_samples, np.int32)
            own_depth = np.empty(TILE_HEIGHT * tile_w * n_samples, np.float32)
            own_coverage = np.empty(TILE_HEIGHT * tile_w, np.int32)
        for k in range(n_tiles):
            if tile_owner(k, tiles_x, threads) != thread:
                continue
            tx0 = (k % tiles_x) * tile_w
            ty0 = bottom + (k // tiles_x) * TILE_HEIGHT
            tx1 = min(tx0 + tile_w, width) - 1
            ty1 = min(ty0 + TILE_HEIGHT, top) - 1
            if multisample is None:  # the image's own buffers, cleared here
                tile_face, tile_depth, tile_coverage = face_id, depth, coverage
                row0, left = top - 1, 0
                for row in range(top - 1 - ty1, top - ty0):
                    # Row views: indexed in 2D, LLVM vectorised these loops as scatters
                    # (AVX-512 vpscatterqd), a third of the kernel's time on the bunny at
                    # 1920x1080.
                    depth[row][tx0:tx1 + 1] = 1.0
                    if face_id is not None:  # (None: depth only)
                        face_id[row][tx0:tx1 + 1] = -1
                        coverage[row][tx0:tx1 + 1] = 0
            else:  # the thread's own, over the box the tile's triangles cover
                bx0, by0, bx1, by1 = tx1 + 1, ty1 + 1, tx0 - 1, ty0 - 1
                for m in range(start[k], start[k + 1]):
                    t = items[m]
                    bx0, by0 = min(bx0, max(box[t, 0], tx0)), min(by0, max(box[t, 1], ty0))
                    bx1, by1 = max(bx1, min(box[t, 2], tx1)), max(by1, min(box[t, 3], ty1))
                rows, columns = max(by1 - by0 + 1, 0), max(bx1 - bx0 + 1, 0)
                size = rows * columns * n_samples
                own_face[:size] = -1
                own_depth[:size] = 1.0
                own_coverage[:rows * columns] = 0
                tile_face = own_face[:size].reshape((rows, columns * n_samples))
                tile_depth = own_depth[:size].reshape((rows, columns * n_samples))
                tile_coverage = own_coverage[:rows * columns].reshape((rows, columns))
                row0, left = by1, bx0
            for m in range(start[k], start[k + 1]):
                # Two steps ahead: the triangle's own rows (its corners, box, order), which
                # the corner prefetch one step ahead reads.
                if m + 2 * AHEAD < start[k + 1]:
                    t_far = items[m + 2 * AHEAD]
                    prefetch(tris, t_far)
                    prefetch(box, t_far)
                    prefetch(order, t_far)
                if m + AHEAD < start[k + 1]:
                    prefetch_corners(fixed, tris, items[m + AHEAD])
                    prefetch_corners(window, tris, items[m + AHEAD])
                t = items[m]
                if texels is not None:  # a frame with alpha-tested textures (else compiled out)
                    material = materials[tri_material[t]]
                    tex = int(material[MAT_TEXTURE])
                    alpha_test = tex >= 0 and texture_alpha[tex]
                else:
                    material, alpha_test = materials[0], False
                face = t if t < n_faces else source[t - n_faces]
                _rasterize_triangle(tris[t], order[t] == SWAPPED, face, fixed, window,
                                    max(box[t, 0], tx0), max(box[t, 1], ty0),
                                    min(box[t, 2], tx1), min(box[t, 3], ty1), row0, left,
                                    tile_face, tile_depth, tile_coverage, material, uv, texels,
                                    table, n_levels, alpha_test, offsets, at_sample, full)
            if multisample is not None:
                _write_tile(tile_face, tile_depth, tile_coverage, tx0, ty0, tx1, ty1, bx0, by1,
                            top, face_id, depth, coverage, multisample, n_samples)


@njit(cache=True, inline="always")
def _write_tile(tile_face, tile_depth, tile_coverage, tx0, ty0, tx1, ty1, bx0, by1, top,
                face_id, depth, coverage, multisample, n_samples):
    """A multisampled tile [tx0, tx1] x [ty0, ty1] (window pixels, y up) into the image's
    buffers (whose row 0 is window row top − 1), from its own (row 0 = window row by1, column 0 = window column bx0; nothing
    drawn outside them): per pixel its coverage, its nearest sample's face and depth (the
    first such sample on a tie), whether its samples saw different faces (mixed), and
    there its samples' faces. n_samples: N, a constant of the compiled kernel."""
    sample_face, mixed = multisample
    rows, columns = tile_coverage.shape
    for j in range(ty0, ty1 + 1):
        row = top - 1 - j
        out_face, out_depth, out_coverage = face_id[row], depth[row], coverage[row]
        out_mixed, out_samples = mixed[row], sample_face[row]
        out_face[tx0:tx1 + 1] = -1
        out_depth[tx0:tx1 + 1] = 1.0
        out_coverage[tx0:tx1 + 1] = 0
        out_mixed[tx0:tx1 + 1] = False
        r = by1 - j
        if not 0 <= r < rows:
            continue
        faces, depths = tile_face[r], tile_depth[r]
        out_coverage[bx0:bx0 + columns] = tile_coverage[r]
        for c in range(columns):
            first = c * n_samples
            best, f, several = first, faces[first], False
            for k in range(first + 1, first + n_samples):
                several = several or faces[k] != f
                if depths[k] < depths[best]:
                    best = k
            out_face[bx0 + c], out_depth[bx0 + c] = faces[best], depths[best]
            if several:
                out_mixed[bx0 + c] = True
                out_samples[(bx0 + c) * n_samples:(bx0 + c + 1) * n_samples] = \
                    faces[first:first + n_samples]
