"""luxel side by side with its peers, on the same scenes, sizes and thread counts.

    python -m benchmarks                       # everything; writes benchmarks/RESULTS.md
    python -m benchmarks --quick               # about a minute: small sizes, 3 repetitions
    python -m benchmarks --cases raster primary --images /tmp/cmp

Cases (a peer that is not installed is reported at the start and its side skipped):
  raster    per-pixel Phong, one point light, z-buffer: luxel vs Mesa llvmpipe (moderngl,
            GLSL 330 computing luxel's eq. (26)); luxel's flat and Gouraud beside them; 4x
            MSAA in both (llvmpipe's resolved by glBlitFramebuffer); the light shadowed by
            luxel's cube shadow map beside the unshadowed frame.
  framed    the same Phong, on the views users make: the bunny and the dragon framed to cover
            about 15 % and 50 % of the frame, back faces culled and not, one point light and
            four; luxel timed as lx.render(...).to_uint8(), llvmpipe read back as RGB8; and
            Frame.to_uint8 alone at 1920x1080.
  raytrace  Whitted ray tracing, a glass and a mirror sphere over a checkerboard, 1 sample
            per pixel, depth 5, shadows, and a glass cube showing total internal
            reflection over an infinite floor at 640x480: luxel vs POV-Ray 3.7.
  primary   the dragon's primary rays: luxel's ray tracer (depth 0, no shadows) vs Embree.
  startup   `luxel render` of a small scene in a fresh process (warm and cold Numba cache)
            vs POV-Ray's whole process on the same scene.
  memory    peak RSS of a fresh process rendering the dragon at 1920x1080 (Phong).
  compile   each renderer's first render in a fresh process on a fresh Numba cache: what
            each kernel costs to compile, in CPU seconds (benchmarks/compile.py).

Timing: every side is warmed up first, then the sides alternate (A B C, B C A, C A B, ...:
each turn starts one side later) for N repetitions (7, or 3 with --quick; 3x as many for
the raster frames, which take milliseconds) and the median is reported. Images are compared in
uint8: the mean absolute difference (over channels and pixels) and the fraction of pixels
with some channel more than 3/255 apart. Not a test: numbers depend on the machine.
"""

import argparse
import datetime
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

import luxel as lx
from luxel import transforms as T

from .peers import INSTALL, WHAT, status
from .raster import COVERAGES, DATA, WHERE, camera_for, framed_camera, lit, scene_with

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
CASES = ("raster", "framed", "raytrace", "primary", "startup", "memory", "compile")
QUICK_CASES = ("raster", "raytrace", "startup")
THREADS = 2
RASTER_REPEATS = 3  # the raster case takes 3x the repetitions: its frames are milliseconds
WARN_LEVELS = 2.0  # mean abs difference (uint8 levels) above which the images "disagree"


# ---------------------------------------------------------------- measuring helpers

def alternate(sides, repeats):
    """Call each side once (warm-up), then all of them in turn ``repeats`` times, the turn
    starting one side later each time, so that no side always follows the same one (a
    side that runs after another program's frame finds its threads asleep and the caches
    cold: on this machine that adds 10-25 % to a short frame).
    sides: {name: fn() -> (result, seconds)}. Returns {name: (last result, median ms)}."""
    last = {name: fn()[0] for name, fn in sides.items()}
    times = {name: [] for name in sides}
    names = list(sides)
    for r in range(repeats):
        for name in names[r % len(names):] + names[:r % len(names)]:
            last[name], seconds = sides[name]()
            times[name].append(seconds * 1000.0)
    return {name: (last[name], statistics.median(times[name])) for name in sides}


def timed(fn, *args, **kwargs):
    t = time.perf_counter()
    result = fn(*args, **kwargs)
    return result, time.perf_counter() - t


def erode(mask):
    """A 1-pixel erosion (4-neighbourhood) of a boolean mask: drops the silhouette pixels."""
    p = np.pad(mask, 1)
    return mask & p[:-2, 1:-1] & p[2:, 1:-1] & p[1:-1, :-2] & p[1:-1, 2:]


def compare(a, b, mask=None):
    """(mean |a − b| in uint8 levels, fraction of pixels with a channel > 3 levels apart,
    largest difference)."""
    d = np.abs(a.astype(np.int16) - b.astype(np.int16))
    if mask is not None:
        d = d[mask]
    if d.size == 0:
        return float("nan"), float("nan"), 0
    return float(d.mean()), float((d.max(axis=-1) > 3).mean()), int(d.max())


def agreement_text(mad, frac, largest):
    return f"mad {mad:.3f}, >3/255: {100 * frac:.2f} %, max {largest}"


