"""The ray tracer against POV-Ray 3.7 on the classical scenes (SPEC §6: its conventions
are POV-Ray's, so the same scene gives the same picture).

Each scene is written in POV-Ray's language by benchmarks/peers/povray.py (the mapping
of cameras, lights and materials is explained there) and rendered by `povray`, without
antialiasing, in linear colour; luxel traces it with one ray per pixel. The scenes are the
ones whose secondary rays used to start visibly off the surface (an offset that grew
with the scene): a mirror sphere over an infinite checkered floor, a glass sphere, a
glass cube whose inside shows total internal reflection (the benchmark's scene,
benchmarks/__main__.py), and spheres casting shadows.
At least 99.99 % of the pixels must agree within 2/255 in every channel; the rest are
pixels where a silhouette or a checker edge passes within rounding of a pixel centre.
Skipped when POV-Ray is not installed.
"""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import luxel as lx
from luxel import transforms as T

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from benchmarks.__main__ import glass_cube_scene as glass_cube  # noqa: E402
from benchmarks.peers import povray  # noqa: E402

W, H = 320, 240
AGREE = 0.9999  # share of pixels within 2/255 of POV-Ray in every channel


def _floor(scene, colours=((0.9, 0.88, 0.8), (0.15, 0.18, 0.3))):
    """The infinite floor y = 0, checkered with squares of one unit (the exact pattern)."""
    board = lx.Texture.checker(squares=2, colors=colours, texels_per_square=1)
    scene.add(lx.primitives.infinite_plane(),
              lx.Material(diffuse=1, specular=0.2, shininess=20, texture=board,
                          texture_filter="nearest", uv_scale=(0.5, 0.5)))


def _camera():
    return lx.Camera(eye=(0.4, 2.6, 6.5), target=(0, 0.8, 0), fovy=math.radians(40), near=0.1,
                     far=1e7)


def mirror_sphere():
    scene = lx.Scene(ambient=(0.1,) * 3, background=(0.35, 0.45, 0.65))
    _floor(scene)
    scene.add(lx.primitives.sphere(),
              lx.Material(diffuse=0.05, specular=0.8, shininess=120, reflectivity=0.85),
              transform=T.translate(0, 1, 0))
    scene.add(lx.primitives.sphere(radius=0.45),
              lx.Material(diffuse=(0.8, 0.2, 0.1), specular=0.5, shininess=40),
              transform=T.translate(1.7, 0.45, 1.0))
    scene.add_light(lx.PointLight(position=(-4, 7, 5), intensity=(9, 8.5, 8), d0=1))
    return scene, _camera()


def glass_sphere():
    scene = lx.Scene(ambient=(0.1,) * 3, background=(0.4, 0.5, 0.7))
    _floor(scene)
    scene.add(lx.primitives.sphere(), lx.Material(diffuse=0, specular=0.7, shininess=200,
                                                  transparency=0.9, reflectivity=0.05, ior=1.5),
              transform=T.translate(0, 1, 0))
    scene.add(lx.primitives.sphere(radius=0.5), lx.Material(diffuse=(0.2, 0.6, 0.2)),
              transform=T.translate(-1.0, 0.5, -2.5))
    scene.add_light(lx.PointLight(position=(3, 6, 4), intensity=(9, 9, 9), d0=1))
    return scene, _camera()


def shadows():
    scene = lx.Scene(ambient=(0.12,) * 3, background=(0.3, 0.35, 0.45))
    _floor(scene, ((0.85, 0.85, 0.8), (0.55, 0.55, 0.5)))
    for x, z, r, colour in ((-1.6, 0.0, 0.7, (0.8, 0.2, 0.2)), (0.3, -0.8, 0.9, (0.2, 0.7, 0.3)),
                            (1.6, 0.9, 0.5, (0.2, 0.3, 0.9))):
        scene.add(lx.primitives.sphere(radius=r),
                  lx.Material(diffuse=colour, specular=0.4, shininess=30),
                  transform=T.translate(x, r, z))
    scene.add_light(lx.PointLight(position=(-3, 6, 3), intensity=(6, 6, 6), d0=1))
    scene.add_light(lx.PointLight(position=(4, 3, 2), intensity=(3, 2.8, 2.5), d0=1))
    return scene, _camera()


SCENES = {"mirror sphere": mirror_sphere, "glass sphere": glass_sphere,
          "glass cube": glass_cube, "shadows": shadows}


def agreement(scene, camera, width=W, height=H, max_depth=5):
    """(share of pixels within 2/255 in every channel, luxel's image, POV-Ray's)."""
    ours = lx.render(scene, camera, width, height, renderer="raytrace",
                     max_depth=max_depth).to_uint8()
    theirs, _, _ = povray.render(povray.scene_to_pov(scene, camera, width, height, max_depth),
                                 width, height)
    close = (np.abs(ours.astype(int) - theirs.astype(int)) <= 2).all(axis=-1)
    return close.mean(), ours, theirs


@pytest.mark.skipif(not povray.available()[0], reason="POV-Ray (povray) is not installed")
@pytest.mark.parametrize("name", list(SCENES))
def test_the_classical_scenes_agree_with_pov_ray(name):
    scene, camera = SCENES[name]()
    share, ours, theirs = agreement(scene, camera)
    assert share >= AGREE, f"{name}: {100 * share:.3f} % of pixels within 2/255 of POV-Ray"
    # the pictures are not trivially alike: the floor's checker and the shapes show
    assert len(np.unique(ours.reshape(-1, 3), axis=0)) > 500
