# multisampling.yaml — jagged edges and multisample anti-aliasing, as GL does it (SPEC §1).
#
# What it teaches: a pixel is either in a triangle or not when only its centre is tested,
# so every edge that is not horizontal or vertical becomes a staircase ("aliasing"). With
# --samples N the rasterizer tests N points inside each pixel (GL's standard positions),
# keeps a depth per point, but still shades once per pixel and triangle, at the centre; the
# pixel is then the mean of its points. An edge pixel half covered by the white box gets
# half its colour: the staircase turns into a smooth ramp, for far less work than
# rendering N times as many pixels. Rendered small and enlarged, pixel by pixel:
#
#     luxel render examples/multisampling.yaml --width 80 --height 60 -o jagged.png
#     luxel render examples/multisampling.yaml --width 80 --height 60 --samples 4 -o msaa4.png
#     luxel render examples/multisampling.yaml --width 80 --height 60 --samples 16 -o msaa16.png
#
# Look for: the box's slanted edges, the ball's outline and the thin rod, which with one sample breaks into
# dashes where it is thinner than a pixel, and with 16 samples stays a continuous faint line.
camera:
  eye: [0, 1.2, 5]
  target: [0, 0.1, 0]
  fovy_degrees: 40
  near: 1
  far: 20
ambient: 0.15
background: [0.05, 0.06, 0.09]
lights:
  - {type: point, position: [-3, 4, 5], intensity: [9, 9, 8.5], d0: 1}
materials:
  white: {diffuse: 0.9, specular: 0.3, shininess: 20}
  orange: {diffuse: [0.95, 0.5, 0.1]}
  blue: {diffuse: [0.2, 0.4, 0.9], specular: 0.5, shininess: 40}
meshes:
  box: {primitive: cube, size: 1.4}
  rod: {primitive: cylinder, radius: 0.018, height: 3.2, slices: 8}
  ball: {primitive: sphere, radius: 0.5, slices: 32, stacks: 16}
nodes:
  - name: box
    mesh: box
    material: white
    transforms: [rotate: {axis: y, degrees: 28}, rotate: {axis: x, degrees: 14}]
  - name: rod
    mesh: rod
    material: orange
    transforms: [rotate: {axis: z, degrees: 63}, translate: [0.2, 0.2, 1.0]]
  - name: ball
    mesh: ball
    material: blue
    transforms: [translate: [-1.3, -0.2, -0.6]]