def save_pair(folder, name, a, b):
    """luxel | peer | 8 x difference, side by side, as one PNG (when --images is given)."""
    if folder is None:
        return
    from PIL import Image
    d = np.clip(np.abs(a.astype(np.int16) - b.astype(np.int16)) * 8, 0, 255).astype(np.uint8)
    Path(folder).mkdir(parents=True, exist_ok=True)
    Image.fromarray(np.hstack([a, b, d])).save(Path(folder) / f"{name}.png")


def ms(x):
    return "—" if x is None else f"{x:,.1f}"


class Report:
    """The table rows and the extra lines, printed as they come and collected for RESULTS.md."""

    def __init__(self):
        self.rows, self.lines, self.warnings = [], [], []

    def row(self, case, luxel_ms, peer, peer_ms, agreement="", note=""):
        ratio = f"{luxel_ms / peer_ms:.2f}" if luxel_ms and peer_ms else "—"
        self.rows.append((case, ms(luxel_ms), peer, ms(peer_ms), ratio, agreement, note))
        print(f"  {case}: luxel {ms(luxel_ms)} ms | {peer} "
              + (f"{ms(peer_ms)} ms | ratio {ratio}" if peer_ms else "not measured")
              + (f" | {agreement}" if agreement else "") + (f" | {note}" if note else ""),
              flush=True)

    def line(self, text):
        self.lines.append(text)
        print(f"  {text}", flush=True)

    def warn(self, text):
        self.warnings.append(text)
        print(f"  WARNING: {text}", flush=True)

    def check(self, case, peer, mad):
        if not mad <= WARN_LEVELS:
            self.warn(f"{case}: luxel and {peer} disagree by {mad:.1f} levels on average "
                      f"(more than {WARN_LEVELS:g}): the pictures are not the same")

    def table(self):
        head = ("case", "luxel ms", "peer", "peer ms", "ratio luxel/peer", "image agreement", "notes")
        rows = [head, tuple("---" for _ in head)] + self.rows
        widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
        return "\n".join("| " + " | ".join(c.ljust(w) for c, w in zip(r, widths)) + " |"
                         for r in rows)


# ---------------------------------------------------------------- case 1: rasterizer

def load_meshes(names):
    files = {"bunny": "bunny/bun_zipper.ply", "dragon": "dragon/dragon_vrip.ply"}
    meshes = {}
    for name in names:
        if (DATA / files[name]).exists():
            meshes[name] = lx.Mesh.load(DATA / files[name])
        else:
            print(f"  ({DATA / files[name]} not found: {name} skipped; {WHERE})")
    return meshes


def case_raster(report, peers, quick, repeats, images):
    gl_module = peers["llvmpipe"][0]
    sizes = [(640, 480)] if quick else [(1920, 1080), (640, 480)]
    for name, mesh in load_meshes(["bunny"] if quick else ["bunny", "dragon"]).items():
        scene, camera = scene_with(mesh), camera_for(mesh)
        (node,), light = scene.root.children, scene.lights[0]
        gl = gl4 = None
        if gl_module is not None:  # the draw list is the scene in world space: what GL draws
            gl, gl4 = (gl_module.Phong(scene.flatten(), light, node.material, scene.ambient,
                                       scene.background, samples=n) for n in (0, 4))
        for width, height in sizes:
            sides = {m: (lambda m=m: timed(lx.render, scene, camera, width, height, shading=m))
                     for m in ("phong", "flat", "gouraud")}
            sides["msaa4"] = lambda: timed(lx.render, scene, camera, width, height, samples=4)
            sides["shadowed"] = lambda: timed(lx.render, scene, camera, width, height,
                                              shadows=True)
            if gl is not None:
                sides["gl"] = lambda: (lambda r: (r, r[2]))(gl.frame(camera, width, height))
                sides["gl4"] = lambda: (lambda r: (r, r[2]))(gl4.frame(camera, width, height))
            got = alternate(sides, RASTER_REPEATS * repeats)  # short frames: more turns
            frame, luxel_ms = got["phong"]
            note = f"flat {ms(got['flat'][1])}, gouraud {ms(got['gouraud'][1])} ms"
            case = f"raster phong {name} {mesh.triangle_count // 1000}k {width}x{height}"
            msaa_ms, shadow_ms = got["msaa4"][1], got["shadowed"][1]
            msaa_case = f"raster phong 4x MSAA {name} {width}x{height}"
            msaa_note = f"luxel 4x / 1x = {msaa_ms / luxel_ms:.2f}"
            report.row(f"raster phong, point light shadowed (cube map) {name} {width}x{height}",
                       shadow_ms, "luxel unshadowed", luxel_ms, "",
                       f"shadowed / unshadowed = {shadow_ms / luxel_ms:.2f}")
            if gl is None:
                report.row(case, luxel_ms, "llvmpipe (missing)", None, "", note)
                report.row(msaa_case, msaa_ms, "llvmpipe (missing)", None, "", msaa_note)
                continue
            (image, covered, _), gl_ms = got["gl"]
            ours = frame.to_uint8()
            mine = frame.face_id >= 0
            mad, frac, largest = compare(ours, image, erode(mine) & erode(covered))
            cover = int((mine != covered).sum())
            report.row(case, luxel_ms, "llvmpipe", gl_ms,
                       agreement_text(mad, frac, largest) + f", coverage ≠ {cover} px", note)
            report.check(case, "llvmpipe", mad)
            save_pair(images, f"raster_{name}_{width}x{height}", ours, image)
            (image4, _, _), gl4_ms = got["gl4"]
            ours4 = got["msaa4"][0].to_uint8()
            near = float((np.abs(ours4.astype(np.int16) - image4).max(axis=-1) <= 2).mean())
            report.row(msaa_case, msaa_ms, "llvmpipe 4x MSAA", gl4_ms,
                       f"{100 * near:.2f} % of pixels within 2/255",
                       msaa_note + f"; llvmpipe 4x / 1x = {gl4_ms / gl_ms:.2f}")
            save_pair(images, f"raster_msaa4_{name}_{width}x{height}", ours4, image4)
        if gl is not None:
            gl.release()
            gl4.release()


