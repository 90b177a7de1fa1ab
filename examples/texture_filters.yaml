# texture_filters.yaml — nearest, bilinear and trilinear texture filtering side by side (SPEC §5).
#
# What it teaches: three strips of one checkered floor run away from the camera to the
# horizon. They share one checker texture and differ only in the material's
# `texture_filter` — left to right nearest, bilinear, trilinear — so the picture is a
# direct comparison of the three (OpenGL's GL_NEAREST, GL_LINEAR and
# GL_LINEAR_MIPMAP_LINEAR):
#   - Tiling with `uv_scale`: the plane's (u, v) run over [0, 1] once; `uv_scale:
#     [1, 1250]` with the default `texture_wrap: repeat` repeats the 8 x 8 checker once
#     across each 4-unit strip and 1250 times along its 5000 units: squares of 0.5.
#   - Nearest takes one texel per pixel. Far off, many squares fall in one pixel and
#     the texel it happens to hit is a matter of chance: the checks break up into
#     moiré bands and speckle (which would shimmer if the camera moved).
#   - Bilinear blends the four texels around the sample: near squares get soft edges,
#     but far off it is still one sample of a pattern finer than the pixels, and the
#     moiré stays.
#   - Trilinear reads the mipmap level whose texels are about one pixel (the level of
#     detail from the screen-space derivatives of u, v) and blends two levels. Where the
#     squares become smaller than a pixel it averages them: the floor converges to an
#     even grey towards the horizon, which is the right answer. Along the floor the
#     squares shrink much faster in depth than across, and the level follows the larger
#     of the two, so trilinear blurs a little early: the price of isotropic filtering.
#   - The camera: high up and looking far with a narrow field of view (a telephoto), so
#     that the three strips stay side by side and wide enough to compare far off. One
#     directional light lights every point of the floor alike, so the filter is the
#     only difference between the strips.
# A scene file cannot hold labels; scripts/gallery.py names the strips in a caption.
# Render it rasterized: the ray tracer has no screen-space derivatives of u, v, so it
# reads every texture from the full-size level (its trilinear is bilinear).
#
#     luxel render examples/texture_filters.yaml -o texture_filters.png
camera:
  eye: [0, 7.5, 0]
  target: [0, 0, -57]
  fovy_degrees: 20
  near: 2
  far: 6000
ambient: 0.15
background: [0.55, 0.66, 0.8]
lights:
  - {type: directional, direction: [0.2, -1, -0.4], intensity: 0.9}
textures:
  checks: {checker: {squares: 8, colors: [[0.95, 0.95, 0.92], [0.08, 0.08, 0.1]], texels_per_square: 8}}
materials:
  nearest: {diffuse: 1, specular: 0, texture: checks, uv_scale: [1, 1250], texture_filter: nearest}
  bilinear: {diffuse: 1, specular: 0, texture: checks, uv_scale: [1, 1250], texture_filter: bilinear}
  trilinear: {diffuse: 1, specular: 0, texture: checks, uv_scale: [1, 1250], texture_filter: trilinear}
  divider: {diffuse: [0.75, 0.2, 0.12], specular: 0}
  ground: {diffuse: [0.2, 0.22, 0.2], specular: 0}
meshes:
  strip: {primitive: plane, width: 4, depth: 5000}          # u across, v along the strip
  divider: {primitive: plane, width: 0.16, depth: 5000}
  ground: {primitive: plane, width: 12000, depth: 12000}
nodes:
  # The strips run from z = -20 (just below the bottom of the picture) to z = -5020.
  - {name: nearest, mesh: strip, material: nearest, transforms: [translate: [-4.16, 0, -2520]]}
  - {name: bilinear, mesh: strip, material: bilinear, transforms: [translate: [0, 0, -2520]]}
  - {name: trilinear, mesh: strip, material: trilinear, transforms: [translate: [4.16, 0, -2520]]}
  # Thin red dividers between the strips, and a dark ground around them.
  - {name: divider_left, mesh: divider, material: divider, transforms: [translate: [-2.08, 0, -2520]]}
  - {name: divider_right, mesh: divider, material: divider, transforms: [translate: [2.08, 0, -2520]]}
  - {name: ground, mesh: ground, material: ground, transforms: [translate: [0, -0.05, 0]]}
