"""``luxel info`` and ``luxel view``, and the loading of a scene or mesh file that the
commands share."""

from pathlib import Path

import click

from ..errors import LuxelError
from ..scene.framing import pick_camera
from .options import SCENE_FILE, option


def describe_scene(scene, label):
    """`luxel.scene.io.describe.describe_scene` (imported when used: it loads pydantic)."""
    from ..scene.io.describe import describe_scene
    return describe_scene(scene, label)


def format_scene_info(info):
    """`luxel.scene.io.describe.format_scene_info`."""
    from ..scene.io.describe import format_scene_info
    return format_scene_info(info)


def _is_model(path):
    """A mesh file (OBJ, PLY, STL, OFF, glTF/GLB) rather than a scene file, by extension."""
    from ..geometry.io import SUPPORTED_EXTENSIONS

    return Path(path).suffix.lower() in SUPPORTED_EXTENSIONS


def _load_scene(path):
    """The Scene in the file at `path`: a scene file, or a mesh file as `Scene.load_model`
    makes it (its own materials, a key and a fill light, the automatic camera); any
    problem is the reader's own one-line LuxelError, which the group prints as it is."""
    from ..scene.scene import Scene

    return Scene.load_model(path) if _is_model(path) else Scene.from_file(path)


def _open_scene(spinner, command, scene, camera_name):
    """(Scene, camera name, camera) of the scene file for ``luxel <command>``."""
    spinner.update(f"luxel {command}: loading {scene}")
    loaded = _load_scene(scene)
    return (loaded, *pick_camera(loaded, scene, camera_name))


def _scene_at(loaded, label, frame):
    """``loaded.at(frame)``, its error naming the file and the option."""
    try:
        return loaded.at(frame)
    except LuxelError as e:
        raise LuxelError(f"{label}: --frame {frame}: {str(e).removeprefix('Scene.at: ')}") \
            from None


@click.command(short_help="Show what a scene file holds (and check it).")
@click.argument("scene", type=SCENE_FILE, metavar="SCENE")
@click.option("--json", "as_json", is_flag=True, default=False,
              help="Print the same facts as one JSON object (cameras, lights, materials, "
                   "meshes, nodes, totals, bounds) instead of text.")
def info(scene, as_json):
    """Load the scene file SCENE and print what it holds: cameras, lights, materials, every
    node that draws a mesh (its path in the graph, mesh, triangle count and material),
    the total triangles and vertices, and the world-space bounding box. A mesh file
    (.obj, .ply, .stl, .off, .gltf, .glb) is shown as `luxel render` would draw it.

    Also a quick validator: exit status 0 when the file is valid, 2 with the one-line
    file:line:column error otherwise.
    """
    import json

    loaded = _load_scene(scene)
    facts = describe_scene(loaded, scene)
    if as_json:
        click.echo(json.dumps(facts, indent=2, ensure_ascii=False))
    else:
        click.echo(format_scene_info(facts))

@click.command(short_help="Look at a scene file in the browser: orbit, switch shading, edit lights.")
@click.argument("scene", type=SCENE_FILE, metavar="SCENE")
@click.option("--host", default="127.0.0.1", show_default=True,
              help="Address to listen on. The default answers this machine only; 0.0.0.0 "
                   "listens on every interface (a warning says so). From elsewhere, prefer "
                   "an SSH tunnel: ssh -L 8000:127.0.0.1:8000 host, then --port 8000.")
@click.option("--port", type=click.IntRange(0, 65535), default=0, show_default=True,
              help="Port to listen on; 0 picks a free one.")
@click.option("--no-browser", is_flag=True, default=False,
              help="Print the URL only; do not open a browser.")
@click.option("--width", type=click.IntRange(1, 4096), default=640, show_default=True,
              metavar="PIXELS", help="Frame width in pixels.")
@click.option("--height", type=click.IntRange(1, 4096), default=480, show_default=True,
              metavar="PIXELS", help="Frame height in pixels.")
@option("camera", help="Start from this camera of the file [default: the first one; a file "
                       "with no camera is framed automatically].")
def view(scene, host, port, no_browser, width, height, camera_name):
    """Serve an interactive view of the scene file SCENE on a local web page: drag to
    orbit, right/shift-drag to pan, wheel to zoom, double-click to reframe; switch
    renderer, shading, specular model, culling and term; turn lights on and off and move
    them; edit the materials. Keys: 1/2/3 flat/Gouraud/Phong, r renderer, b Blinn,
    c culling, t next term, f reframe, s save a PNG.

    The URL carries a token made for this run: only a browser given the URL can use the
    viewer. Ctrl-C stops it.
    """
    from ..view.server import run_view

    run_view(scene, host, port, not no_browser, width, height, camera_name)