# ---------------------------------------------------------------- case 1b: framed raster

def case_framed(report, peers, quick, repeats, images):
    """The views users make (issue 21): each mesh framed to cover about 15 % and 50 % of the
    frame, culled and not, one point light and four; luxel timed as render + to_uint8,
    llvmpipe's frame read back as RGB8."""
    gl_module = peers["llvmpipe"][0]
    sizes = [(640, 480)] if quick else [(1920, 1080), (640, 480)]
    conversion_line(report, repeats)
    for name, mesh in load_meshes(["bunny"] if quick else ["bunny", "dragon"]).items():
        for n_lights in (1, 4):
            scene = lit(scene_with(mesh), mesh, n_lights)
            cameras = {(w, h, c): framed_camera(scene, mesh, c, w / h)
                       for w, h in sizes for c in COVERAGES}
            for cull in (True, False):
                gl = None
                if gl_module is not None:
                    (node,) = scene.root.children
                    gl = gl_module.Phong(scene.flatten(), scene.lights, node.material,
                                         scene.ambient, scene.background, cull=cull)
                for width, height in sizes:
                    for coverage in COVERAGES:
                        camera = cameras[width, height, coverage]
                        def luxel():
                            frame = lx.render(scene, camera, width, height,
                                              cull_backfaces=cull)
                            return (frame, frame.to_uint8())
                        sides = {"luxel": lambda: timed(luxel)}
                        if gl is not None:
                            sides["gl"] = lambda: (lambda r: (r, r[2]))(
                                gl.frame(camera, width, height, components=3))
                        got = alternate(sides, RASTER_REPEATS * repeats)
                        (frame, ours), luxel_ms = got["luxel"]
                        mine = frame.face_id >= 0
                        case = (f"raster framed {name} {width}x{height}, "
                                f"{100 * mine.mean():.0f} % covered, "
                                f"{'culled' if cull else 'no culling'}, "
                                f"{n_lights} light{'s' if n_lights > 1 else ''}")
                        note = "luxel: render + to_uint8; llvmpipe: read back as RGB8"
                        if gl is None:
                            report.row(case, luxel_ms, "llvmpipe (missing)", None, "", note)
                            continue
                        (image, _, _), gl_ms = got["gl"]
                        mad, frac, largest = compare(ours, image, erode(mine))
                        report.row(case, luxel_ms, "llvmpipe RGB8", gl_ms,
                                   agreement_text(mad, frac, largest), note)
                        report.check(case, "llvmpipe", mad)
                        save_pair(images, f"framed_{name}_{width}x{height}_{coverage:.2f}_"
                                          f"{'cull' if cull else 'nocull'}_{n_lights}", ours,
                                  image)
                if gl is not None:
                    gl.release()


def conversion_line(report, repeats):
    """Frame.to_uint8 at 1920x1080, linear and sRGB (a saved image's conversion)."""
    frame = lx.render(lx.Scene(), lx.Camera((0, 0, 5), (0, 0, 0)), 1920, 1080)
    frame.color[...] = np.random.default_rng(1).random(frame.color.shape, np.float32)
    got = alternate({"linear": lambda: timed(frame.to_uint8),
                     "srgb": lambda: timed(frame.to_uint8, srgb=True)}, 3 * repeats)
    report.line(f"Frame.to_uint8() at 1920x1080: {got['linear'][1]:.2f} ms linear, "
                f"{got['srgb'][1]:.2f} ms sRGB (medians of {3 * repeats}, taking turns)")


