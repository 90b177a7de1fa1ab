"""Render every scene in examples/ into docs/images/gallery/ and write docs/gallery.md.

    python scripts/gallery.py                 # all examples
    python scripts/gallery.py bunny teapot    # only these (gallery.md is rewritten all the same)

This is what a maintainer runs to refresh the gallery after changing an example (or the
renderer). Each example is rendered through its default camera (the first in the file).
What is rendered is one table, VARIANTS: an example listed there with several variants
(a label and the options of `lx.render`, e.g. the shading mode, or the ray tracer) is
rendered once per variant into a labelled strip of 320 x 240 panels; one with a single
variant is one 480 x 360 picture with those options (its label, if any, becomes a
caption line under it); any other example is one 480 x 360 picture, rasterized with
Phong shading. docs/gallery.md shows each picture above the `luxel render` commands that
make its panels and the scene file's text. The PNGs are written atomically
(`luxel.image.save_image`).

The data-backed examples (bunny, teapot, Spot the cow) read small models that ship with
luxel (`file: luxel:NAME`, luxel.data), so they render from any clone. An example that
reads a large model from ../shared/data (by a path relative to the scene file) stops the
script with the scene file's own error when that folder is missing.
"""

import argparse
import os
import re
import sys
import tempfile
import time
from pathlib import Path

import luxel as lx
from luxel.demo import compose_strip
from luxel.image import save_image

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
IMAGES = ROOT / "docs" / "images" / "gallery"
PAGE = ROOT / "docs" / "gallery.md"

WIDTH, HEIGHT = 480, 360                 # a single picture
PANEL_WIDTH, PANEL_HEIGHT = 320, 240     # each panel of a strip

RAY = dict(renderer="raytrace", samples=4)          # the ray tracer, 2 x 2 samples a pixel

#: example -> [(label, options of lx.render)]: several variants make a labelled strip, one
#: variant a single picture (its label, if any, a caption line under it). Examples not
#: listed are one picture with the defaults (rasterized, Phong shading).
VARIANTS = {
    "shading_modes": [("flat", dict(shading="flat")), ("Gouraud", dict(shading="gouraud")),
                      ("Phong", dict(shading="phong"))],
    "textured_cow": [("rasterized", {}), ("ray traced", RAY)],
    "texture_filters": [("left to right: nearest | bilinear | trilinear", {})],
    "bunny_shadows": [("rasterized, no shadows", {}),
                      ("rasterized, shadow maps", dict(shadows=True, samples=4)),
                      ("ray traced, shadow rays", RAY)],
    "multisampling": [("1 sample", {}), ("4x MSAA", dict(samples=4)),
                      ("16x MSAA", dict(samples=16))],
    "wireframe": [("Gouraud + edges", dict(shading="gouraud", edges=True)),
                  ("Phong + edges", dict(shading="phong", edges=True)),
                  ("wireframe", dict(shading="wireframe"))],
    "mirror_sphere": [("rasterized", {}), ("ray traced, max depth 1", dict(RAY, max_depth=1)),
                      ("ray traced, max depth 5", RAY)],
    "glass_sphere": [("rasterized", {}), ("ray traced", RAY),
                     ("ray traced, Fresnel (Schlick)", dict(RAY, fresnel=True))],
    "orbit": [(f"frame {k}", dict(frame=k)) for k in (0, 16, 32, 48)],
    "infinite_floor": [("rasterized", {}), ("ray traced", RAY)],
    "glass_box": [("ray traced, max depth 1", dict(RAY, max_depth=1)),
                  ("ray traced, max depth 5", RAY)],
}
#: The line under a strip (after "examples/NAME.yaml · ").
CAPTIONS = {
    "shading_modes": "the same scene under each shading mode",
    "textured_cow": "an image texture, rasterized and ray traced",
    "texture_filters": "one checker texture, three texture_filter settings",
    "bunny_shadows": "no shadows, shadow maps (rasterized) and shadow rays (ray traced)",
    "multisampling": "a crop rendered at 80 x 60, enlarged 4x pixel by pixel",
    "wireframe": "a coarse sphere's triangles over Gouraud and Phong shading, and alone",
    "mirror_sphere": "the same scene rasterized and ray traced",
    "glass_sphere": "the same scene rasterized and ray traced",
    "orbit": "frames of the animation: the camera orbits, the light sweeps, the ring turns",
    "infinite_floor": "an infinite plane: the rasterizer's quad over the view, the ray "
                      "tracer's exact plane and checker",
    "glass_box": "an exact box: total internal reflection needs the deeper bounces",
}
#: Examples whose panels are rendered this many times smaller and enlarged pixel by pixel
#: (nearest neighbour), to show what happens inside pixels.
ZOOM = {"multisampling": 4}
#: Gallery order: these first, then any other example alphabetically.
ORDER = ("shading_modes", "wireframe", "scene_graph", "transforms", "bunny", "teapot",
         "textured_cow", "texture_filters", "multisampling", "bunny_shadows", "mirror_sphere",
         "glass_sphere", "orbit", "infinite_floor", "glass_box")

