# glass_box.yaml — a glass box whose sides mirror the inside: total internal reflection.
#
# What it teaches:
#   - `primitive: cube` under any affine transform is traced as an exact box (the slab
#     test in the cube's own coordinates), with the cube's face normals and UVs.
#   - Refraction (eq. 27): entering the glass (ior 1.5) a ray bends towards the normal;
#     leaving, away from it. Inside, a ray meeting a side at more than the critical
#     angle asin(1/1.5) = 41.8° cannot leave: SPEC §6 replaces the refracted ray by the
#     internal mirror ray at full weight. Seen through the top, the sides show the
#     floor and the sky mirrored, not what lies behind them.
#   - Shadow rays are not bent: the box's shadow is the light times kt, sharp-edged.
#
#     luxel render examples/glass_box.yaml --renderer raytrace --samples 4 -o box.png
#     luxel render examples/glass_box.yaml --renderer raytrace --max-depth 1 -o box_depth1.png
camera:
  eye: [0.3, 3.4, 5.5]
  target: [0, 0.9, 0]
  fovy_degrees: 40
  near: 0.1
  far: 10000
ambient: 0.1
background: [0.42, 0.55, 0.78]
lights:
  - {type: point, position: [-3, 7, 4], intensity: 7, d0: 1}
  - {type: directional, direction: [0.3, -1, -0.4], intensity: 0.45}   # no fall-off: lights the far floor
textures:
  board: {checker: {squares: 2, colors: [[0.9, 0.88, 0.8], [0.15, 0.18, 0.3]], texels_per_square: 16}}
materials:
  floor: {diffuse: 1, specular: 0.2, shininess: 20, texture: board, uv_scale: 0.5}
  glass: {diffuse: 0, specular: 0.6, shininess: 150, transparency: 0.9, ior: 1.5}
meshes:
  floor: {primitive: infinite_plane}
  box: {primitive: cube, size: 1.6}
nodes:
  - {name: floor, mesh: floor, material: floor}
  - name: glass_box
    mesh: box
    material: glass
    transforms: [rotate: {axis: y, degrees: 35}, rotate: {axis: x, degrees: 20}, translate: [0, 1.1, 0]]