# ---------------------------------------------------------------- case 2: ray tracer

def _board(scene, colors):
    """A 40 x 40 checkerboard, 1 unit per square, at y = 0. Nearest texels: POV-Ray's checker
    pattern has hard edges (luxel's default filter would blur them by a texel)."""
    board = lx.Texture.checker(squares=2, colors=colors, texels_per_square=1)
    scene.add(lx.primitives.plane(width=40, depth=40),
              lx.Material(diffuse=1, specular=0.1, shininess=16, texture=board,
                          texture_filter="nearest", uv_scale=(20, 20)), name="board")


def _lights(scene, key, fill):
    scene.add_light(lx.PointLight(position=(-5, 8, 6), intensity=key, d0=1))
    scene.add_light(lx.PointLight(position=(6, 4, 2), intensity=fill, d0=1))


def glass_scene():
    """A glass ball (kt 0.9, ior 1.5, a little kr) over a checkerboard, a box and a pillar
    behind it, two point lights with the notes' 1/(d + d0)."""
    scene = lx.Scene(ambient=(0.12,) * 3, background=(0.42, 0.55, 0.72))
    _board(scene, ((0.92, 0.9, 0.85), (0.16, 0.2, 0.3)))
    scene.add(lx.primitives.sphere(radius=1.2, slices=64, stacks=32),
              lx.Material(diffuse=0, specular=0.6, shininess=200, transparency=0.9,
                          reflectivity=0.08, ior=1.5), transform=T.translate(0, 1.2, 0))
    scene.add(lx.primitives.cube(size=0.9), lx.Material(diffuse=(0.85, 0.14, 0.1), specular=0.5,
                                                        shininess=60),
              transform=T.translate(-1.6, 0.45, -2.6) @ T.rotate_y(np.radians(20)))
    scene.add(lx.primitives.cylinder(radius=0.35, height=1.6, slices=48),
              lx.Material(diffuse=(0.9, 0.65, 0.15), specular=0.6, shininess=80),
              transform=T.translate(1.5, 0.8, -2.2))
    _lights(scene, (11, 10.5, 9.5), (2.5, 2.8, 3.5))
    camera = lx.Camera(eye=(0, 2.6, 7.2), target=(0, 0.9, 0), fovy=np.radians(34), near=0.5,
                       far=200)
    return scene, camera


def mirror_scene():
    """A mirror ball (kr 0.9) and a small chrome ball over a checkerboard among a box, a
    cone and a ring, two point lights with the notes' 1/(d + d0)."""
    scene = lx.Scene(ambient=(0.12,) * 3, background=(0.32, 0.38, 0.5))
    _board(scene, ((0.85, 0.85, 0.82), (0.22, 0.22, 0.25)))
    scene.add(lx.primitives.sphere(radius=1.3, slices=64, stacks=32),
              lx.Material(diffuse=0.05, specular=0.8, shininess=150, reflectivity=0.9),
              transform=T.translate(0, 1.3, 0))
    scene.add(lx.primitives.sphere(radius=0.55, slices=48, stacks=24),
              lx.Material(diffuse=(0.1, 0.1, 0.12), specular=0.8, shininess=120,
                          reflectivity=0.7), transform=T.translate(2.1, 0.55, 1.2))
    scene.add(lx.primitives.cube(size=0.9), lx.Material(diffuse=(0.85, 0.14, 0.1), specular=0.5,
                                                        shininess=60),
              transform=T.translate(-2.2, 0.45, 0.9) @ T.rotate_y(np.radians(30)))
    scene.add(lx.primitives.cone(radius=0.55, height=1.4, slices=48),
              lx.Material(diffuse=(0.15, 0.3, 0.9), specular=0.5, shininess=60),
              transform=T.translate(-2.7, 0.7, -1.5))
    scene.add(lx.primitives.torus(major_radius=0.6, minor_radius=0.2),
              lx.Material(diffuse=(0.9, 0.65, 0.15), specular=0.6, shininess=80),
              transform=T.translate(2.2, 0.8, -2.2) @ T.rotate_x(np.radians(90)))
    _lights(scene, (10, 9.4, 8.4), (2.6, 3.0, 4.0))
    camera = lx.Camera(eye=(0.5, 3.3, 7.2), target=(0, 0.95, 0), fovy=np.radians(36), near=0.5,
                       far=200)
    return scene, camera