#: lx.render's options as `luxel render` spells them (the CLI's defaults are render's).
_FLAGS = {"shading": "--shading", "renderer": "--renderer", "samples": "--samples",
          "max_depth": "--max-depth", "frame": "--frame"}


def examples():
    files = sorted(EXAMPLES.glob("*.yaml"))
    rank = {name: i for i, name in enumerate(ORDER)}
    return sorted(files, key=lambda p: (rank.get(p.stem, len(ORDER)), p.stem))


def variants(name):
    """[(label or None, options)] of one example."""
    return VARIANTS.get(name, [(None, {})])


def panel_size(name):
    """The size each panel is rendered at (before ZOOM's enlargement)."""
    width, height = (WIDTH, HEIGHT) if len(variants(name)) == 1 else (PANEL_WIDTH, PANEL_HEIGHT)
    zoom = ZOOM.get(name, 1)
    return width // zoom, height // zoom


def title(text, fallback):
    """The header comment's first line after the file name: '# NAME.yaml — what'."""
    first = text.splitlines()[0] if text else ""
    m = re.match(r"#\s*\S+\s+[—-]+\s+(.*)", first)
    return m.group(1).strip().rstrip(".") if m else fallback


def slug(label):
    """'ray traced, max depth 1' -> 'ray_traced_max_depth_1' (for output file names)."""
    return re.sub(r"[^a-z0-9]+", "_", label.lower().split(":")[-1]).strip("_")


def render_example(path):
    """uint8 (H, W, 3): the picture of one example."""
    loaded = lx.Scene.from_file(path)
    width, height = panel_size(path.stem)
    entries = variants(path.stem)
    panels = []
    for _, options in entries:
        options = dict(options)
        frame = options.pop("frame", None)           # a frame of the file's animation
        scene = loaded if frame is None else loaded.at(frame)
        if not scene.cameras:
            from luxel.cli import auto_camera
            camera = auto_camera(scene)
        else:
            camera = next(iter(scene.cameras.values()))
        zoom = ZOOM.get(path.stem, 1)
        panels.append(lx.render(scene, camera, width, height, **options).to_uint8()
                      .repeat(zoom, axis=0).repeat(zoom, axis=1))
    labels = [label for label, _ in entries]
    if len(panels) == 1 and labels[0] is None:
        return panels[0]
    caption = f"examples/{path.name}"
    if path.stem in CAPTIONS:
        caption += f" · {CAPTIONS[path.stem]}"
    return compose_strip(panels, labels, caption)


def command(path):
    """The `luxel render` command line(s) that make the picture's panel(s)."""
    width, height = panel_size(path.stem)
    entries = variants(path.stem)
    lines = []
    for label, options in entries:
        args = [f"luxel render examples/{path.name}", f"--width {width} --height {height}"]
        for key, value in options.items():
            if key in _FLAGS:
                args.append(f"{_FLAGS[key]} {value}")
            elif key in ("fresnel", "srgb", "edges") and value:
                args.append(f"--{key}")
            elif key == "shadows":
                args.append("--shadows" if value else "--no-shadows")
            elif key == "cull_backfaces" and not value:
                args.append("--no-cull")
            else:
                raise ValueError(f"gallery: no luxel render option for {key}={value!r}")
        out = path.stem if len(entries) == 1 else f"{path.stem}_{slug(label)}"
        lines.append(" ".join(args + [f"-o {out}.png"]))
    return "\n".join(lines)


