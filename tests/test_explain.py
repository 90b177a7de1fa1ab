"""Tests for lx.explain (luxel.explain) and its contact sheet (luxel.sheet): every term of
eq. (26) apart, out of the kernels that render.

The reference is hand-worked: an orthographic camera looks straight down at a plane, so
each pixel centre's world point P, its normal N = +y and the view vector V = +y are known
in closed form, and N·L, d, 1/(d + d0), R·V, N·H and the spot factor follow with NumPy.
"""

import math

import numpy as np
import pytest

import luxel as lx
from helpers.model import light_factors, light_tuple

W, H = 40, 30
HALF_H = 2.0  # the orthographic view is 4 units tall


def top_camera():
    return lx.OrthographicCamera(eye=(0, 5, 0), target=(0, 0, 0), up=(0, 0, -1),
                                 height=2 * HALF_H, near=0.5, far=20)


def pixel_points():
    """World P (H, W, 3) of every pixel centre on the plane y = 0 seen by top_camera():
    image x is world +x, image up is world −z."""
    half_w = HALF_H * W / H
    x = (2.0 * (np.arange(W) + 0.5) / W - 1.0) * half_w
    y_ndc = 2.0 * (H - np.arange(H) - 0.5) / H - 1.0
    z = -y_ndc * HALF_H
    P = np.zeros((H, W, 3))
    P[..., 0] = x[None, :]
    P[..., 2] = z[:, None]
    return P


LIGHTS = {
    "point-d0": lx.PointLight(position=(1, 2, 0.5), intensity=(3, 2, 1), d0=0.5),
    "gl": lx.PointLight(position=(-1, 1.5, -0.5), intensity=(2, 2, 2), attenuation=(1, 0.2, 0.1)),
    "directional": lx.DirectionalLight(direction=np.array([-1, -2, -1]) / math.sqrt(6),
                                       intensity=(0.5, 0.6, 0.7)),
    "spot": lx.SpotLight(position=(0, 3, 0), direction=(0, -1, 0), intensity=(4, 4, 4),
                         cutoff=math.radians(30), exponent=2, d0=1.0),
}

KD, KS, SHININESS, KA, IA = np.array([0.6, 0.5, 0.4]), np.array([0.3, 0.3, 0.3]), 8.0, \
    np.array([0.2, 0.3, 0.4]), np.array([0.1, 0.1, 0.1])


def expected(light, blinn):
    """(attenuation × spot, max(N·L, 0), the specular base) at every pixel, by the tests'
    own model of SPEC §3 (helpers.model)."""
    P = pixel_points()
    N = np.array([0.0, 1.0, 0.0])                  # V = N: orthographic, looking down −y
    f, ndotl, base = light_factors(P, N, N, light_tuple(light), "blinn" if blinn else "phong")
    return f, np.maximum(ndotl, 0.0), np.where((ndotl > 0) & (f != 0), base, 0.0)


def plane_scene(light, texture=None):
    scene = lx.Scene(ambient=IA)
    options = dict(texture=texture, texture_filter="nearest") if texture is not None else {}
    scene.add(lx.primitives.plane(width=8, depth=8),
              lx.Material(ambient=KA, diffuse=KD, specular=KS, shininess=SHININESS,
                          emission=(0.01, 0.02, 0.03), **options))
    scene.add_light(light)
    return scene