def glass_cube_scene():
    """A glass box (kt 0.9, ior 1.5) turned about y and tipped towards the camera over an
    infinite checkered floor, one point light: seen through its top, the rays meet the
    sides beyond the critical angle and are mirrored inside (total internal reflection)."""
    scene = lx.Scene(ambient=(0.1,) * 3, background=(0.4, 0.5, 0.7))
    board = lx.Texture.checker(squares=2, colors=((0.9, 0.88, 0.8), (0.15, 0.18, 0.3)),
                               texels_per_square=1)
    scene.add(lx.primitives.infinite_plane(),
              lx.Material(diffuse=1, specular=0.2, shininess=20, texture=board,
                          texture_filter="nearest", uv_scale=(0.5, 0.5)), name="floor")
    scene.add(lx.primitives.cube(size=1.6),
              lx.Material(diffuse=0, specular=0.6, shininess=150, transparency=0.9, ior=1.5),
              transform=T.translate(0, 1.1, 0) @ T.rotate_x(np.radians(20))
              @ T.rotate_y(np.radians(35)))
    scene.add_light(lx.PointLight(position=(-3, 7, 4), intensity=(9, 9, 9), d0=1))
    camera = lx.Camera(eye=(0.3, 3.4, 5.5), target=(0, 0.9, 0), fovy=np.radians(40), near=0.1,
                       far=1e7)
    return scene, camera


def luxel_process(args, env=None):
    """Wall seconds of `python -m luxel ARGS` in a fresh process."""
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "luxel", *map(str, args)], check=True, env=env,
                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    return time.perf_counter() - t


def case_raytrace(report, peers, quick, repeats, images):
    pov = peers["povray"][0]
    size = (640, 360) if quick else (1920, 1080)
    options = dict(renderer="raytrace", max_depth=5, samples=1, shadows=True)
    for name, make, (width, height) in (("glass sphere", glass_scene, size),
                                        ("mirror sphere", mirror_scene, size),
                                        ("glass cube", glass_cube_scene, (640, 480))):
        scene, camera = make()
        sides = {"luxel": lambda: timed(lx.render, scene, camera, width, height, **options)}
        pov_walls = []  # POV-Ray's whole process, each repetition
        if pov is not None:
            text = pov.scene_to_pov(scene, camera, width, height, max_depth=5)

            def pov_side():
                image, trace_seconds, wall = pov.render(text, width, height, THREADS)
                pov_walls.append(wall)
                return image, trace_seconds
            sides["pov"] = pov_side
        got = alternate(sides, repeats)
        frame, luxel_ms = got["luxel"]
        ours = frame.to_uint8()
        with tempfile.TemporaryDirectory() as folder:  # the whole luxel process on the YAML
            scene.cameras["main"] = camera
            scene.to_file(Path(folder) / "scene.yaml")
            out = Path(folder) / "out.png"
            walls = [luxel_process(["render", Path(folder) / "scene.yaml", "--renderer",
                                    "raytrace", "--max-depth", 5, "--width", width, "--height",
                                    height, "-o", out]) for _ in range(1 if quick else 3)]
            from PIL import Image
            same = np.array_equal(np.asarray(Image.open(out).convert("RGB")), ours)
        note = (f"whole process: luxel {statistics.median(walls):.2f} s" + ("" if same else
                " (CLI image differs from lx.render's!)"))
        case = f"raytrace {name} {width}x{height}, depth 5, shadows"
        if pov is None:
            report.row(case, luxel_ms, "POV-Ray (missing)", None, "", note)
            continue
        image, pov_ms = got["pov"]
        mad, frac, largest = compare(ours, image)
        report.row(case, luxel_ms, "POV-Ray trace", pov_ms, agreement_text(mad, frac, largest),
                   note + f", POV-Ray {statistics.median(pov_walls):.2f} s")
        report.check(case, "POV-Ray", mad)
        save_pair(images, f"raytrace_{name.replace(' ', '_')}_{width}x{height}", ours, image)


# ---------------------------------------------------------------- case 3: primary rays

def traced_pixels(scene, camera, width, height):
    """bool (H, W): the pixels whose rays luxel's ray tracer traces (raytrace.pipeline's
    seen tiles; row 0 at the top)."""
    from luxel.raytrace.pipeline import TILE_BITS, cached_geometry, seen_tiles
    seen = seen_tiles(cached_geometry(scene.flatten(), True)[0], camera, width, height)
    rows = (height - 1 - np.arange(height)) >> TILE_BITS   # tile rows count from the bottom
    return seen[rows][:, np.arange(width) >> TILE_BITS].astype(bool)


