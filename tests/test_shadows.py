"""Shadow maps in the rasterizer (SPEC §4, §6): where a light's map says a point is occluded,
that light's diffuse and specular terms drop out — the meaning of the ray tracer's shadow
rays, which are the reference here (analytic=False: both renderers see the same triangles).

The form of the comparison: every pixel of a shadowed frame is the shadowless frame under
some subset of the lights (the lights that reach it). The raster frame with shadows and the
ray-traced one must pick the same subset at >= 99 % of the pixels that lie more than 2 pixels
from a shadow edge (where the subset changes).
"""

import itertools

import numpy as np
import pytest

import luxel as lx
from luxel import cli
from luxel import transforms as T
from test_cli_render import runner as cli_runner

W, H = 160, 120
TOLERANCE = 2.5 / 255  # one subset's colour against a frame's, per channel


def _scene(lights):
    scene = lx.Scene(ambient=(0.08, 0.08, 0.08), background=(0.1, 0.1, 0.15))
    scene.add(lx.primitives.plane(width=14, depth=14, segments=4),
              lx.Material(diffuse=(0.7, 0.7, 0.7), specular=0.1, shininess=10))
    scene.add(lx.primitives.cube(size=1.0), lx.Material(diffuse=(0.8, 0.3, 0.2), specular=0.4),
              transform=T.translate(-1.0, 0.5, 0.2) @ T.rotate_y(0.4))
    scene.add(lx.primitives.sphere(radius=0.6, slices=32, stacks=16),
              lx.Material(diffuse=(0.2, 0.5, 0.8), specular=0.5, shininess=40),
              transform=T.translate(1.1, 0.6, -0.4))
    scene.add(lx.primitives.torus(major_radius=0.45, minor_radius=0.15),
              lx.Material(diffuse=(0.8, 0.7, 0.2)), transform=T.translate(0.2, 1.2, 1.3)
              @ T.rotate_x(1.2))
    for light in lights:
        scene.add_light(light)
    return scene


CAMERA = lx.Camera(eye=(0.5, 4.5, 7.0), target=(0, 0.4, 0), fovy=np.radians(45), near=0.5,
                   far=50)
LIGHT_SETS = {
    "point + directional": [lx.PointLight(position=(-3.5, 3, 1.5), intensity=(6, 4, 3), d0=1),
                            lx.DirectionalLight(direction=(0.9, -1, -0.4),
                                                intensity=(0.5, 0.55, 0.7))],
    # a point light among the objects, low: its cube map's side faces all cast shadows
    "point among the objects + spot": [
        lx.PointLight(position=(0.1, 1.6, 0.0), intensity=(3, 3, 2.5), d0=1),
        lx.SpotLight(position=(3, 5, 3), direction=(-0.5, -1, -0.5), cutoff=np.radians(35),
                     exponent=2, intensity=(5, 6, 8), d0=1)],
}


def _subset_index(frame, subsets):
    """Per pixel, the index of the subset render closest to the frame (max channel
    difference), or −1 when none is within TOLERANCE."""
    diff = np.stack([np.abs(frame.color - s.color).max(axis=-1) for s in subsets])
    best = diff.argmin(axis=0)
    return np.where(diff.min(axis=0) <= TOLERANCE, best, -1), diff <= TOLERANCE


def _near_an_edge(index, radius=2):
    """Pixels within ``radius`` pixels (a square) of a change of ``index``."""
    edge = np.zeros(index.shape, bool)
    edge[:, 1:] |= index[:, 1:] != index[:, :-1]
    edge[:, :-1] |= index[:, 1:] != index[:, :-1]
    edge[1:] |= index[1:] != index[:-1]
    edge[:-1] |= index[1:] != index[:-1]
    near = edge.copy()
    for dy, dx in itertools.product(range(-radius, radius + 1), repeat=2):
        near |= np.roll(np.roll(edge, dy, 0), dx, 1)
    return near


