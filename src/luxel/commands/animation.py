"""``luxel animate``: a scene file's animation as frames, an .mp4 or a .gif (every option
of ``luxel render`` applies to each frame)."""

import time
from pathlib import Path

import click

from ..errors import LuxelError
from .options import SCENE_FILE, _write
from .progress import _FrameProgress, _progress_console
from .scenes import _load_scene, pick_camera
from .stills import render

def parse_frames(text, frames, label="scene"):
    """The frames ``--frames A:B[:STEP]`` selects of an animation of ``frames`` frames, as
    a range: A (default 0) up to B exclusive (default: the end), every STEP-th (default
    1); a single K is frame K alone. LuxelError for anything else or beyond the frames."""
    if text is None:
        return range(frames)
    parts = text.split(":")
    try:
        if len(parts) > 3:
            raise ValueError
        numbers = [int(p) if p.strip() else None for p in parts]
    except ValueError:
        raise LuxelError(f"--frames {text!r}: expected A:B or A:B:STEP (whole numbers, B "
                         f"exclusive) or one frame K") from None
    last = frames - 1
    span = f"the animation has frames 0 to {last}" if frames > 1 else \
        "the scene has only frame 0 (no animation)"
    if len(numbers) == 1:
        if numbers[0] is None or not 0 <= numbers[0] <= last:
            raise LuxelError(f"{label}: --frames {text}: outside the frames ({span})")
        return range(numbers[0], numbers[0] + 1)
    a, b = numbers[0] or 0, frames if numbers[1] is None else numbers[1]
    step = 1 if len(numbers) < 3 or numbers[2] is None else numbers[2]
    if step < 1:
        raise LuxelError(f"--frames {text}: STEP must be >= 1, got {step}")
    if not (0 <= a <= last and a < b <= frames):
        raise LuxelError(f"{label}: --frames {text}: outside the frames ({span}; B is "
                         f"exclusive, so 0:{frames} is all of them)")
    return range(a, b, step)


def _render_kwargs(options):
    """(camera name, srgb, lx.render's keyword arguments) of `render`'s options."""
    options = dict(options)
    camera_name, srgb = options.pop("camera_name"), options.pop("srgb")
    options["cull_backfaces"] = options.pop("cull")
    for key in ("shading", "specular", "renderer"):
        options[key] = options[key].lower()
    return camera_name, srgb, options


@click.command(short_help="Render a scene file's animation: frames, an .mp4 or a .gif.")
@click.argument("scene", type=SCENE_FILE, metavar="SCENE")
@click.option("-o", "--output", "out", required=True, metavar="OUT",
              type=click.Path(path_type=Path),
              help="A folder of frames (frames/: 0000.png, 0001.png, ... numbered by frame), "
                   "a frame pattern (shots/take_%04d.png), or a video: .mp4 (H.264) or .gif. "
                   "Every frame is written atomically and a re-run skips the frames already "
                   "done, so an interrupted job resumes; a video is encoded at the end into "
                   "a temporary file renamed over OUT.")
@click.option("--frames", "frame_range", default=None, metavar="A:B[:STEP]",
              help="Which frames: A up to B exclusive, every STEP-th (0:97:2), or one frame "
                   "K. [default: all of the file's animation]")
@click.option("--fps", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Frames per second of a video. [default: the file's animation.fps]")
@click.option("--workers", type=click.IntRange(1, 512), default=None, metavar="N",
              help="Render on a Dask LocalCluster of N worker processes on this machine.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Render on the existing Dask cluster whose scheduler is at ADDRESS "
                   "(tcp://HOST:PORT); the workers need luxel, not the scene's files.")
def animate(scene, out, frame_range, fps, workers, scheduler, **options):
    """Render the frames of the scene file SCENE's animation (its 'animation:' section:
    keyframed tracks of nodes, cameras, lights and materials) and write them to OUT.

    Every option of 'luxel render' applies to each frame; frame K written here has the
    same pixels as 'luxel render SCENE --frame K'. With --workers or --scheduler the frames
    are rendered by Dask workers: the scene (meshes and textures included) is sent to each
    worker once, and frames are written here as they come back.
    """
    from ..animation import render_frame
    from ..sequence import FrameSink

    if workers is not None and scheduler is not None:
        raise LuxelError("give --workers N or --scheduler ADDRESS, not both")
    camera_name, srgb, kwargs = _render_kwargs(options)
    start = time.perf_counter()
    loaded = _load_scene(scene)
    animation = loaded.animation
    if animation is None:
        raise LuxelError(f"{scene}: no 'animation:' section, so nothing to animate (use "
                         f"'luxel render' for a still)")
    frames = parse_frames(frame_range, animation.frames, scene)
    sink = FrameSink(out, fps or animation.fps)
    pick_camera(loaded.at(frames[0]), scene, camera_name)       # an unknown --camera: now
    record = {"camera": camera_name, "srgb": srgb, **kwargs}
    client = cluster = None
    if workers is not None or scheduler is not None:     # before anything is written
        from .. import distributed as dd

        client, cluster = dd.connect(workers, scheduler)
    try:
        done = sink.start(scene, record)
        todo = [k for k in frames if k not in done]
        console = _progress_console()
        what = f"{len(todo)} frames, {kwargs['width']}x{kwargs['height']}"
        with _FrameProgress(console, len(todo), what) as progress:
            if todo and client is not None:
                data = dd.scatter_scene(client, loaded)
                progress.describe("warming up the workers")
                report, pixels = dd.warm(client, data, todo[0], camera_name, scene, srgb,
                                         kwargs)
                for address, host, seconds, cold in report:
                    click.echo(f"luxel animate: warm-up: worker {address} ({host}): kernels "
                               f"{'compiled' if cold else 'loaded'} in {seconds:.2f} s",
                               err=True)
                _write(lambda px, _: sink.write(todo[0], px), pixels, sink.path(todo[0]))
                progress.describe(what)
                progress.advance()
                for k, pixels in dd.render_frames(client, data, todo[1:], camera_name, scene,
                                                  srgb, **kwargs):
                    _write(lambda px, _: sink.write(k, px), pixels, sink.path(k))
                    progress.advance()
            else:
                for k in todo:
                    pixels = render_frame(loaded, k, camera_name, scene, srgb, **kwargs)
                    _write(lambda px, _: sink.write(k, px), pixels, sink.path(k))
                    progress.advance()
    finally:
        if client is not None:
            dd.close(client, cluster)
    if sink.kind == "video":
        _write(lambda *_: sink.finish(frames), None, out)
    seconds = time.perf_counter() - start
    skipped = len(frames) - len(todo)
    click.echo(f"wrote {sink} ({len(frames)} frames, {len(todo)} rendered"
               + (f", {skipped} already done" if skipped else "")
               + f", {kwargs['width']}x{kwargs['height']}) in {seconds:.2f} s"
               + (f" ({len(todo) / seconds:.2f} frames/s)" if todo else ""))


# every option of `render` (but its output and --frame) is an option of `animate` too
animate.params.extend(p for p in render.params
                      if p.name not in ("scene", "output", "frame", "workers", "scheduler"))