def case_primary(report, peers, quick, repeats, images):
    embree = peers["embree"][0]
    width, height = (640, 360) if quick else (1920, 1080)
    meshes = load_meshes(["dragon"])
    if not meshes:
        return
    mesh = meshes["dragon"]
    scene, camera = scene_with(mesh), camera_for(mesh)
    rays = width * height
    sides = {"luxel": lambda: timed(lx.render, scene, camera, width, height,
                                    renderer="raytrace", max_depth=0, shadows=False)}
    if embree is not None:
        ray_arrays = embree.primary_rays(camera, width, height)
        tracer = embree.Embree(mesh.positions, mesh.faces, THREADS)
        cpu = []

        def embree_side():
            c = resource.getrusage(resource.RUSAGE_SELF)
            ids, seconds = tracer.trace(*ray_arrays)
            d = resource.getrusage(resource.RUSAGE_SELF)
            cpu.append((d.ru_utime + d.ru_stime - c.ru_utime - c.ru_stime) / seconds)
            return ids, seconds
        sides["embree"] = embree_side
        # Equal work: luxel traces only the pixels of its seen tiles (the others' rays can
        # meet nothing and get the background bit for bit), so Embree is also timed on
        # just those rays.
        traced = traced_pixels(scene, camera, width, height).ravel()
        seen_rays = tuple(np.ascontiguousarray(a[traced]) for a in ray_arrays)
        sides["embree seen"] = lambda: tracer.trace(*seen_rays)
    got = alternate(sides, repeats)
    frame, luxel_ms = got["luxel"]
    case = f"primary rays dragon {mesh.triangle_count // 1000}k {width}x{height}"
    luxel_rate = f"luxel {rays / luxel_ms / 1000:.2f} Mrays/s"
    if embree is None:
        report.row(case, luxel_ms, "Embree (missing)", None, "", luxel_rate)
        return
    ids, embree_ms = got["embree"]
    seen_ms = got["embree seen"][1]
    fid = frame.face_id.ravel()
    hit_differs = float(((fid >= 0) != (ids >= 0)).mean())
    same = float((fid == ids)[ids >= 0].mean())
    report.row(case, luxel_ms, "Embree", embree_ms,
               f"same triangle at {100 * same:.2f} % of hit pixels, hit/miss ≠ "
               f"{100 * hit_differs:.3f} %",
               f"{luxel_rate}, Embree {rays / embree_ms / 1000:.2f} Mrays/s ({THREADS} threads, "
               f"CPU/wall {statistics.median(cpu):.2f}); Embree BVH build "
               f"{tracer.build_seconds:.2f} s")
    report.row(f"{case}, the same rays", luxel_ms, "Embree, seen tiles", seen_ms, "",
               f"luxel traces {100 * traced.mean():.1f} % of the pixels (its seen tiles); "
               f"Embree timed on those {traced.sum():,} rays alone")
    if same < 0.99:
        report.warn(f"{case}: luxel's ray tracer reports a different first triangle than Embree "
                    f"at {100 * (1 - same):.1f} % of the pixels")
    if images is not None:
        save_pair(images, f"primary_dragon_{width}x{height}", frame.to_uint8(),
                  tracer.picture(*ray_arrays, width, height))


# ---------------------------------------------------------------- case 4: start-up

def case_startup(report, peers, quick, repeats, images):
    pov = peers["povray"][0]
    path = ROOT / "examples" / "shading_modes.yaml"
    width, height = 640, 480
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "out.png"
        args = ["render", path, "--width", width, "--height", height, "-o", out]
        # Whole processes, each side in turn (a change in the machine's load then touches all
        # alike); each side's first call warms it up (it compiles only if the cache is cold).
        sides = {"raster": lambda: (None, luxel_process(args)),
                 "raytrace": lambda: (None, luxel_process(args + ["--renderer", "raytrace"]))}
        if pov is not None:
            scene = lx.Scene.from_file(path)
            pov_text = pov.scene_to_pov(scene, next(iter(scene.cameras.values())), width, height)
            sides["povray"] = lambda: (None, pov.render(pov_text, width, height, THREADS)[2])
        seconds = {name: ms / 1000.0 for name, (_, ms) in alternate(sides, repeats).items()}
        text = f"start-up, `luxel render {path.relative_to(ROOT)}` {width}x{height}, fresh process: "
        text += (f"warm Numba cache {seconds['raster']:.2f} s (raster), "
                 f"{seconds['raytrace']:.2f} s (--renderer raytrace)")
        if pov is not None:
            text += f"; POV-Ray whole process on the same scene {seconds['povray']:.2f} s"
        text += f" (medians of {repeats}, taking turns)"
        if not quick:
            cache = Path(folder) / "numba-cache"
            cache.mkdir()
            cold = luxel_process(args, env=dict(os.environ, NUMBA_CACHE_DIR=str(cache)))
            text += f"; cold Numba cache (fresh NUMBA_CACHE_DIR, first run) {cold:.1f} s"
    report.line(text)


# ---------------------------------------------------------------- case 5: memory

