# mirror_sphere.yaml — a mirror ball among coloured objects: reflection rays (SPEC §6).
#
# What it teaches:
#   - `reflectivity` kr = 0.9: at every hit on the ball the ray tracer sends a mirror
#     ray, R = D − 2 (N·D) N (eq. 29 applied to the view direction), and adds 0.9 of
#     what it sees. kd = 0.05 keeps a trace of the ball's own (dark) colour; ks gives the
#     highlights of the lights on top.
#   - The ball shows the whole scene, including what the camera cannot see: the
#     pillar behind the camera, the floor all round, the sides of the other objects
#     that face away from the camera.
#   - Interreflection and max_depth: the small chrome ball on the right is a mirror
#     too; in the big ball you see it reflecting the big ball, and so on. Each bounce
#     is one level of `--max-depth`; beyond it a ray returns black (try --max-depth 1).
#   - Shadows: every light's term is counted only where its shadow ray reaches it, so
#     each object casts one shadow per light.
#   - Rasterized, the ball is nearly black but for its highlights: a rasterizer
#     shades each surface on its own and knows nothing of the rest of the scene.
#
#     luxel render examples/mirror_sphere.yaml --renderer raytrace --samples 4 -o mirror.png
#     luxel render examples/mirror_sphere.yaml --renderer raytrace --max-depth 1 -o one_bounce.png
#     luxel render examples/mirror_sphere.yaml -o mirror_raster.png
camera:
  eye: [0.5, 3.3, 7.2]
  target: [0, 0.95, 0]
  fovy_degrees: 36
  near: 0.5
  far: 200
ambient: 0.12
background: [0.32, 0.38, 0.5]
lights:
  - {type: point, position: [-4.5, 7, 5.5], intensity: [10, 9.4, 8.4], d0: 1}    # warm key
  - {type: point, position: [5.5, 4, 3], intensity: [2.6, 3.0, 4.0], d0: 1}      # cool fill
textures:
  board: {checker: {squares: 2, colors: [[0.85, 0.85, 0.82], [0.22, 0.22, 0.25]], texels_per_square: 32}}
materials:
  mirror: {diffuse: 0.05, specular: 0.8, shininess: 150, reflectivity: 0.9}
  chrome: {diffuse: [0.1, 0.1, 0.12], specular: 0.8, shininess: 120, reflectivity: 0.7}
  red: {diffuse: [0.85, 0.14, 0.1], specular: 0.5, shininess: 60}
  green: {diffuse: [0.18, 0.7, 0.25], specular: 0.4, shininess: 40}
  blue: {diffuse: [0.15, 0.3, 0.9], specular: 0.5, shininess: 60}
  gold: {diffuse: [0.9, 0.65, 0.15], specular: 0.6, shininess: 80}
  board: {diffuse: 1, specular: 0.1, shininess: 16, texture: board, uv_scale: 20}
meshes:
  ball: {primitive: sphere, radius: 1.3, slices: 64, stacks: 32}
  small_ball: {primitive: sphere, radius: 0.55, slices: 48, stacks: 24}
  box: {primitive: cube, size: 0.9}
  cone: {primitive: cone, radius: 0.55, height: 1.4, slices: 48}
  ring: {primitive: torus, major_radius: 0.6, minor_radius: 0.2}
  cylinder: {primitive: cylinder, radius: 0.6, height: 2.6, slices: 48}
  board: {primitive: plane, width: 40, depth: 40, segments: 40}
nodes:
  - {name: board, mesh: board, material: board}
  - {name: mirror_ball, mesh: ball, material: mirror, transforms: [translate: [0, 1.3, 0]]}
  - {name: chrome_ball, mesh: small_ball, material: chrome, transforms: [translate: [1.75, 0.55, 1.05]]}
  - name: red_box
    mesh: box
    material: red
    transforms: [rotate: {axis: y, degrees: 30}, translate: [-2.2, 0.45, 0.9]]
  - {name: blue_cone, mesh: cone, material: blue, transforms: [translate: [-2.7, 0.7, -1.5]]}
  - name: gold_ring
    mesh: ring
    material: gold
    transforms: [rotate: {axis: x, degrees: 90}, translate: [2.2, 0.8, -2.2]]
  # Behind the camera: seen only in the mirror.
  - {name: green_pillar, mesh: cylinder, material: green, transforms: [translate: [-1.6, 1.3, 9.5]]}
