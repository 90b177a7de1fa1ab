"""``luxel demo`` and ``luxel render``: one image, written atomically (a large PNG band
by band, on Dask workers with --workers or --scheduler)."""

import time
from pathlib import Path

import click

from ..errors import LuxelError
from ..image import image_format
from .options import (RENDER_SHADINGS, SCENE_FILE, SHADINGS, _WRITTEN, _check_output, _write,
                      option)
from .progress import (FIRST_COMPILE_SECONDS, _first_run_hint, _progress_console, _RayProgress,
                       _Spinner)
from .scenes import _load_scene, _scene_at, pick_camera

@click.command(short_help="Render one sphere under flat, Gouraud and Phong shading, side by side.")
@option("output", default=Path("demo.png"), show_default=True, help=_WRITTEN)
@option("width", default=480, help="Width of EACH panel in pixels (the strip is three panels wide).")
@option("height", default=480,
        help="Height of EACH panel in pixels (the strip adds a label band below).")
@option("specular")
@option("srgb")
@click.option("--shading", type=click.Choice(SHADINGS, case_sensitive=False), default=None,
              help="Render only this shading mode, as one plain image of --width x --height "
                   "with no labels, instead of the three-panel strip.")
def demo(output, width, height, specular, srgb, shading):
    """Render the demo: one coarse sphere (24 x 12) lit by a warm key and a cool fill point
    light, under flat shading (facets), Gouraud (smeared or missed highlights) and Phong
    (crisp highlights), side by side with a label under each panel.

    --width and --height are the size of each panel; the strip is 3 x width wide.
    """
    from ..demo import render_demo, render_panel
    from ..image import save_image

    specular = specular.lower()
    _check_output(output)
    console = _progress_console()
    start = time.perf_counter()
    if shading is None:
        what = "flat | Gouraud | Phong strip"
        if console is None:
            pixels = render_demo(width, height, specular=specular, srgb=srgb)
        else:
            from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

            with Progress(TextColumn("[bold]luxel demo[/] {task.description}"), BarColumn(),
                          TextColumn("{task.completed}/{task.total}"), TimeElapsedColumn(),
                          console=console, transient=True) as bar:
                task = bar.add_task("rendering", total=3)

                demo_seconds = FIRST_COMPILE_SECONDS["demo"]  # three modes
                hint = next(filter(None, (_first_run_hint("raster", mode, seconds=demo_seconds)
                                          for mode in SHADINGS)), "")

                def progress(done, total, label):
                    bar.update(task, completed=done, total=total,
                               description=f"rendering {label}{hint}" if done < total else "done")

                pixels = render_demo(width, height, specular=specular, srgb=srgb,
                                     progress=progress)
    else:
        shading = shading.lower()
        what = f"{shading} shading"
        if console is None:
            pixels = render_panel(shading, width, height, specular=specular, srgb=srgb)
        else:
            with console.status(f"luxel demo: rendering {shading}"
                                + _first_run_hint("raster", shading)):
                pixels = render_panel(shading, width, height, specular=specular, srgb=srgb)
    _write(save_image, pixels, output)
    seconds = time.perf_counter() - start
    h, w = pixels.shape[:2]
    click.echo(f"wrote {output} ({w}x{h}, {what}) in {seconds:.2f} s")


def _ray_materials_hint(drawn, spinner):
    """A one-line note on stderr when a rasterized scene draws mirrors or glass: the
    rasterizer ignores kr and kt (SPEC §6), so they show as their local colour only."""
    names = []
    for node, _, material in drawn:
        if (material.reflectivity > 0).any() or (material.transparency > 0).any():
            label = node.name or node.mesh.name or "a node"
            if label not in names:
                names.append(label)
    if names:
        shown = ", ".join(names[:3]) + (", ..." if len(names) > 3 else "")
        spinner.echo(f"luxel: note: {shown} {'is' if len(names) == 1 else 'are'} mirror or "
                     f"glass (reflectivity or transparency > 0), which the rasterizer does not "
                     f"show; '--renderer raytrace' does")


@click.command(short_help="Render a scene file (YAML or JSON) to an image.")
@click.argument("scene", type=SCENE_FILE, metavar="SCENE")
@option("output", default=None, help=_WRITTEN + " [default: the scene file's name with .png, "
                                                 "in the current folder]")
