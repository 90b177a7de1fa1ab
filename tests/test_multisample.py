"""Multisampling in the rasterizer (SPEC §1 "Multisampling"): per-sample coverage at GL's
standard positions, per-sample depth, shading once per pixel at its centre, the resolve.

Checked against a hand count of the sample points inside each triangle (the positions
written out below from SPEC §1 and the D3D/GL tables, not read from luxel), against the
single-sampled pipeline, and against Mesa's own 4x MSAA (llvmpipe through moderngl and EGL,
a multisampled framebuffer resolved by glBlitFramebuffer).
"""


import numpy as np
import pytest

import luxel as lx
from helpers.data import DATA
from luxel import transforms as T


# Offsets from the pixel's bottom-left corner, window y up, in 1/16 pixel: the D3D standard
# tables (x, y) read as 8 + x, 8 + y; SPEC §1 gives 4x as measured in Mesa.
TABLES = {
    2: [(4, 4), (-4, -4)],
    4: [(-2, -6), (6, -2), (-6, 2), (2, 6)],
    8: [(1, -3), (-1, 3), (5, 1), (-3, -5), (-5, 5), (-7, -1), (3, 7), (7, -7)],
    16: [(1, 1), (-1, -3), (-3, 2), (4, -1), (-5, -2), (2, 5), (5, 3), (3, -5), (-2, 6),
         (0, -7), (-4, -6), (-6, 4), (-8, 0), (7, -4), (6, 7), (-7, -8)],
}


def test_mesa_4x_positions_are_the_table():
    points = [((8 + x) / 16, (8 + y) / 16) for x, y in TABLES[4]]
    assert points == [(0.375, 0.125), (0.875, 0.375), (0.125, 0.625), (0.625, 0.875)]


def _screen_triangles(corners, width, height, material):
    """A scene whose triangles land at the given window (x, y) corners (y up), through an
    orthographic camera that maps world x, y one to one onto window pixels."""
    scene = lx.Scene(ambient=(0, 0, 0), background=(0, 0, 0))
    n = len(corners)
    positions = np.zeros((3 * n, 3))
    positions[:, :2] = np.asarray(corners, float).reshape(-1, 2)
    positions[:, 2] = np.repeat(-np.arange(n) * 0.01, 3)  # later triangles further away
    faces = np.arange(3 * n).reshape(n, 3)
    scene.add(lx.Mesh(positions, faces), material)
    camera = lx.OrthographicCamera(eye=(width / 2, height / 2, 5), target=(width / 2, height / 2, 0),
                                   height=height, near=1, far=10)
    return scene, camera


def _edges(p, a, b, c):
    def edge(u, v, q):
        return (v[0] - u[0]) * (q[1] - u[1]) - (v[1] - u[1]) * (q[0] - u[0])
    return edge(b, c, p), edge(c, a, p), edge(a, b, p)


@pytest.mark.parametrize("samples", [2, 4, 8, 16])
def test_each_pixel_is_the_share_of_its_samples_inside(samples):
    """A white emissive triangle on black: each pixel is (samples inside) / N, counted by
    hand at the table's points (in exact integers: corners on the 1/256 grid, where luxel
    snaps them too). Pixels with a sample exactly on an edge (the fill rule's business,
    tested in test_render) are left out."""
    rng = np.random.default_rng(samples)
    W, H = 24, 20
    white = lx.Material(ambient=0, diffuse=0, emission=1)
    for _ in range(4):
        corners = np.round(rng.uniform((-4, -4), (W + 4, H + 4), (1, 3, 2)) * 256)  # 1/256 px
        a, b, c = corners[0]
        area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        if abs(area) < 4 * 256 * 256:
            continue
        if area < 0:
            corners = corners[:, ::-1]
            a, b, c = corners[0]
        scene, camera = _screen_triangles(corners / 256, W, H, white)
        frame = lx.render(scene, camera, W, H, samples=samples)
        expected = np.zeros((H, W))
        exact = np.ones((H, W), bool)
        for j in range(H):
            for i in range(W):
                hits = 0
                for x, y in TABLES[samples]:
                    e = _edges((256 * i + 16 * (8 + x), 256 * j + 16 * (8 + y)), a, b, c)
                    hits += all(v > 0 for v in e)
                    exact[H - 1 - j, i] &= all(v != 0 for v in e)
                expected[H - 1 - j, i] = hits / samples
        assert exact.mean() > 0.9
        np.testing.assert_allclose(frame.color[..., 0][exact], expected[exact], atol=1e-6)
        assert np.array_equal((frame.coverage > 0)[exact], (expected > 0)[exact])


def test_shared_edge_is_watertight_per_sample():
    """Two triangles sharing an edge through sample points: every sample of the square they
    form is covered exactly once (the fill rule per sample), so every pixel is white."""
    W, H = 16, 16
    white = lx.Material(ambient=0, diffuse=0, emission=1)
    # The diagonal runs through sample points of many pixels (offsets are multiples of 1/16).
    square = [[(2, 2), (14, 2), (14, 14)], [(2, 2), (14, 14), (2, 14)]]
    scene, camera = _screen_triangles(square, W, H, white)
    for samples in (4, 16):
        frame = lx.render(scene, camera, W, H, samples=samples, cull_backfaces=False)
        assert np.allclose(frame.color[H - 14:H - 2, 2:14], 1.0, atol=1e-6)
        assert (frame.color[:H - 14] == 0).all() and (frame.color[H - 2:] == 0).all()