def page(files):
    lines = [
        "# Gallery",
        "",
        "<!-- Generated by scripts/gallery.py: do not edit by hand. -->",
        "",
        "Every scene file in [`examples/`](../examples), rendered by luxel. **This page and "
        "the pictures in `docs/images/gallery/` are generated**: after changing an example "
        "(or the renderer), refresh them with",
        "",
        "```bash",
        "python scripts/gallery.py",
        "```",
        "",
        f"Each picture is {WIDTH} x {HEIGHT}, through the file's default camera (the first "
        "one listed), rasterized with Phong shading unless its entry says otherwise. A scene "
        "file does not choose how it is rendered — the shading mode, the renderer, the ray "
        "tracer's samples and depth are options of `luxel render` — so some examples are "
        f"rendered several ways into one labelled strip of {PANEL_WIDTH} x {PANEL_HEIGHT} "
        "panels: `shading_modes.yaml` once per shading mode, and the ray-tracing examples "
        "rasterized and ray traced (`--renderer raytrace`, 4 samples a pixel) side by side. "
        "Under each picture are the commands that render its panels. The bunny, the teapot "
        "and Spot the cow are small models that ship with luxel (`luxel.data`), named "
        "`file: luxel:NAME` in the scene files, so every example renders from a clone "
        "anywhere or an installed wheel.",
        "",
        "The scene file format is described in the docstring of "
        "[`luxel/scene/files.py`](../src/luxel/scene/files.py); `luxel info FILE` prints "
        "what a file holds.",
        "",
    ]
    lines += [f"- [{title(p.read_text(encoding='utf-8'), p.stem)}](#{p.stem.replace('_', '-')})"
              f" — `examples/{p.name}`" for p in files]
    lines.append("")
    for p in files:
        text = p.read_text(encoding="utf-8")
        lines += [
            f'<a id="{p.stem.replace("_", "-")}"></a>',
            f"## {p.stem}: {title(text, p.stem)}",
            "",
            f"![{p.stem}](images/gallery/{p.stem}.png)",
            "",
            "```bash",
            command(p),
            "```",
            "",
            f"`examples/{p.name}`:",
            "",
            "```yaml",
            text.rstrip("\n"),
            "```",
            "",
        ]
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="example names (file stems) to render; "
                        "default: all")
    args = parser.parse_args(argv)
    files = examples()
    known = {p.stem for p in files}
    unknown = [n for n in args.names if n not in known]
    if unknown:
        parser.error(f"unknown example(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
    stale = sorted(set(VARIANTS) - known)
    if stale:
        sys.exit(f"gallery: VARIANTS lists {', '.join(stale)}, which examples/ does not have")
    IMAGES.mkdir(parents=True, exist_ok=True)
    begin = time.perf_counter()
    for p in files:
        if args.names and p.stem not in args.names:
            continue
        start = time.perf_counter()
        try:
            pixels = render_example(p)
        except lx.LuxelError as exc:
            sys.exit(f"gallery: {exc}")
        out = IMAGES / f"{p.stem}.png"
        save_image(pixels, out)
        h, w = pixels.shape[:2]
        print(f"wrote {out.relative_to(ROOT)} ({w}x{h}, {out.stat().st_size // 1024} KiB) "
              f"in {time.perf_counter() - start:.2f} s")
    fd, tmp = tempfile.mkstemp(prefix=".gallery.md.", suffix=".tmp", dir=PAGE.parent)
    with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(page(files))
    os.chmod(tmp, 0o644)
    os.replace(tmp, PAGE)
    print(f"wrote {PAGE.relative_to(ROOT)} ({len(files)} examples) "
          f"in {time.perf_counter() - begin:.1f} s in all")


if __name__ == "__main__":
    main()
