# infinite_floor.yaml — a mirror ball over a checkered floor that reaches the horizon.
#
# What it teaches:
#   - `primitive: infinite_plane`: the plane n·x = offset with no edges. The ray tracer
#     intersects it exactly (t = (offset − n·o) / (n·d)); the rasterizer draws it as a
#     quad it builds per camera over what the camera sees, cut to the view frustum by
#     its clipping — so both show the floor up to the far plane.
#   - Planar UVs in world units: u = x, v = −z on this floor, one texture repeat per
#     unit; uv_scale 0.5 makes each checker square (two per repeat) one unit wide.
#   - A checker on an infinite plane is the exact pattern in the ray tracer: no texels,
#     no mipmap, so the squares stay sharp to the horizon, where they alias (try
#     --samples 16) instead of blurring to grey as the rasterizer's trilinear mip does.
#   - Secondary rays start off the surface by an offset that depends on the hit point's
#     own magnitude and rounding, never on the scene's size (SPEC §6): an infinite
#     floor does not push the ball's reflections or shadows off their places.
#
#     luxel render examples/infinite_floor.yaml --renderer raytrace --samples 4 -o floor.png
#     luxel render examples/infinite_floor.yaml -o floor_raster.png
camera:
  eye: [0.6, 2.4, 7.0]
  target: [0, 1.0, 0]
  fovy_degrees: 40
  near: 0.1
  far: 10000
ambient: 0.1
background: [0.42, 0.55, 0.78]
lights:
  - {type: point, position: [-5, 8, 6], intensity: [7, 6.6, 6.1], d0: 1}
  - {type: point, position: [6, 3, 3], intensity: [2.2, 2.6, 3.4], d0: 1}
  - {type: directional, direction: [0.4, -1, -0.3], intensity: 0.3}    # no fall-off: lights the far floor
textures:
  board: {checker: {squares: 2, colors: [[0.9, 0.88, 0.8], [0.12, 0.15, 0.28]], texels_per_square: 16}}
materials:
  floor: {diffuse: 1, specular: 0.15, shininess: 20, texture: board, uv_scale: 0.5}
  mirror: {diffuse: 0.05, specular: 0.8, shininess: 150, reflectivity: 0.9}
  red: {diffuse: [0.85, 0.15, 0.1], specular: 0.5, shininess: 60}
meshes:
  floor: {primitive: infinite_plane, normal: [0, 1, 0], offset: 0}
  ball: {primitive: sphere, radius: 1.2, slices: 64, stacks: 32}
  small: {primitive: sphere, radius: 0.5, slices: 48, stacks: 24}
nodes:
  - {name: floor, mesh: floor, material: floor}
  - {name: mirror_ball, mesh: ball, material: mirror, transforms: [translate: [0, 1.2, 0]]}
  - {name: red_ball, mesh: small, material: red, transforms: [translate: [2.0, 0.5, 1.2]]}