MEMORY_CHILD = textwrap.dedent("""
    import sys
    sys.path.insert(0, {root!r})
    import luxel as lx
    from benchmarks.raster import DATA, camera_for, scene_with
    mesh = lx.Mesh.load(DATA / "dragon/dragon_vrip.ply")
    scene, camera = scene_with(mesh), camera_for(mesh)
    if {peer!r} == "load only":
        pass
    elif {peer!r} == "luxel":
        lx.render(scene, camera, 1920, 1080, shading="phong")
    else:
        from benchmarks.peers import llvmpipe
        gl = llvmpipe.Phong(scene.flatten(), scene.lights[0], scene.root.children[0].material,
                            scene.ambient)
        gl.frame(camera, 1920, 1080)
""")

# A wrapper process whose only child is the renderer: RUSAGE_CHILDREN is then that child's.
MEMORY_WRAPPER = ("import resource, subprocess, sys; subprocess.run([sys.executable, '-c', "
                  "sys.argv[1]], check=True); "
                  "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")


def peak_rss_mib(peer):
    code = MEMORY_CHILD.format(root=str(ROOT), peer=peer)
    out = subprocess.run([sys.executable, "-c", MEMORY_WRAPPER, code], check=True,
                         capture_output=True, text=True)
    return int(out.stdout.split()[-1]) / 1024.0  # ru_maxrss is in KiB on Linux


def case_memory(report, peers, quick, repeats, images):
    if not (DATA / "dragon/dragon_vrip.ply").exists():
        print(f"  (memory: {DATA / 'dragon/dragon_vrip.ply'} not found: skipped; {WHERE})")
        return
    text = (f"memory, peak RSS of a fresh process that loads the dragon (luxel's PLY reader) and "
            f"renders it at 1920x1080 (Phong): luxel {peak_rss_mib('luxel'):,.0f} MiB")
    if peers["llvmpipe"][0] is not None:
        text += f"; llvmpipe {peak_rss_mib('llvmpipe'):,.0f} MiB"
    text += f"; loading alone {peak_rss_mib('load only'):,.0f} MiB"
    report.line(text)


# ---------------------------------------------------------------- the machine and the report

# ---------------------------------------------------------------- case 6: compile

def case_compile(report, peers, quick, repeats, images):
    from . import compile as compiles
    for renderer in compiles.FIRST_RUNS:
        report.line(compiles.summary(renderer, compiles.first_run(renderer), 8))


def machine(peers):
    from importlib.metadata import PackageNotFoundError, version

    def pkg(name):
        try:
            return version(name)
        except PackageNotFoundError:
            return "not installed"

    def first(path, key):
        try:
            for line in Path(path).read_text().splitlines():
                if line.startswith(key):
                    return line.split(":" if ":" in line else "=", 1)[1].strip().strip('"')
        except OSError:
            pass
        return "?"

    ram = first("/proc/meminfo", "MemTotal")
    ram = f"{int(ram.split()[0]) / 1024 ** 2:.1f} GiB" if ram != "?" else ram
    import numba
    try:
        commit = subprocess.run(["git", "-C", str(ROOT), "describe", "--always", "--dirty"],
                                capture_output=True, text=True).stdout.strip() or "?"
    except OSError:
        commit = "?"
    return [
        f"CPU: {first('/proc/cpuinfo', 'model name')}, {os.cpu_count()} cores; RAM {ram}",
        f"OS: {first('/etc/os-release', 'PRETTY_NAME')} (Linux {platform.release()}), "
        f"{platform.machine()}",
        f"Python {platform.python_version()}; luxel {lx.__version__} from "
        f"{Path(lx.__file__).parent.parent} (git {commit}); numba "
        f"{pkg('numba')} ({numba.get_num_threads()} threads); numpy {pkg('numpy')}",
        f"moderngl {pkg('moderngl')}; GL: {peers['llvmpipe'][1]} (LP_NUM_THREADS={THREADS})",
        f"POV-Ray: {peers['povray'][1]} (+WT{THREADS})",
        f"Embree: {peers['embree'][1]}",
        "load average (1, 5, 15 min): " + ", ".join(f"{x:.2f}" for x in os.getloadavg()),
    ]


