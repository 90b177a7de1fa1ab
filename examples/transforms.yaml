# transforms.yaml — scaling about a fixed point and rotation about an arbitrary axis.
#
# What it teaches (SPEC §2): the pale grey copies are the originals, the coloured ones
# the transformed copies. Each transformed copy is the *same node* as its original,
# placed again with `instance:` under one more transform, so the picture shows exactly
# what that one matrix does.
#
#   Left, scaling about a fixed point F, eq. (12)(13): T(F) S T(-F), here by 2 about
#   F = (-5.5, 0, 0) (the red marker on the floor). Every point moves along the line from
#   F through it, to twice its distance from F: the thin rods run from F through the
#   grey cube's top corners to the orange cube's. F itself does not move, and since F
#   lies on the floor, so does the whole floor plane: both cubes stand on it.
#
#   Right, rotation about the axis through P = (1.5, 1.7, 0) along (1, 2, 1), the long
#   rod; P is the red marker on it: Rodrigues' formula about the axis, T(P) R T(-P).
#   The grey cone is turned by 90, 180 and 270 degrees (the last one green): each copy
#   stays on the circle round the axis (the thin ring, perpendicular to the axis) and
#   turns with it — see where each cone's tip points.
#
#   The transforms lists also show the order rule: the first entry acts first.
#
#     luxel render examples/transforms.yaml -o transforms.png
#     luxel render examples/transforms.yaml --camera scaling -o scaling.png    # close-ups
#     luxel render examples/transforms.yaml --camera rotation -o rotation.png
cameras:
  overview: {eye: [-1.3, 3.4, 9.2], target: [-1.3, 1.3, 0], fovy_degrees: 42, near: 1, far: 60}
  scaling: {eye: [-2.7, 3.0, 6.0], target: [-3.1, 0.7, 0], fovy_degrees: 40, near: 0.5, far: 40}
  rotation: {eye: [0.9, 3.4, 6.6], target: [2.2, 1.4, 0], fovy_degrees: 40, near: 0.5, far: 40}
ambient: 0.07
background: [0.05, 0.055, 0.07]
lights:
  - {type: point, position: [-4, 8, 7], intensity: [10.5, 10.0, 9.0], d0: 1}   # key, above left
  - {type: point, position: [8, 3, 6], intensity: [2.4, 3.0, 4.2], d0: 1}      # cool fill, right
materials:
  floor: {diffuse: [0.3, 0.3, 0.32], specular: 0.05, shininess: 8}
  ghost: {diffuse: [0.5, 0.52, 0.56], specular: 0.1, shininess: 16}    # the originals
  ghost2: {diffuse: [0.45, 0.62, 0.5], specular: 0.2, shininess: 24}   # rotation steps
  orange: {diffuse: [0.9, 0.45, 0.12], specular: 0.5, shininess: 48}
  green: {diffuse: [0.2, 0.72, 0.35], specular: 0.5, shininess: 48}
  marker: {diffuse: [0.9, 0.1, 0.08], specular: 0.6, shininess: 64, emission: [0.25, 0, 0]}
  rod: {diffuse: [0.85, 0.8, 0.6], specular: 0.3, shininess: 32}
meshes:
  floor: {primitive: plane, width: 40, depth: 40, segments: 20}
  cube: {primitive: cube, size: 0.8}
  cone: {primitive: cone, radius: 0.3, height: 0.9, slices: 40}
  marker: {primitive: sphere, radius: 0.11, slices: 24, stacks: 12}
  rod: {primitive: cylinder, radius: 0.022, height: 1, slices: 10}
  circle: {primitive: torus, major_radius: 1.5, minor_radius: 0.015, major_segments: 128, minor_segments: 6}
nodes:
  - {name: floor, mesh: floor, material: floor}

  # ------------------------------------------------ scaling about F = (-5.5, 0, 0)
  - name: original_cube
    material: ghost
    children:
      - name: cube                      # no material: takes its parent's
        mesh: cube
        transforms: [translate: [-3.9, 0.4, 0]]    # sits on the floor, 1.2..2.0 from F
  - name: scaled_cube
    material: orange
    instance: cube                      # the same cube node, under one more transform
    transforms: [scale: {factors: 2, about: [-5.5, 0, 0]}]
  - {name: F, mesh: marker, material: marker, transforms: [translate: [-5.5, 0, 0]]}
  - name: rays                          # rods from F to the orange cube's top corners
    material: rod
    transforms: [translate: [-5.5, 0, 0]]           # everything below starts at F
    children:
      # A rod: the unit cylinder along y, moved to run from 0 to its length L, then
      # turned from y onto the direction d of the corner (axis y x d, angle acos(d_y / L)).
      - {mesh: rod, transforms: [translate: [0, 0.5, 0], scale: [1, 2.9933, 1], rotate: {axis: [0.8, 0, -2.4], degrees: 57.688}]}
      - {mesh: rod, transforms: [translate: [0, 0.5, 0], scale: [1, 2.9933, 1], rotate: {axis: [-0.8, 0, -2.4], degrees: 57.688}]}
      - {mesh: rod, transforms: [translate: [0, 0.5, 0], scale: [1, 4.3818, 1], rotate: {axis: [0.8, 0, -4], degrees: 68.583}]}
      - {mesh: rod, transforms: [translate: [0, 0.5, 0], scale: [1, 4.3818, 1], rotate: {axis: [-0.8, 0, -4], degrees: 68.583}]}

  # ------------------------------------ rotation about the axis (1, 2, 1) through P
  - name: axis                          # the rod along y, turned onto (1, 2, 1), at P
    mesh: rod
    material: rod
    transforms:
      - scale: [1, 5.5, 1]
      - rotate: {axis: [1, 0, -1], degrees: 35.264}   # y x (1, 2, 1); acos(2 / sqrt 6)
      - translate: [1.5, 1.7, 0]
  - name: path                          # the circle the cone's centre runs along
    mesh: circle
    material: rod
    transforms: [rotate: {axis: [1, 0, -1], degrees: 35.264}, translate: [1.5, 1.7, 0]]
  - {name: P, mesh: marker, material: marker, transforms: [translate: [1.5, 1.7, 0]]}
  - name: original_cone
    material: ghost
    children:
      - name: cone
        mesh: cone
        # 1.5 from P along (1, 0, -1) / sqrt 2, which is perpendicular to the axis
        transforms: [translate: [2.5607, 1.7, -1.0607]]
  - {name: turned_90, material: ghost2, instance: cone,
     transforms: [rotate: {axis: [1, 2, 1], degrees: 90, about: [1.5, 1.7, 0]}]}
  - {name: turned_180, material: ghost2, instance: cone,
     transforms: [rotate: {axis: [1, 2, 1], degrees: 180, about: [1.5, 1.7, 0]}]}
  - {name: turned_270, material: green, instance: cone,
     transforms: [rotate: {axis: [1, 2, 1], degrees: 270, about: [1.5, 1.7, 0]}]}