@pytest.mark.parametrize("renderer", ["raster", "raytrace"])
@pytest.mark.parametrize("specular", ["phong", "blinn"])
@pytest.mark.parametrize("kind", sorted(LIGHTS))
def test_terms_match_the_hand_worked_model(kind, specular, renderer):
    light = LIGHTS[kind]
    ex = lx.explain(plane_scene(light), top_camera(), W, H, specular=specular,
                    renderer=renderer)
    assert ex.mask.all()
    f, ndotl, base = expected(light, specular == "blinn")
    lt = ex.lights[0]
    np.testing.assert_allclose(lt.attenuation, f, rtol=2e-5, atol=1e-7)
    np.testing.assert_allclose(lt.n_dot_l, ndotl, rtol=2e-5, atol=1e-6)
    np.testing.assert_allclose(lt.r_dot_v, base, rtol=2e-5, atol=1e-6)
    Ip = light.intensity
    np.testing.assert_allclose(lt.diffuse, (f * ndotl)[..., None] * Ip * KD, rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(lt.specular, (f * base ** SHININESS)[..., None] * Ip * KS,
                               rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(ex.ambient, np.broadcast_to(KA * IA, ex.ambient.shape), rtol=1e-6)
    np.testing.assert_allclose(ex.emission, np.broadcast_to((0.01, 0.02, 0.03), ex.ambient.shape),
                               rtol=1e-6)
    if kind == "spot":
        assert (lt.attenuation == 0).any() and (lt.attenuation > 0).any()  # the cone's edge
    if renderer == "raytrace":  # nothing casts a shadow here (outside a spot's cone: 0)
        np.testing.assert_array_equal(lt.visible, np.where(lt.attenuation > 0, 1.0, 0.0))
    frame = lx.render(plane_scene(light), top_camera(), W, H, specular=specular,
                      renderer=renderer)
    assert np.array_equal(ex.color, frame.color)
    np.testing.assert_allclose(np.clip(ex.total, 0, 1), frame.color, atol=1e-6)


def test_a_texture_multiplies_ambient_and_diffuse_only():
    light = LIGHTS["point-d0"]
    checker = lx.Texture.checker(squares=4, colors=((1, 1, 1), (0.25, 0.5, 0.75)))
    plain = lx.explain(plane_scene(light), top_camera(), W, H)
    ex = lx.explain(plane_scene(light, checker), top_camera(), W, H)
    texel = ex.ambient / plain.ambient
    assert np.isclose(texel, 1.0).any() and np.isclose(texel, 0.25).any()
    np.testing.assert_allclose(ex.lights[0].diffuse, texel * plain.lights[0].diffuse, rtol=1e-5,
                               atol=1e-7)
    np.testing.assert_allclose(ex.lights[0].specular, plain.lights[0].specular, rtol=1e-6)
    np.testing.assert_allclose(ex.emission, plain.emission, rtol=1e-6)
    assert np.array_equal(ex.color, lx.render(plane_scene(light, checker), top_camera(), W, H).color)


def test_a_light_behind_the_surface_adds_nothing():
    light = lx.PointLight(position=(0.5, -2, 0.3), intensity=(5, 5, 5))
    for renderer in ("raster", "raytrace"):
        ex = lx.explain(plane_scene(light), top_camera(), W, H, renderer=renderer)
        lt = ex.lights[0]
        assert (lt.n_dot_l == 0).all() and (lt.r_dot_v == 0).all()
        assert (lt.diffuse == 0).all() and (lt.specular == 0).all()
        assert (lt.attenuation > 0).all()  # it is attenuated, but behind


def sphere_scene(texture=None):
    """A shiny sphere lit from the side (half of it faces away from the light: there R·V
    can be positive while N·L is not) on a floor, by two lights of different types."""
    scene = lx.Scene(ambient=(0.05, 0.05, 0.05))
    scene.add(lx.primitives.sphere(radius=1, slices=24, stacks=12),
              lx.Material(diffuse=(0.7, 0.2, 0.2), specular=0.8, shininess=30,
                          emission=(0.02, 0, 0)))
    floor = dict(texture=texture) if texture is not None else {}
    scene.add(lx.primitives.plane(width=6, depth=6), lx.Material(diffuse=0.5, **floor),
              lx.transforms.translate(0, -1, 0))
    scene.add_light(lx.PointLight(position=(4, 0.5, 1), intensity=(1.5, 1.5, 1.5), d0=1.0))
    scene.add_light(lx.SpotLight(position=(0, 4, 2), direction=np.array([0, -4, -2]) / math.sqrt(20),
                                 intensity=(1, 1, 1), cutoff=math.radians(25), exponent=3))
    return scene


SIDE = lx.Camera(eye=(0, 1.5, 5), target=(0, -0.3, 0), fovy=math.radians(50))


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("specular", ["phong", "blinn"])
def test_every_mode_sums_to_its_colour(shading, specular):
    scene = sphere_scene(lx.Texture.checker(squares=4))
    ex = lx.explain(scene, SIDE, W, H, shading=shading, specular=specular)
    frame = lx.render(scene, SIDE, W, H, shading=shading, specular=specular)
    assert np.array_equal(ex.color, frame.color)
    assert np.array_equal(ex.mask, frame.face_id != -1)
    m = ex.mask
    assert 0 < m.sum() < m.size
    total = np.clip(ex.total, 0, 1)[m]
    if shading == "gouraud":  # interpolated clamped vertex colours never exceed the clamped sum
        assert (ex.color[m] <= total + 1e-6).all()
        assert np.isclose(ex.color[m], total, atol=1e-6).mean() > 0.9
    else:
        np.testing.assert_allclose(total, ex.color[m], atol=1e-6)
    # Each term apart: zero where it must be.
    for lt in ex.lights:
        dark = m & (lt.n_dot_l == 0)
        assert dark.any()
        assert (lt.specular[dark] == 0).all() if shading != "gouraud" else True
        assert (lt.diffuse[m & (lt.attenuation == 0)] == 0).all()
        assert np.isnan(lt.attenuation[~m]).all() and np.isnan(lt.r_dot_v[~m]).all()
        assert (lt.diffuse[~m] == 0).all()
        assert lt.visible is None
    assert (ex.ambient[~m] == 0).all()
    np.testing.assert_allclose(ex.diffuse, sum(lt.diffuse for lt in ex.lights), rtol=1e-6)


def test_untextured_phong_and_a_face_behind_the_light():
    ex = lx.explain(sphere_scene(), SIDE, W, H)
    m = ex.mask
    np.testing.assert_allclose(np.clip(ex.total, 0, 1)[m], ex.color[m], atol=1e-6)
    lt = ex.lights[0]
    behind = m & (lt.n_dot_l == 0)
    assert behind.any() and (lt.specular[behind] == 0).all() and (lt.diffuse[behind] == 0).all()
    assert np.array_equal(ex.color, lx.render(sphere_scene(), SIDE, W, H).color)


def test_ray_tracer_paths_and_shadows():
    scene = lx.Scene(ambient=(0.1, 0.1, 0.1))
    scene.add(lx.primitives.sphere(radius=1),
              lx.Material(diffuse=0.2, specular=0.5, shininess=60, reflectivity=0.4,
                          transparency=(0.3, 0.4, 0.5), ior=1.5), lx.transforms.translate(-1.1, 0, 0))
    scene.add(lx.primitives.sphere(radius=0.8),
              lx.Material(diffuse=(0.2, 0.5, 0.2)), lx.transforms.translate(1.2, -0.2, 0))
    scene.add(lx.primitives.plane(width=8, depth=8),
              lx.Material(diffuse=0.8, texture=lx.Texture.checker()), lx.transforms.translate(0, -1, 0))
    scene.add_light(lx.PointLight(position=(1.5, 5, 1), intensity=(8, 8, 8)))
    scene.add_light(lx.DirectionalLight(direction=(0, -1, 0), intensity=(0.3, 0.3, 0.3)))
    ex = lx.explain(scene, SIDE, W, H, renderer="raytrace")
    frame = lx.render(scene, SIDE, W, H, renderer="raytrace")
    assert np.array_equal(ex.color, frame.color)
    m = ex.mask
    np.testing.assert_allclose(np.clip(ex.local + ex.reflected + ex.refracted, 0, 1)[m],
                               ex.color[m], atol=1e-6)
    np.testing.assert_allclose(ex.local[m], (ex.ambient + ex.diffuse + ex.specular
                                             + ex.emission)[m], atol=1e-6)
    assert (ex.reflected[m].max() > 0.01) and (ex.refracted[m].max() > 0.01)
    assert (ex.reflected[~m] == 0).all() and (ex.local[~m] == 0).all()
    for lt in ex.lights:
        shadowed = m & (lt.visible == 0)
        assert shadowed.any()  # the floor under the green sphere
        assert (lt.diffuse[shadowed] == 0).all() and (lt.specular[shadowed] == 0).all()
        assert ((lt.visible[m] > 0) & (lt.visible[m] < 1)).any()  # through the glass
        np.testing.assert_array_equal(lt.visible, lt.transmission.mean(axis=2))
    no_shadows = lx.explain(scene, SIDE, W, H, renderer="raytrace", shadows=False)
    assert (no_shadows.lights[0].visible[m] == 1).all()


def shadow_scene():
    """A sphere and a cube over a floor, lit by a point, a directional and a spot light: each
    casts shadows on the floor and on the other."""
    scene = lx.Scene(ambient=(0.05, 0.05, 0.05))
    scene.add(lx.primitives.plane(width=8, depth=8, segments=4),
              lx.Material(diffuse=0.7, specular=0.3, shininess=10))
    scene.add(lx.primitives.sphere(radius=0.7, slices=24, stacks=12),
              lx.Material(diffuse=(0.2, 0.5, 0.8), specular=0.5, shininess=30),
              lx.transforms.translate(0.6, 0.8, 0))
    scene.add(lx.primitives.cube(size=0.8), lx.Material(diffuse=(0.8, 0.3, 0.2)),
              lx.transforms.translate(-1.2, 0.4, 0.6))
    scene.add_light(lx.PointLight(position=(-1, 3, 1), intensity=(3, 3, 3), d0=1.0))
    scene.add_light(lx.DirectionalLight(direction=np.array([0.6, -1, -0.3]) / math.sqrt(1.45),
                                        intensity=(0.4, 0.4, 0.4)))
    scene.add_light(lx.SpotLight(position=(2, 3, 2), direction=np.array([-2, -3, -2]) / math.sqrt(17),
                                 intensity=(4, 4, 4), cutoff=math.radians(40), exponent=1, d0=1.0))
    return scene


def test_raster_shadow_maps_are_each_lights_visibility():
    """With shadows=True the rasterizer's terms are the shadowed render's, and each light's
    visible is its shadow maps' verdict: the ray tracer's shadow rays (the reference, on the
    same triangles) agree away from shadow edges."""
    scene, camera = shadow_scene(), lx.Camera(eye=(0, 4, 5), target=(0, 0.3, 0),
                                               fovy=math.radians(50))
    ex = lx.explain(scene, camera, W, H, shadows=True, shadow_map_size=1024)
    frame = lx.render(scene, camera, W, H, shadows=True, shadow_map_size=1024)
    assert np.array_equal(ex.color, frame.color) and ex.shadows
    m = ex.mask
    np.testing.assert_allclose(np.clip(ex.total, 0, 1)[m], ex.color[m], atol=1e-6)
    traced = lx.explain(scene, camera, W, H, renderer="raytrace", analytic=False, max_depth=0)
    same_face = m & (traced.frame.face_id == ex.frame.face_id)
    for lt, ref in zip(ex.lights, traced.lights):
        assert set(np.unique(lt.visible[m])) <= {0.0, 1.0}  # no PCF: a verdict
        assert np.isnan(lt.visible[~m]).all()
        shadowed = m & (lt.visible == 0) & (lt.attenuation > 0)
        assert shadowed.sum() > 10, "every light casts a shadow here"
        assert (lt.diffuse[shadowed] == 0).all() and (lt.specular[shadowed] == 0).all()
        lit = ref.visible > 0
        edge = np.zeros_like(lit)  # within a pixel of a change of the reference's verdict
        edge[:, 1:] |= lit[:, 1:] != lit[:, :-1]
        edge[:, :-1] |= lit[:, 1:] != lit[:, :-1]
        edge[1:] |= lit[1:] != lit[:-1]
        edge[:-1] |= lit[1:] != lit[:-1]
        away = same_face & ~edge & (lt.attenuation > 0) & (lt.n_dot_l > 0)  # where it shines
        agree = (lt.visible == 1) == lit
        assert agree[away].mean() > 0.98, f"{100 * agree[away].mean():.1f} % agree"
    unshadowed = lx.explain(scene, camera, W, H)
    assert all(lt.visible is None for lt in unshadowed.lights)
    assert (unshadowed.lights[0].diffuse >= ex.lights[0].diffuse).all()


def test_explain_shares_the_renders_compiled_kernels():
    """explain runs the kernels a render compiled, with the same argument types: no second
    compiled variant of a shading kernel or of the ray tracer (each cost 25-75 s cold)."""
    from luxel.raster.shade import shade_phong
    from luxel.raytrace.trace import render_rows
    scene = plane_scene(LIGHTS["gl"])
    for renderer, kernel in (("raster", shade_phong), ("raytrace", render_rows)):
        lx.render(scene, top_camera(), W, H, renderer=renderer)
        compiled = set(kernel.signatures)
        lx.explain(scene, top_camera(), W, H, renderer=renderer)
        assert set(kernel.signatures) == compiled


def test_bad_input_is_one_line_naming_explain():
    scene, camera = plane_scene(LIGHTS["gl"]), top_camera()
    with pytest.raises(lx.LuxelError, match=r"^explain: unknown shading mode 'toon'"):
        lx.explain(scene, camera, W, H, shading="toon")
    with pytest.raises(lx.LuxelError, match=r"^explain: samples must be 1"):
        lx.explain(scene, camera, W, H, renderer="raytrace", samples=4)
    with pytest.raises(lx.LuxelError, match=r"^explain: samples must be 1"):
        lx.explain(scene, camera, W, H, samples=4)  # no multisampled terms
    with pytest.raises(lx.LuxelError, match=r"^explain: samples must be 1, got 4: a "
                                            r"multisampled pixel averages"):
        lx.explain(scene, camera, W, H, samples=4)
    with pytest.raises(lx.LuxelError, match=r"^explain: shadow_map_size must be"):
        lx.explain(scene, camera, W, H, shadows=True, shadow_map_size=0)
    with pytest.raises(lx.LuxelError, match=r"^explain: a wireframe has no terms"):
        lx.explain(scene, camera, W, H, shading="wireframe")
    with pytest.raises(lx.LuxelError, match=r"^explain: width"):
        lx.explain(scene, camera, 0, H)
    with pytest.raises(lx.LuxelError, match=r"^render: unknown shading mode"):
        lx.render(scene, camera, W, H, shading="toon")


def test_frame_repr_is_one_line():
    frame = lx.render(plane_scene(LIGHTS["gl"]), top_camera(), W, H)
    text = repr(frame)
    assert "\n" not in text and len(text) < 120
    assert text.startswith(f"Frame({W}x{H}, raster, phong, color ")
    assert f"{W * H} pixels covered" in text
    assert frame._repr_png_().startswith(b"\x89PNG")


def test_contact_sheet(tmp_path):
    pytest.importorskip("matplotlib")
    from PIL import Image
    ex = lx.explain(sphere_scene(), SIDE, W, H)
    fig = ex.figure()
    titles = [ax.get_title() for ax in fig.axes]
    labels = [ax.get_xlabel() for ax in fig.axes]
    assert any(t.startswith("ambient") for t in titles)
    assert "kd·Ip·(N·L)/(d+d0)" in labels  # the point light's diffuse formula
    assert "kd·Ip·(N·L)·spot/(d+d0)" in labels
    assert labels[-1].startswith("clamp(") and titles[-1].startswith("colour (the render)")
    assert len([t for t in titles if "attenuation" in t]) == 2
    path = tmp_path / "terms.png"
    ex.save(path)
    assert Image.open(path).size[0] > 4 * W
    assert ex._repr_png_().startswith(b"\x89PNG")
    one = ex.figure(lights=[1])
    assert not any(t.startswith("light 0") for t in (ax.get_title() for ax in one.axes))
    with pytest.raises(lx.LuxelError, match="no light 2: the scene has 2 lights"):
        ex.figure(lights=[2])