NOTES = """\
How each side is timed and what is known to differ:

- raster: luxel is `lx.render(..., shading=...)` (its scene flatten is cached after the first
  call); llvmpipe's frame is clear + draw + glFinish + glReadPixels of an RGBA8 framebuffer
  (the mesh is uploaded once, untimed). The GLSL computes eq. (26) per pixel in float32
  (luxel: float64). Agreement is measured inside both coverage masks eroded by one pixel;
  "coverage ≠" counts pixels covered by one side only.
- raytrace: luxel's time is `lx.render(..., renderer="raytrace")`; POV-Ray's is its own
  "Trace Time" statistic (parse and bounding excluded); the notes give both whole processes
  (`python -m luxel render scene.yaml --renderer raytrace`, and `povray` writing a PNG).
  Conventions mapped (benchmarks/peers/povray.py): POV-Ray's `angle` is horizontal; its
  world is left-handed, so `right -x*W/H` (with `right x` the picture is mirrored); its
  point light falls off as 2/(1 + d/fade_distance), so fade_distance d0, fade_power 1 and
  colour Ip/(2 d0) is exactly luxel's Ip/(d + d0); max_trace_level is max_depth + 1; its
  diffuse is a scalar, so kd goes into the pigment and ka/kd into `ambient`. Known
  differences: POV-Ray scales ka and kd by (1 − transmit) (luxel does not; the glass here
  has kd = 0), its phong is scalar (luxel's ks is per channel), its checker is a procedural
  pattern (the board uses nearest texels so luxel's has hard edges too), and the analytic
  spheres' silhouettes and the checker edges land on slightly different pixels in float.
- primary: luxel's time is the whole `lx.render` (camera rays, traversal and shading of the
  first hit) with its BVH already built; Embree's is the `run` call alone on precomputed
  float32 rays, returning triangle ids only (no shading). embreex's `run` is a serial loop
  that releases the GIL, so the rays are split in two halves traced on two threads (CPU/wall
  shows how many cores were kept busy). Embree traces every pixel's ray; luxel traces only
  the pixels of the 8x8 tiles its BVH's boxes project onto (`pipeline.seen_tiles`: 19.5 %
  of this frame's pixels; 14.6 % see the dragon) and gives the others the background, as
  the rays it does not trace would (bit for bit, tested), so its Mrays/s counts every
  pixel's ray.
"""


def write_results(report, described, argv):
    env = "".join(f"{k}={os.environ[k]} " for k in ("NUMBA_CACHE_DIR", "NUMBA_NUM_THREADS")
                  if k in os.environ)
    if "--images" in argv:  # where the pictures went is no part of the measurement
        i = argv.index("--images")
        argv = argv[:i] + argv[i + 2:]
    text = [
        "# luxel side by side with its peers",
        "",
        f"Measured {datetime.date.today().isoformat()} with `{env}python -m benchmarks"
        f"{' ' + ' '.join(argv) if argv else ''}` (from the repository root). Regenerate it the "
        "same way; the numbers depend on the machine.",
        "",
        "Machine: " + "; ".join(described) + " (at the start; at the end: "
        + ", ".join(f"{x:.2f}" for x in os.getloadavg()) + ").",
        "",
        f"Same scene, resolution and thread count on both sides ({THREADS} threads: luxel's "
        f"Numba threads, LP_NUM_THREADS={THREADS} for llvmpipe, +WT{THREADS} for POV-Ray, the "
        f"rays split over {THREADS} threads for Embree). Medians of 7 alternating repetitions "
        f"({7 * RASTER_REPEATS} for the raster frames) after a warm-up, each turn starting one "
        "side later. "
        "Image agreement in uint8 levels: mad = mean absolute difference, and the share of "
        "pixels with a channel more than 3 levels apart.",
        "",
        report.table(),
        "",
        *[f"- {line}" for line in report.lines],
        "",
    ]
    if report.warnings:
        text += ["Warnings:", "", *[f"- {w}" for w in report.warnings], ""]
    text += [NOTES]
    (HERE / "RESULTS.md").write_text("\n".join(text))
    print(f"wrote {HERE / 'RESULTS.md'}")


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="about a minute: 640x480 / 640x360, 3 repetitions, "
                             + ", ".join(QUICK_CASES) + " only")
    parser.add_argument("--cases", nargs="+", choices=CASES, help="which cases (default: all)")
    parser.add_argument("--images", metavar="DIR",
                        help="write luxel | peer | 8x difference PNGs there")
    args = parser.parse_args(argv)
    cases = args.cases or (QUICK_CASES if args.quick else CASES)
    repeats = 3 if args.quick else 7

    peers = status()
    print("peers:")
    for name, (module, info) in peers.items():
        if module is None:
            print(f"  {name:<9} MISSING: {WHAT[name]} ({info}); install: {INSTALL[name]}")
        else:
            print(f"  {name:<9} {info}")
    described = machine(peers)
    print("\n".join(described), flush=True)
    if os.getloadavg()[0] > 0.5:
        print(f"WARNING: the 1-minute load average is {os.getloadavg()[0]:.1f}: other processes "
              "are running, so the timings are unreliable (the alternation keeps the comparison "
              "fairer, not exact)", flush=True)

    report = Report()
    for case in cases:
        print(f"{case}:", flush=True)
        globals()[f"case_{case}"](report, peers, args.quick, repeats, args.images)
    print()
    if report.rows:
        print(report.table())
    for line in report.lines:
        print(line)
    for warning in report.warnings:
        print(f"WARNING: {warning}")
    if not args.quick and args.cases is None:
        write_results(report, described, argv)


if __name__ == "__main__":
    main()
