"""Regenerate every picture of docs/model.md (the guide to the model, equation by equation).

    python scripts/model_pictures.py                 # docs/model/*.png at full size
    python scripts/model_pictures.py --size 64 --out /tmp/pictures   # small (the test's)

Every picture is made by luxel itself: the transformation plots by luxel.plots, the
terms of eq. (26) by lx.explain (the same kernels that render), the shading modes by
lx.render. PICTURES lists them; docs/model.md shows each one under its equation.
"""

import argparse
import math
import sys
from pathlib import Path

import numpy as np

import luxel as lx
from luxel import plots
from luxel.image import figure_pixels, save_image

HERE = Path(__file__).resolve().parent
OUT = HERE.parent / "docs" / "model"


def sphere_scene(shininess=40.0, d0=1.0, slices=48):
    """A red sphere on a checkered floor, a point light to the upper right, a dim blue fill."""
    scene = lx.Scene(ambient=(0.15, 0.15, 0.15))
    scene.add(lx.primitives.sphere(radius=1, slices=slices, stacks=slices // 2),
              lx.Material(diffuse=(0.8, 0.25, 0.2), specular=0.7, shininess=shininess))
    scene.add(lx.primitives.plane(width=8, depth=8),
              lx.Material(diffuse=0.6, texture=lx.Texture.checker(
                  squares=8, colors=((1, 1, 1), (0.55, 0.55, 0.55)))),
              lx.transforms.translate(0, -1, 0))
    scene.add_light(lx.PointLight(position=(3, 4, 4), intensity=(7, 7, 7), d0=d0))
    scene.add_light(lx.DirectionalLight(direction=np.array([1.0, -0.5, -1]) / 1.5,
                                        intensity=(0.1, 0.12, 0.25)))
    return scene


CAMERA = lx.Camera(eye=(0, 1.6, 5.2), target=(0, -0.1, 0), fovy=math.radians(42))


def transforms_2d(size, out):
    """eq. (1)-(7): each 2D step on the letter F, and a composition."""
    yield "translate2d.png", plots.transform2d(None, "translate2d(1.5, 0.5)")
    yield "scale2d.png", plots.transform2d(None, "scale2d(1.5, 0.5)")
    yield "rotate2d.png", plots.transform2d(None, "rotate2d(30deg)")
    yield "rotate2d_about.png", plots.transform2d(
        None, "translate2d(1, 1) @ rotate2d(30deg) @ translate2d(-1, -1)")
    yield "compose2d.png", plots.transform2d(None, "rotate2d(30deg, about=(1, 1))",
                                             "scale2d(2, 1)")


def transforms_3d(size, out):
    """eq. (8)-(19): 3D steps on a 3D F, each rotation with its positive direction."""
    yield "scale3d_about.png", plots.transform3d(None, "scale(2, 1, 1, about=(0.2, 0, 0.2))")
    yield "rotate_z.png", plots.transform3d(None, "rotate_z(90deg)")
    yield "rotate_x.png", plots.transform3d(None, "rotate_x(90deg)")
    yield "rotate_y.png", plots.transform3d(None, "rotate_y(90deg)")
    yield "frustum.png", plots.camera_frustum(
        lx.Camera(eye=(2, 1.5, 5), target=(0, 0, 0), fovy=math.radians(45), near=1, far=8))


def illumination(size, out):
    """eq. (20)-(26): the terms of the whole model, one by one (lx.explain)."""
    w, h = size, size * 3 // 4
    ex = lx.explain(sphere_scene(), CAMERA, w, h)
    yield "terms.png", ex.figure()
    # 1/(d + d0) across a wall: a point light close to a wall, three d0.
    wall = []
    for d0 in (0.25, 1.0, 4.0):
        scene = lx.Scene(ambient=(0, 0, 0))
        scene.add(lx.primitives.plane(width=6, depth=6), lx.Material(diffuse=1.0),
                  lx.transforms.rotate_x(math.pi / 2))
        scene.add_light(lx.PointLight(position=(0, 0, 1), intensity=(1, 1, 1), d0=d0))
        wall.append((d0, lx.explain(scene, lx.Camera(eye=(0, 0, 6)), w, w)))
    yield "attenuation.png", _attenuation_figure(wall)
    # The exponent n of eq. (24): one light's specular term for n = 2, 10, 50, 250.
    spec = [(n, lx.explain(sphere_scene(shininess=n), CAMERA, w, h)) for n in (2, 10, 50, 250)]
    yield "exponent.png", _row_figure([(f"n = {n}: ks·Ip·(R·V)^n/(d+d0)", e.lights[0].specular)
                                       for n, e in spec])
    blinn = lx.explain(sphere_scene(), CAMERA, w, h, specular="blinn")
    yield "phong_blinn.png", _row_figure([("Phong: ks·Ip·(R·V)^n/(d+d0)", ex.lights[0].specular),
                                          ("Blinn: ks·Ip·(N·H)^n/(d+d0)", blinn.lights[0].specular)])


def shading(size, out):
    """SPEC §4: flat, Gouraud, Phong side by side, and what Gouraud does to a highlight."""
    w, h = size, size * 3 // 4
    frames = [(mode, lx.render(sphere_scene(), CAMERA, w, h, shading=mode))
              for mode in ("flat", "gouraud", "phong")]
    yield "shading.png", _row_figure([(f"{mode}", f.color) for mode, f in frames])
    coarse = sphere_scene(slices=12)
    rows = [(mode, lx.explain(coarse, CAMERA, w, h, shading=mode).lights[0].specular)
            for mode in ("flat", "gouraud", "phong")]
    yield "shading_specular.png", _row_figure([(f"{m}: specular of light 0", s) for m, s in rows])


def ray_tracing(size, out):
    """eq. (27)-(29), SPEC §6: a glass sphere and a mirror sphere, ray traced, by path."""
    w, h = size, size * 3 // 4
    scene = lx.Scene(ambient=(0.1, 0.1, 0.1), background=(0.25, 0.3, 0.4))
    scene.add(lx.primitives.sphere(radius=0.9),
              lx.Material(diffuse=0.05, specular=0.8, shininess=120, transparency=0.9, ior=1.5),
              lx.transforms.translate(-1.0, -0.1, 0.4))
    scene.add(lx.primitives.sphere(radius=0.9),
              lx.Material(diffuse=(0.2, 0.2, 0.25), specular=0.6, shininess=80, reflectivity=0.7),
              lx.transforms.translate(1.1, -0.1, -0.3))
    scene.add(lx.primitives.plane(width=10, depth=10),
              lx.Material(diffuse=0.8, texture=lx.Texture.checker(squares=10),
                          texture_filter="bilinear"),
              lx.transforms.translate(0, -1, 0))
    scene.add_light(lx.PointLight(position=(2, 5, 4), intensity=(10, 10, 10)))
    ex = lx.explain(scene, CAMERA, w, h, renderer="raytrace")
    yield "raytrace_terms.png", ex.figure()


def _row_figure(panels):
    from matplotlib.figure import Figure
    fig = Figure(figsize=(2.6 * len(panels), 2.6), layout="constrained")
    for i, (title, image) in enumerate(panels):
        ax = fig.add_subplot(1, len(panels), i + 1)
        ax.imshow(np.clip(image, 0, 1), interpolation="nearest")
        ax.set_title(title, fontsize=8)
        ax.set_xticks([])
        ax.set_yticks([])
    return fig


def _attenuation_figure(wall):
    from matplotlib import colormaps
    from matplotlib.figure import Figure
    fig = Figure(figsize=(8.4, 3.0), layout="constrained")
    cmap = colormaps["viridis"]
    top = max(float(np.nanmax(e.lights[0].attenuation)) for _, e in wall)
    for i, (d0, e) in enumerate(wall):
        ax = fig.add_subplot(1, len(wall), i + 1)
        image = ax.imshow(e.lights[0].attenuation, cmap=cmap, vmin=0, vmax=top)
        ax.set_title(f"1/(d + d0), d0 = {d0:g}\n(light 1 unit in front of the wall)", fontsize=8)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.colorbar(image, ax=fig.axes, fraction=0.03)
    return fig


GROUPS = (transforms_2d, transforms_3d, illumination, shading, ray_tracing)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=320, help="render width in pixels")
    parser.add_argument("--out", type=Path, default=OUT, help="folder for the pictures")
    parser.add_argument("--dpi", type=int, default=100)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    written = []
    for group in GROUPS:
        for name, fig in group(args.size, args.out):
            save_image(figure_pixels(fig, args.dpi), args.out / name)
            written.append(name)
            print(f"wrote {args.out / name}", flush=True)
    return written


if __name__ == "__main__":
    main(sys.argv[1:])
