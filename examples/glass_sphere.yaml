# glass_sphere.yaml — a glass ball on a checkerboard: refraction, the ray tracer's classic (SPEC §6).
#
# What it teaches:
#   - The ray tracer's material keys: `transparency` kt = 0.9 sends 90 % of a refracted
#     ray's colour back, `ior: 1.5` (crown glass) bends it by Snell's law, eq. (27):
#     η = 1/1.5 entering the ball and 1.5 leaving it. A little `reflectivity` adds the
#     faint mirror image of the board and the sky that glass has.
#   - kd is 0: glass has no diffuse colour of its own. Seen through it, the board and
#     the red box and gold post behind the ball are turned upside down and swapped left
#     for right (a ball lens); near the rim the rays are bent the most, and the picture
#     behind is squeezed into a thin ring.
#   - `--fresnel`: Schlick's approximation of the Fresnel reflectance moves part of kt
#     over to reflection, little when the ray meets the glass head on, most at grazing
#     angles: the rim turns into a mirror, as real glass does.
#   - The local terms are not scaled down by kt (classic Whitted): ks = 0.6 with
#     shininess 200 leaves the two small, sharp highlights of the lights.
#   - Shadow rays pass through the ball and are multiplied by kt: its shadow is only
#     a little darker than the lit board (real glass would focus the light into a
#     caustic; Whitted ray tracing does not follow light that way).
#   - Rasterized, none of this exists: the ball is black but for its highlights, and
#     casts no shadow. Compare the two:
#
#     luxel render examples/glass_sphere.yaml -o glass_raster.png
#     luxel render examples/glass_sphere.yaml --renderer raytrace --samples 4 -o glass.png
#     luxel render examples/glass_sphere.yaml --renderer raytrace --samples 4 --fresnel -o glass_fresnel.png
camera:
  eye: [0, 2.6, 7.2]
  target: [0, 0.9, 0]
  fovy_degrees: 34
  near: 0.5
  far: 200
ambient: 0.12
background: [0.42, 0.55, 0.72]
lights:
  - {type: point, position: [-5, 8, 6], intensity: [11, 10.5, 9.5], d0: 1}    # key, above left
  - {type: point, position: [6, 4, 2], intensity: [2.5, 2.8, 3.5], d0: 1}     # cool fill, right
textures:
  board: {checker: {squares: 2, colors: [[0.92, 0.9, 0.85], [0.16, 0.2, 0.3]], texels_per_square: 32}}
materials:
  glass: {diffuse: 0, specular: 0.6, shininess: 200, transparency: 0.9, reflectivity: 0.08, ior: 1.5}
  board: {diffuse: 1, specular: 0.1, shininess: 16, texture: board, uv_scale: 20}
  red: {diffuse: [0.85, 0.15, 0.1], specular: 0.4, shininess: 50}
  gold: {diffuse: [0.9, 0.65, 0.15], specular: 0.5, shininess: 60}
meshes:
  ball: {primitive: sphere, radius: 1.2, slices: 64, stacks: 32}
  board: {primitive: plane, width: 40, depth: 40, segments: 40}   # 40 checks a side: 1 unit each
  box: {primitive: cube, size: 1}
  post: {primitive: cylinder, radius: 0.35, height: 1.8, slices: 48}
nodes:
  - {name: board, mesh: board, material: board}
  - {name: glass_ball, mesh: ball, material: glass, transforms: [translate: [0, 1.2, 0]]}
  # Behind the ball, to be seen through it: swapped left for right and upside down.
  - name: red_box
    mesh: box
    material: red
    transforms: [rotate: {axis: y, degrees: 25}, translate: [-2.2, 0.5, -3.0]]
  - {name: gold_post, mesh: post, material: gold, transforms: [translate: [2.1, 0.9, -3.2]]}