@option("width", default=640, help="Image width in pixels.")
@option("height", default=480, help="Image height in pixels.")
@click.option("--shading", type=click.Choice(RENDER_SHADINGS, case_sensitive=False),
              default="phong", show_default=True,
              help="Shading mode (SPEC §4): 'flat' evaluates eq. (26) once per triangle, "
                   "'gouraud' at the vertices and interpolates the colours, 'phong' at every "
                   "pixel with interpolated normals; 'wireframe' draws only the triangles' "
                   "edges (hidden lines removed).")
@option("specular")
@option("camera", help="Which of the file's cameras to look through (its name under 'cameras:'; "
                       "a single 'camera:' is named 'default'). [default: the first one listed; "
                       "a file with no camera is framed automatically: see 'luxel info']")
@option("srgb")
@option("cull", help="Back-face culling: --no-cull also draws triangles seen from behind "
                     "(open meshes, single-sided planes seen from below). Rasterizer only.")
@option("renderer", help="'raster': the z-buffer pipeline with --shading; 'raytrace': the "
                         "Whitted ray tracer (shadows, mirror reflection, refraction; SPEC §6).")
@option("max_depth",
        help="Ray tracer: reflection/refraction bounces; a ray beyond them returns black.")
@click.option("--samples", type=click.IntRange(1, 1024), default=1, show_default=True,
              help="Samples per pixel. Rasterizer: 1, 2, 4, 8 or 16, multisampling as GL does "
                   "it (coverage and depth per sample, shading once per pixel). Ray tracer: a "
                   "square number (1, 4, 9, 16, ...) laid out as a jittered grid; 1 traces the "
                   "pixel centre.")
@option("shadows", default=None,
        help="Cast shadows. Ray tracer: shadow rays (transparent occluders pass kt of the "
             "light), on unless --no-shadows. Rasterizer: shadow maps, off unless --shadows.")
@option("shadow_map_size")
@option("shadow_filter")
@click.option("--edges", is_flag=True, default=False,
              help="Rasterizer: draw each triangle's edges over the shaded image.")
@option("fresnel", help="Ray tracer: Schlick's Fresnel weights for reflection and refraction.")
@click.option("--frame", type=int, default=None, metavar="K",
              help="Render frame K of the file's animation (its 'animation:' section) as a "
                   "still: the same pixels as frame K of 'luxel animate'. [default: the scene "
                   "as the file writes it, before any track applies]")
@click.option("--workers", type=click.IntRange(1, 512), default=None, metavar="N",
              help="Render the image's bands of rows on a Dask LocalCluster of N worker "
                   "processes on this machine, assembled into the PNG as they come.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Render the image's bands on the existing Dask cluster whose scheduler "
                   "is at ADDRESS (tcp://HOST:PORT).")