@pytest.mark.parametrize("name", list(LIGHT_SETS))
def test_raster_shadows_equal_the_ray_tracers_subset_of_lights(name):
    lights = LIGHT_SETS[name]
    scene = _scene(lights)
    subsets = [lx.render(_scene([lights[i] for i in chosen]), CAMERA, W, H)
               for r in range(len(lights) + 1)
               for chosen in itertools.combinations(range(len(lights)), r)]
    raster = lx.render(scene, CAMERA, W, H, shadows=True, shadow_map_size=2048)
    traced = lx.render(scene, CAMERA, W, H, renderer="raytrace", analytic=False, max_depth=0)
    same_face = (raster.face_id == traced.face_id) & (raster.face_id >= 0)
    ours, ours_matches = _subset_index(raster, subsets)
    theirs, their_matches = _subset_index(traced, subsets)
    assert (theirs[same_face] >= 0).mean() > 0.99  # the form holds for the reference
    assert (ours[same_face] >= 0).mean() > 0.99    # and for the shadow maps
    away = same_face & ~_near_an_edge(theirs)
    agree = (ours_matches & their_matches).any(axis=0)
    shadowed = away & (theirs != len(subsets) - 1)  # some light blocked there
    assert shadowed.mean() > 0.015, "the scene must have shadows to compare"
    assert agree[away].mean() >= 0.99, f"{100 * agree[away].mean():.2f} % agree"


def test_unshadowed_points_keep_every_light_no_acne():
    """A sphere alone, lit by each kind of light: where the ray tracer's shadow rays reach
    the light, the shadow-mapped frame is the shadowless one (no acne), at a coarse and a
    fine map, with and without PCF. (Near the terminator a facet of the mesh can face away
    from the light while its interpolated normal still faces it: both renderers shadow it.)"""
    for light in (lx.DirectionalLight(direction=(0.3, -1, -0.2)),
                  lx.PointLight(position=(2, 3, 2), d0=1),
                  lx.SpotLight(position=(2, 3, 2), direction=(-2, -3, -2), cutoff=np.radians(30))):
        scene = lx.Scene(ambient=(0.1, 0.1, 0.1))
        scene.add(lx.primitives.sphere(radius=1, slices=48, stacks=24),
                  lx.Material(diffuse=0.8, specular=0.5))
        scene.add_light(light)
        camera = lx.Camera(eye=(2, 2, 4), target=(0, 0, 0), fovy=np.radians(40))
        plain = lx.render(scene, camera, 96, 72)
        traced = [lx.render(scene, camera, 96, 72, renderer="raytrace", analytic=False,
                            max_depth=0, shadows=s).color for s in (True, False)]
        reached = (traced[0] == traced[1]).all(axis=-1) & (plain.face_id >= 0)
        assert reached.mean() > 0.1
        for size in (64, 512):
            for filt in ("none", "pcf"):
                lit = lx.render(scene, camera, 96, 72, shadows=True, shadow_map_size=size,
                                shadow_filter=filt)
                same = (lit.color == plain.color).all(axis=-1)[reached]
                assert same.mean() >= 0.995, (type(light).__name__, size, filt, same.mean())


def test_every_light_type_has_a_map_kind():
    """shadows.MAP_KIND is the one place a light type meets the shadow-map kernels: every
    type a scene can hold has its row there (a cube, a perspective or an orthographic
    map), and map_count counts a cube map's six faces."""
    from luxel.raster import shadows
    from luxel.scene.lights import LIGHT_TYPES

    assert {cls.kind for cls in LIGHT_TYPES.values()} <= set(shadows.MAP_KIND)
    assert shadows.MAP_KIND[lx.PointLight.kind] == shadows.CUBE_MAP
    assert shadows.MAP_KIND[lx.SpotLight.kind] == shadows.PERSPECTIVE_MAP
    assert shadows.MAP_KIND[lx.DirectionalLight.kind] == shadows.ORTHOGRAPHIC_MAP
    lights = lx.Scene()
    for light in (lx.PointLight(), lx.SpotLight(), lx.DirectionalLight()):
        lights.add_light(light)
    assert shadows.map_count(lights.flatten().lights) == 6 + 1 + 1


def test_a_raster_frame_that_does_not_ask_has_no_shadows():
    scene = _scene(LIGHT_SETS["point + directional"])
    default = lx.render(scene, CAMERA, 64, 48)
    off = lx.render(scene, CAMERA, 64, 48, shadows=False)
    on = lx.render(scene, CAMERA, 64, 48, shadows=True)
    assert np.array_equal(default.color, off.color)
    assert (on.color < default.color - 0.05).any()   # shadows darken
    assert (on.color <= default.color + 1e-6).all()   # and never brighten


