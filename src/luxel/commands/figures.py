"""``luxel explain`` (eq. (26) term by term, a contact sheet) and ``luxel plot-transforms``
(a transformation drawn step by step)."""

import time
from pathlib import Path

import click

from ..errors import LuxelError
from .options import SCENE_FILE, SHADINGS, _check_output, _write, option
from .progress import _first_run_hint, _progress_console, _RayProgress, _Spinner
from .scenes import _open_scene

@click.command(short_help="Every term of eq. (26) of a scene as a labelled contact sheet.")
@click.argument("scene", type=SCENE_FILE, metavar="SCENE")
@option("output", default=None,
        help="Image file for the contact sheet (.png, .jpg, ...), written atomically. "
             "[default: the scene file's name with -terms.png, in the current folder]")
@option("width", default=320, help="Width of each panel's render in pixels.")
@option("height", default=240, help="Height of each panel's render in pixels.")
@click.option("--shading", type=click.Choice(SHADINGS, case_sensitive=False), default="phong",
              show_default=True, help="Shading mode (SPEC §4), as for 'luxel render'.")
@option("specular", help="'phong' (R·V)^n or 'blinn' (N·H)^n.")
@option("camera", help="Which of the file's cameras to look through, as for 'luxel render'.")
@option("renderer", help="'raster', or 'raytrace' (adds each light's shadow verdict and the "
                         "first hit's local, reflected and refracted colour).")
@click.option("--light", "lights", type=int, multiple=True, metavar="K",
              help="Show only light K's panels (0 is the file's first light; repeat for "
                   "several). [default: every light]")
@option("srgb", help="Show the colour panels sRGB-encoded (default: linear, as the render).")
@option("cull", help="Back-face culling (rasterizer).")
@option("max_depth", help="Ray tracer: reflection/refraction bounces.")
@option("shadows", default=None,
        help="Cast shadows, as for 'luxel render': ray tracer: shadow rays, on unless "
             "--no-shadows; rasterizer: shadow maps, off unless --shadows. Each light's panels "
             "then show its visibility s.")
@option("shadow_map_size")
@option("shadow_filter")
@option("fresnel", help="Ray tracer: Schlick's Fresnel weights.")
def explain(scene, output, width, height, shading, specular, camera_name, renderer, lights, srgb,
            cull, max_depth, shadows, shadow_map_size, shadow_filter, fresnel):
    """Render the scene file SCENE once and write a contact sheet of eq. (26) term by term:
    ambient, diffuse, specular and emission, each light's diffuse and specular with its
    formula, its attenuation, N·L and R·V in false colour, and the combined image last.
    Colour panels share the render's scale (linear, clamped to [0, 1]); nothing is
    normalised per panel. Errors are one line, exit status 2, as for 'luxel render'.
    """
    from ..explain import explain as explain_scene
    from ..sheet import PANEL_INCHES, selected_lights

    shading, specular = shading.lower(), specular.lower()
    if output is None:
        output = Path(Path(scene).stem + "-terms.png")
    _check_output(output)
    console = _progress_console()
    start = time.perf_counter()
    with _Spinner(console) as spinner:
        loaded, name, camera = _open_scene(spinner, "explain", scene, camera_name)
        if lights:
            n = len(loaded.lights)
            for k in lights:
                if not 0 <= k < n:
                    have = (f"lights 0 to {n - 1}" if n > 1 else "light 0" if n == 1
                            else "no lights")
                    raise LuxelError(f"--light {k}: {scene} has {n} light{'' if n == 1 else 's'} "
                                     f"({have})")
        spinner.update(f"luxel explain: {width}x{height}, "
                       f"{shading if renderer == 'raster' else 'ray traced'}"
                       + _first_run_hint(renderer, shading))
        with _RayProgress(console, spinner, width) as progress:
            ex = explain_scene(loaded, camera, width=width, height=height, shading=shading,
                               specular=specular, cull_backfaces=cull, renderer=renderer,
                               max_depth=max_depth, shadows=shadows, fresnel=fresnel,
                               progress=progress, shadow_map_size=shadow_map_size,
                               shadow_filter=shadow_filter.lower())
        spinner.update(f"luxel explain: drawing {output}")
        dpi = min(200, max(80, width / PANEL_INCHES))  # a panel about as wide as the render
        chosen = selected_lights(ex, list(lights) or None)
        _write(lambda _, path: ex.save(path, lights=chosen, srgb=srgb, dpi=dpi), None, output)
    seconds = time.perf_counter() - start
    click.echo(f"wrote {output} (terms of {width}x{height}, {len(chosen)} of "
               f"{len(ex.lights)} lights, camera {name!r}) in {seconds:.2f} s")


@click.command("plot-transforms",
              short_help="Draw a shape before and after each step of a transformation.")
@click.argument("steps", nargs=-1, required=True, metavar="STEP...")
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path),
              default=Path("transforms.png"), show_default=True,
              help="Image file to write (.png, .jpg, ...), atomically.")
def plot_transforms(steps, output):
    """Draw the composition STEP @ STEP @ ... applied to the letter F, one panel per step
    in the order the steps act (the last one written acts first, as A @ B applies B
    first), then the whole product at once; each panel shows its matrix. A STEP is a call
    as in Python: translate2d(tx, ty), scale2d(sx, sy, about=(x, y)),
    rotate2d(30deg, about=(x, y)) for 2D; translate, scale, rotate_x / rotate_y /
    rotate_z(angle), rotate(angle, (ax, ay, az), about=(x, y, z)) for 3D. Angles are
    radians unless written 30deg, 30° or pi/6. The text is parsed, never evaluated.

    Example: luxel plot-transforms "rotate2d(30deg, about=(1, 1))" "scale2d(2, 1)" -o steps.png
    """
    from ..plots import STEPS_3D, parse_steps, save_figure, transform2d, transform3d

    _check_output(output)
    parsed = [s for text in steps for s in parse_steps(text)]
    dims = {s.dims for s in parsed}
    if len(dims) > 1:
        raise LuxelError("plot-transforms: the steps mix 2D (translate2d, scale2d, rotate2d) and "
                         "3D (" + ", ".join(STEPS_3D) + ") steps; give one kind")
    fig = (transform2d if dims == {2} else transform3d)(None, *parsed)
    _write(lambda _, path: save_figure(fig, path), None, output)
    click.echo(f"wrote {output} ({len(parsed)} step{'' if len(parsed) == 1 else 's'}, "
               f"{dims.pop()}D)")