def render(scene, output, width, height, shading, specular, camera_name, srgb, cull, renderer,
           max_depth, samples, shadows, shadow_map_size, shadow_filter, edges, fresnel, frame,
           workers, scheduler):
    """Render the scene file SCENE (luxel's YAML scene format, or JSON in the same
    structure) through one of its cameras and write one image. SCENE may also be a mesh
    file (.obj, .ply, .stl, .off, .gltf, .glb): it is shown with its own materials (OBJ's
    MTL, glTF's base colour), a key and a fill light and the automatic camera.

    A problem in the file is reported as one line, file:line:column: where: what, with
    exit status 2. A file with no camera is rendered through a perspective camera that
    frames the whole scene (its world bounding box) from the front, a little right and
    above; 'luxel info SCENE' shows it.

    A PNG of 8 megapixels or more is rendered and written in bands of rows (the same
    pixels as one piece, a band's memory at a time); --workers or --scheduler render the
    bands on Dask workers.
    """
    from ..image import BANDED_PIXELS

    shading, specular = shading.lower(), specular.lower()
    if output is None:
        output = Path(Path(scene).stem + ".png")
    _check_output(output)
    distributed = workers is not None or scheduler is not None
    if workers is not None and scheduler is not None:
        raise LuxelError("give --workers N or --scheduler ADDRESS, not both")
    png = image_format(output.suffix) == "PNG"
    if distributed and not png:
        raise LuxelError(f"{output}: --workers and --scheduler write a PNG (.png), band by band")
    banded = distributed or (png and width * height >= BANDED_PIXELS)
    console = _progress_console()
    start = time.perf_counter()
    with _Spinner(console) as spinner:
        spinner.update(f"luxel render: loading {scene}")
        loaded = _load_scene(scene)
        if frame is not None:
            loaded = _scene_at(loaded, scene, frame)
        name, camera = pick_camera(loaded, scene, camera_name)
        drawn = loaded.nodes()
        triangles = sum(node.mesh.triangle_count for node, _, _ in drawn)
        if renderer == "raster":
            _ray_materials_hint(drawn, spinner)
        what = shading if renderer == "raster" else "ray traced"
        spinner.update(f"luxel render: {triangles:,} triangles, {width}x{height}, {what}"
                       + _first_run_hint(renderer, shading))
        rendered = time.perf_counter()
        options = dict(width=width, height=height, shading=shading, specular=specular,
                       cull_backfaces=cull, renderer=renderer, max_depth=max_depth,
                       samples=samples, shadows=shadows, fresnel=fresnel, edges=edges,
                       shadow_map_size=shadow_map_size, shadow_filter=shadow_filter.lower())
        unit = "Mrays/s" if renderer == "raytrace" else "Mpx/s"
        with _RayProgress(console, spinner, width * samples if unit == "Mrays/s" else width,
                          unit) as progress:
            if banded:
                spinner.update(f"luxel render: rendering {output} in bands")
                _render_bands(loaded, camera_name, scene, camera, srgb, options, output,
                              progress, workers, scheduler, spinner)
            else:
                from ..render import render as render_scene
                still = render_scene(loaded, camera, progress=progress, **options)
        rendered = time.perf_counter() - rendered
        if not banded:
            spinner.update(f"luxel render: writing {output}")
            _write(lambda _, path: still.save(path, srgb=srgb), None, output)
    seconds = time.perf_counter() - start
    how = f"{shading} shading" if renderer == "raster" else f"ray traced, depth {max_depth}"
    click.echo(f"wrote {output} ({width}x{height}, {triangles:,} triangles, {how}, "
               f"camera {name!r}) in {seconds:.2f} s (render {rendered:.2f} s)")


def _band_pixels(bands, srgb):
    """uint8 rows of each (first, Frame) of ``bands``, each Frame dropped before the next
    band is rendered (so the buffer pool can hand its memory to the next)."""
    for _, band in bands:
        pixels = band.to_uint8(srgb)
        del band
        yield pixels


def _render_bands(loaded, camera_name, label, camera, srgb, options, output, progress,
                  workers, scheduler, spinner):
    """`render`'s large or distributed still: bands of rows into the PNG as they come, from
    this process (lx.render_bands) or from Dask workers (distributed.render_bands)."""
    from ..image import save_png_bands
    from ..render import band_rows, render_bands

    width, height = options["width"], options["height"]
    if workers is None and scheduler is None:
        local = _band_pixels(render_bands(loaded, camera, progress=progress, **options), srgb)
        return _write(lambda _, path: save_png_bands(path, height, width, local), None, output)
    from .. import distributed as dd

    rows = band_rows(width, height, options["renderer"], options["samples"])
    bands = [(first, min(first + rows, height)) for first in range(0, height, rows)]
    spinner.update("luxel render: starting the Dask workers" if workers else
                   f"luxel render: connecting to {scheduler}")
    client, cluster = dd.connect(workers, scheduler)
    try:
        data = dd.scatter_scene(client, loaded)       # already at --frame
        spinner.update("luxel render: warming up the workers")
        report, first = dd.warm(client, data, None, camera_name, label, srgb,
                                {**options, "rows": bands[0]})
        for address, host, seconds, cold in report:
            spinner.echo(f"luxel render: warm-up: worker {address} ({host}): kernels "
                         f"{'compiled' if cold else 'loaded'} in {seconds:.2f} s")
        spinner.update(f"luxel render: {len(bands)} bands on {len(report)} workers")

        def blocks():
            yield first
            done = bands[0][1]
            for (_, end), pixels in zip(bands[1:], dd.render_bands(
                    client, data, bands[1:], None, camera_name, label, srgb, **options)):
                if progress is not None:
                    progress(done, height)
                done = end
                yield pixels
            if progress is not None:
                progress(height, height)

        _write(lambda _, path: save_png_bands(path, height, width, blocks()), None, output)
    finally:
        dd.close(client, cluster)