def test_pcf_softens_only_the_edges_and_multisampling_combines():
    scene = _scene(LIGHT_SETS["point + directional"])
    hard = lx.render(scene, CAMERA, W, H, shadows=True, shadow_map_size=256)
    soft = lx.render(scene, CAMERA, W, H, shadows=True, shadow_map_size=256, shadow_filter="pcf")
    plain = lx.render(scene, CAMERA, W, H)
    differ = (np.abs(hard.color - soft.color).max(axis=-1) > 1e-6)
    assert 0 < differ.mean() < 0.1
    assert (soft.color <= plain.color + 1e-6).all()
    msaa = lx.render(scene, CAMERA, W, H, shadows=True, shadow_map_size=256, samples=4)
    interior = (msaa.face_id == hard.face_id) & (np.abs(msaa.color - hard.color).max(-1) < 1e-6)
    assert interior.mean() > 0.8


@pytest.mark.parametrize("kw, match", [
    (dict(shadow_map_size=0), "shadow_map_size"), (dict(shadow_map_size=16385), "shadow_map_size"),
    (dict(shadow_map_size=2.5), "shadow_map_size"), (dict(shadow_filter="soft"), "shadow_filter"),
])
def test_bad_shadow_options(kw, match):
    scene = _scene(LIGHT_SETS["point + directional"])
    with pytest.raises(lx.LuxelError, match=match):
        lx.render(scene, CAMERA, 8, 8, shadows=True, **kw)


def test_cli_shadow_options(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("camera: {eye: [0, 3, 5], target: [0, 0, 0]}\n"
                    "lights: [{type: point, position: [1, 4, 1]}]\n"
                    "meshes: {box: {primitive: cube}, floor: {primitive: plane, width: 8, "
                    "depth: 8}}\n"
                    "nodes: [{mesh: box, transforms: [translate: [0, 0.5, 0]]}, {mesh: floor}]\n")
    runner = cli_runner()  # stderr apart from stdout
    base = ["render", str(path), "--width", "32", "--height", "24"]
    shadowed = tmp_path / "a.png"
    plain = tmp_path / "b.png"
    result = runner.invoke(cli.main, base + ["-o", str(shadowed), "--shadows",
                                             "--shadow-map-size", "256", "--shadow-filter", "pcf"])
    assert result.exit_code == 0, result.stderr
    assert runner.invoke(cli.main, base + ["-o", str(plain)]).exit_code == 0
    assert shadowed.read_bytes() != plain.read_bytes()
    result = runner.invoke(cli.main, base + ["-o", str(plain), "--shadows",
                                             "--shadow-map-size", "0"])
    assert result.exit_code == 2 and "shadow_map_size" in result.stderr


@pytest.mark.parametrize("light", [lx.PointLight(position=(6, 5, 7)),
                                   lx.SpotLight(position=(6, 5, 7), direction=(-6, -5, -7),
                                                cutoff=np.radians(60))],
                         ids=["point", "spot"])
def test_no_point_of_the_scene_lies_before_a_map_s_near_plane(light):
    """A map's depth is the distance along its axis: at a frustum's corners only cos(corner
    angle) of the distance (1/sqrt(3) on a cube face). Points of the scene's bounding sphere
    seen through a map's corners must still lie beyond its near plane, or the occluders
    there are clipped away and cast no shadow (they did: a quarter of the bunny's)."""
    from luxel.raster import shadows

    scene = lx.Scene()
    scene.add(lx.primitives.sphere(slices=8, stacks=4))
    scene.add_light(light)
    centre, radius = np.zeros(3), 1.0
    (packed,) = scene.flatten().lights
    views = [v for v in shadows._views(packed, centre, radius) if v is not None]
    rng = np.random.default_rng(7)
    points = rng.normal(size=(20000, 3))
    points = centre + radius * rng.random((20000, 1)) ** (1 / 3) * (
        points / np.linalg.norm(points, axis=1, keepdims=True))
    seen = 0
    for vp, perspective, near, far, texel in views:
        clip = np.c_[points, np.ones(len(points))] @ vp.T
        inside = (np.abs(clip[:, 0]) <= clip[:, 3]) & (np.abs(clip[:, 1]) <= clip[:, 3])
        seen += inside.sum()
        assert (clip[inside, 3] >= near).all() and (clip[inside, 3] <= far).all()
    assert seen >= len(points)  # each point is in some map
