"""Wireframe (``edges=True``, ``shading="wireframe"``, ``--edges``): each drawn triangle's
edges as 1-pixel lines, depth-tested against the surface with a small offset."""

import numpy as np
import pytest

import luxel as lx
from luxel import cli
from luxel import transforms as T
from test_cli_render import runner as cli_runner


def _segment_distance(p, a, b):
    ab, ap = b - a, p - a
    t = np.clip((ap @ ab) / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(ap - np.outer(t, ab), axis=1)


def _flat_scene(corners_list, W, H, colours):
    """Triangles at window (x, y) corners (y up), each at its own depth (the first nearest),
    through an orthographic camera that maps world x, y onto window pixels."""
    scene = lx.Scene(ambient=(1, 1, 1), background=(0, 0, 0))
    for k, (corners, colour) in enumerate(zip(corners_list, colours)):
        positions = np.zeros((3, 3))
        positions[:, :2] = corners
        positions[:, 2] = -k
        scene.add(lx.Mesh(positions, [[0, 1, 2]]), lx.Material(ambient=colour, diffuse=0))
    camera = lx.OrthographicCamera(eye=(W / 2, H / 2, 5), target=(W / 2, H / 2, 0), height=H,
                                   near=1, far=10)
    return scene, camera


def test_wireframe_lights_the_pixels_along_each_edge_and_nothing_else():
    W, H = 40, 30
    corners = np.array([(3.3, 2.6), (36.2, 9.1), (14.7, 27.4)])
    scene, camera = _flat_scene([corners], W, H, [(0.5, 0.5, 0.5)])
    frame = lx.render(scene, camera, W, H, shading="wireframe", edge_color=(1, 0, 0))
    lit = (frame.color == (1, 0, 0)).all(axis=-1)
    assert ((frame.color == 0).all(axis=-1) | lit).all()  # only background and edge colour
    rows, cols = np.nonzero(lit)
    centres = np.stack([cols + 0.5, H - rows - 0.5], axis=1)  # window coordinates, y up
    nearest = np.min([_segment_distance(centres, corners[i], corners[(i + 1) % 3])
                      for i in range(3)], axis=0)
    assert nearest.max() <= 0.5 * np.sqrt(2) + 1e-9  # every lit pixel is on an edge
    for i in range(3):  # and every pixel an edge passes through (sampled finely) is lit
        a, b = corners[i], corners[(i + 1) % 3]
        steps = int(np.ceil(np.abs(b - a).max()))
        for t in np.arange(steps + 1) / steps:
            x, y = a + t * (b - a)
            assert lit[H - 1 - int(y), int(x)]
    # one pixel wide: an x-major edge lights one pixel per column it spans
    assert lit.sum() <= sum(int(np.ceil(np.abs(corners[(i + 1) % 3] - corners[i]).max())) + 1
                            for i in range(3))


def test_edges_behind_a_surface_are_hidden():
    W, H = 32, 32
    near = np.array([(8.0, 8.0), (24.0, 8.0), (16.0, 24.0)])    # drawn nearer (first)
    far = np.array([(2.2, 2.3), (29.6, 3.1), (15.1, 30.4)])     # larger, behind it
    scene, camera = _flat_scene([near, far], W, H, [(0, 0, 1), (0, 1, 0)])
    plain = lx.render(scene, camera, W, H)
    edged = lx.render(scene, camera, W, H, edges=True, edge_color=(1, 0, 0))
    red = (edged.color == (1, 0, 0)).all(axis=-1)
    changed = (edged.color != plain.color).any(axis=-1)
    assert np.array_equal(red, changed)  # only edge pixels changed, all to the edge colour
    front = plain.face_id == 0
    rows, cols = np.nonzero(red & ~front)
    centres = np.stack([cols + 0.5, H - rows - 0.5], axis=1)
    to_far = np.min([_segment_distance(centres, far[i], far[(i + 1) % 3]) for i in range(3)], 0)
    to_near = np.min([_segment_distance(centres, near[i], near[(i + 1) % 3]) for i in range(3)],
                     0)
    assert (np.minimum(to_far, to_near) <= 0.72).all()
    # the far triangle's edges pass nowhere inside the near one, so no red pixel deep inside it
    inside = front.copy()
    for _ in range(2):
        inside[1:-1, 1:-1] &= inside[:-2, 1:-1] & inside[2:, 1:-1] & inside[1:-1, :-2] \
            & inside[1:-1, 2:]
    assert inside.sum() > 20 and not (red & inside).any()
    assert red.sum() > 60


def test_edges_with_multisampling_and_default_colour():
    scene = lx.Scene(background=(0.9, 0.9, 0.9))
    scene.add(lx.primitives.cube(), lx.Material(diffuse=(0.2, 0.5, 0.8)),
              transform=T.rotate_y(0.5) @ T.rotate_x(0.4))
    scene.add_light(lx.PointLight(position=(3, 4, 5)))
    camera = lx.Camera(eye=(0, 0, 4), target=(0, 0, 0))
    frame = lx.render(scene, camera, 48, 36, samples=4, shading="wireframe")
    black = (frame.color == 0).all(axis=-1)  # black edges on a light background
    assert black.sum() > 50
    assert ((frame.color == np.float32(0.9)).all(axis=-1) | black).all()


def test_bad_edge_input():
    scene = lx.Scene()
    scene.add(lx.primitives.cube(), lx.Material())
    camera = lx.Camera(eye=(0, 0, 4), target=(0, 0, 0))
    with pytest.raises(lx.LuxelError, match="rasterizer"):
        lx.render(scene, camera, 8, 8, renderer="raytrace", edges=True)
    with pytest.raises(lx.LuxelError, match="rasterizer"):
        lx.render(scene, camera, 8, 8, renderer="raytrace", shading="wireframe")
    with pytest.raises(lx.LuxelError, match="edge_color"):
        lx.render(scene, camera, 8, 8, edges=True, edge_color=(-1, 0, 0))


def test_cli_edges_wireframe_and_samples(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("camera: {eye: [0, 0, 4], target: [0, 0, 0]}\n"
                    "lights: [{type: point, position: [3, 4, 5]}]\n"
                    "meshes: {box: {primitive: cube}}\n"
                    "nodes: [{mesh: box}]\n")
    runner = cli_runner()  # stderr apart from stdout
    for extra in (["--edges", "--samples", "4"], ["--shading", "wireframe"]):
        out = tmp_path / "o.png"
        result = runner.invoke(cli.main, ["render", str(path), "-o", str(out), "--width", "32",
                                          "--height", "24", *extra])
        assert result.exit_code == 0, result.output
        assert out.exists()
    result = runner.invoke(cli.main, ["render", str(path), "-o", str(tmp_path / "x.png"),
                                      "--samples", "3"])
    assert result.exit_code == 2 and "samples must be one of 1, 2, 4, 8, 16" in result.stderr
