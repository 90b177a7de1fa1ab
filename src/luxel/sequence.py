"""Where ``luxel animate`` puts its frames: a folder, a file-name pattern, or a video.

    frames/               a folder of 0000.png, 0001.png, ... (made if missing)
    shots/take_%04d.png   a printf pattern (%d, %04d): one file per frame, any image format
    orbit.mp4             H.264 through imageio-ffmpeg (which ships its own ffmpeg)
    orbit.gif             an animated GIF (Pillow), looping

Frames are numbered by their frame in the animation (``--frames 10:20`` writes 0010..0019).
Every frame file is written atomically (image.save_image: a temporary file, then a
rename), so a frame file that exists is complete, and a run that is interrupted and
started again renders only the frames missing. A video's frames go to a folder beside
it, ``.NAME.frames/``, and the video is encoded from them at the end into a temporary file
renamed over NAME; the folder is then removed. A small manifest in the frames' folder
records the scene file's contents and the render options: frames left by a run of
another scene or other options are rendered again, not reused.
"""

import hashlib
import json
import os
import re
import shutil
from pathlib import Path

import numpy as np

from .errors import LuxelError
from .atomic import atomic_path, atomic_write
from .image import image_format, save_image

VIDEO_FORMATS = (".mp4", ".gif")
_PATTERN = re.compile(r"%0?(\d*)d")


class FrameSink:
    """The frames of one ``luxel animate`` output ``out`` (see the module docstring);
    LuxelError at construction for an OUT that is none of the four kinds."""

    def __init__(self, out, fps):
        self.out, self.fps = Path(out), fps
        text = os.fspath(out)
        suffix = self.out.suffix.lower()
        holes = _PATTERN.findall(self.out.name)
        if suffix in VIDEO_FORMATS and not holes:
            self.kind = "video"
            self.folder = self.out.parent / f".{self.out.name}.frames"
            self.pattern = "%04d.png"
            parent = self.out.parent
        elif holes:
            if len(holes) > 1 or "%" in _PATTERN.sub("", self.out.name):
                raise LuxelError(f"{out}: a frame pattern has one %d (or %04d), and no other %")
            if not suffix or image_format(suffix) is None:
                raise LuxelError(f"{out}: a frame pattern needs an image extension (.png, "
                                 f".jpg, ...), got {suffix or 'none'}")
            self.kind, self.folder, self.pattern = "pattern", self.out.parent, self.out.name
            parent = self.folder
        elif not self.out.suffix or text.endswith(("/", os.sep)) or self.out.is_dir():
            self.kind, self.folder, self.pattern = "folder", self.out, "%04d.png"
            parent = self.out.parent
        else:
            raise LuxelError(f"{out}: OUT must be a folder (frames/), an .mp4 or .gif file, or "
                             f"a frame pattern such as frames/%04d.png")
        parent = parent if str(parent) else Path(".")
        if not parent.is_dir():
            raise LuxelError(f"{out}: folder {parent} does not exist")
        if not os.access(parent, os.W_OK):
            raise LuxelError(f"{out}: folder {parent} is not writable")
        if self.kind == "video" and self.out.is_dir():
            raise LuxelError(f"{out}: is a folder, not a video file name")
        if self.folder.exists() and not self.folder.is_dir():
            raise LuxelError(f"{out}: {self.folder} exists and is not a folder")
        self.manifest = self.folder / (".luxel-animate.json" if self.kind != "pattern" else
                                       f".{_PATTERN.sub('N', self.pattern)}.luxel-animate.json")

    def path(self, frame):
        """The file of frame ``frame``."""
        return self.folder / (self.pattern % frame)

    def start(self, scene_file, options):
        """Make the frames' folder and return the set of frames already complete: those
        whose file exists, when the manifest says they were made from the same scene file
        contents and ``options`` (a JSON-able dict); otherwise none, and a new manifest."""
        self.folder.mkdir(exist_ok=True)
        digest = hashlib.sha256(Path(scene_file).read_bytes()).hexdigest()
        record = {"scene": digest, "options": options}
        try:
            same = json.loads(self.manifest.read_text()) == record
        except (OSError, ValueError):
            same = False
        if not same:
            text = (json.dumps(record, sort_keys=True) + "\n").encode()
            atomic_write(self.manifest, lambda fh: fh.write(text))
            return set()
        pattern = re.compile("^" + re.escape(self.pattern).replace(
            re.escape(_PATTERN.search(self.pattern).group(0)), r"(\d+)") + "$")
        done = set()
        for entry in os.listdir(self.folder):
            m = pattern.match(entry)
            if m and self.path(int(m.group(1))).name == entry:
                done.add(int(m.group(1)))
        return done

    def write(self, frame, pixels):
        """Frame ``frame``'s uint8 (H, W, 3) pixels, atomically."""
        save_image(pixels, self.path(frame))

    def finish(self, frames):
        """After every frame in ``frames`` is written: for a video, encode them in order into
        a temporary file, rename it over OUT and remove the frames' folder."""
        if self.kind != "video":
            return
        with atomic_path(self.out, suffix=self.out.suffix) as tmp:
            images = (_read(self.path(k)) for k in frames)
            if self.out.suffix.lower() == ".gif":
                _write_gif(tmp, images, self.fps)
            else:
                _write_mp4(tmp, images, self.fps)
        shutil.rmtree(self.folder, ignore_errors=True)

    def __str__(self):
        return os.fspath(self.out)


def _read(path):
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def _write_gif(path, images, fps):
    from PIL import Image

    first = Image.fromarray(next(images))
    # GIF delays are whole hundredths of a second: the nearest to 1/fps, at least 2.
    first.save(path, format="GIF", save_all=True, loop=0, optimize=False,
               duration=max(20, 10 * round(100 / fps)),
               append_images=(Image.fromarray(im) for im in images))


def _write_mp4(path, images, fps):
    import imageio.v2 as imageio

    # yuv420p (what players expect) needs even sizes: macro_block_size=2 pads odd ones.
    with imageio.get_writer(path, format="FFMPEG", mode="I", fps=fps, codec="libx264",
                            pixelformat="yuv420p", macro_block_size=2, quality=8,
                            ffmpeg_log_level="error") as writer:
        for im in images:
            writer.append_data(im)