def _scene():
    scene = lx.Scene(ambient=(0.1, 0.1, 0.1), background=(0.2, 0.25, 0.3))
    scene.add(lx.primitives.sphere(radius=1, slices=20, stacks=10),
              lx.Material(diffuse=(0.8, 0.3, 0.2), specular=0.6, shininess=30))
    scene.add(lx.primitives.cube(size=0.9), lx.Material(diffuse=(0.2, 0.7, 0.3)),
              transform=T.translate(1.1, 0.2, -0.8) @ T.rotate_y(0.5))
    scene.add_light(lx.PointLight(position=(3, 4, 5), intensity=(8, 8, 8), d0=1))
    return scene, lx.Camera(eye=(0, 1, 4), target=(0, 0, 0), fovy=np.radians(45))


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_interior_pixels_equal_the_single_sampled_frame(shading):
    """Shading is once per pixel at its centre: where all samples see the face the centre
    sees, the multisampled pixel is the single-sampled one (to float32 rounding); depth and
    face_id are the nearest sample's."""
    scene, camera = _scene()
    one = lx.render(scene, camera, 64, 48, shading=shading)
    four = lx.render(scene, camera, 64, 48, shading=shading, samples=4)
    same = (one.face_id == four.face_id) & (one.coverage == four.coverage)
    assert same.mean() > 0.8
    interior = same.copy()
    interior[1:-1, 1:-1] &= ((one.face_id[1:-1, 1:-1] == one.face_id[:-2, 1:-1])
                             & (one.face_id[1:-1, 1:-1] == one.face_id[2:, 1:-1])
                             & (one.face_id[1:-1, 1:-1] == one.face_id[1:-1, :-2])
                             & (one.face_id[1:-1, 1:-1] == one.face_id[1:-1, 2:]))
    np.testing.assert_allclose(four.color[interior], one.color[interior], atol=2e-7)
    assert ((four.face_id >= 0) == (four.depth < 1)).all()
    assert four.face_id.shape == four.depth.shape == four.coverage.shape == (48, 64)
    edge = ~same
    assert (four.color[edge] != one.color[edge]).any()  # the edges are smoothed


def test_bad_sample_counts():
    scene, camera = _scene()
    for bad in (0, 3, 9, 32, 2.0, True, "4"):
        with pytest.raises(lx.LuxelError, match="samples must be one of 1, 2, 4, 8, 16"):
            lx.render(scene, camera, 8, 8, samples=bad)
    with pytest.raises(lx.LuxelError, match="square number"):
        lx.render(scene, camera, 8, 8, renderer="raytrace", samples=2)


# ---------------------------------------------------------------- against Mesa's 4x MSAA

def _gl():
    pytest.importorskip("moderngl", reason="moderngl is not installed")
    from benchmarks.peers import llvmpipe
    ok, why = llvmpipe.available()
    if not ok:
        pytest.skip(f"no EGL llvmpipe context: {why}")
    return llvmpipe


def _mesa_cases():
    yield "sphere", lx.primitives.sphere(radius=1, slices=24, stacks=12)
    yield "cube", lx.primitives.cube(size=1.2)
    if (DATA / "bunny/bun_zipper.ply").exists():
        yield "bunny", lx.Mesh.load(DATA / "bunny/bun_zipper.ply")


@pytest.mark.parametrize("samples", [1, 4])
def test_matches_mesa_msaa(samples):
    """Phong with one point light (the benchmark's GLSL shader, luxel's eq. 26) in Mesa's
    llvmpipe with a 4-sample framebuffer resolved by glBlitFramebuffer, against luxel's
    samples=4 (and the single-sampled pair): at least 99.9 % of the pixels within 2/255
    in every channel, edges included."""
    llvmpipe = _gl()
    from benchmarks.raster import camera_for
    W, H = 200, 150
    for name, mesh in _mesa_cases():
        lo, hi = mesh.bounds
        scene = lx.Scene(ambient=(0.1, 0.1, 0.1), background=(0.2, 0.25, 0.3))
        material = lx.Material(diffuse=(0.8, 0.3, 0.2), specular=(1, 1, 1), shininess=40)
        rotation = T.rotate_y(0.6) @ T.rotate_x(0.4)
        scene.add(mesh, material, transform=rotation)
        scene.add_light(lx.PointLight(position=hi + (hi - lo), intensity=(6, 6, 6), d0=1.0))
        camera = camera_for(mesh)
        gl = llvmpipe.Phong(scene.flatten(), scene.lights[0], material, scene.ambient,
                            scene.background, samples=samples)
        try:
            theirs, _, _ = gl.frame(camera, W, H)
        finally:
            gl.release()
        ours = lx.render(scene, camera, W, H, samples=samples).to_uint8()
        close = (np.abs(ours.astype(int) - theirs).max(axis=-1) <= 2).mean()
        assert close >= 0.999, f"{name}: {100 * close:.3f} % of pixels within 2/255"
