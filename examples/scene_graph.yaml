# scene_graph.yaml — a small solar system: the scene graph and its matrix stack.
#
# What it teaches: a node's transforms are relative to its parent. Walking the graph
# (Scene.flatten) pushes the parent's matrix on the way down and pops it on the way up,
# so world(child) = world(parent) @ M(child):
#
#   - The moon's node sits inside earth_system, which sits inside earth_orbit: it is
#     carried round the sun by earth_orbit's rotation, moved out by earth_system's
#     translation, and turned round the earth by its own moon_orbit rotation.
#   - The earth's `scale: 0.7` and axial tilt belong to the earth's node only: they are
#     popped before moon_orbit, its sibling, is visited, so the moon is neither shrunk
#     nor tilted by them.
#   - The ringed planet is a second branch under the root: nothing done inside
#     earth_orbit reaches it.
#   - Materials are inherited: the moon gives none, so it takes `rock` from earth_orbit
#     (the earth overrides it with `ocean`); the ringed planet and its ring both take
#     `sand` from their parent.
#   - `instance:` places one node again: the ring's node is reused for the planet's
#     second, inner ring, under one more scale.
#
# The sun's light is a point light at its centre; the sun's own surface shows its
# `emission`, the planets are lit on the side facing it (their night sides get only the
# small ambient term, eq. 20). For the ray tracer, whose shadow rays would otherwise be
# stopped by the sun's own sphere round the light, the sun has `transparency: 1`: shadow
# rays pass through it (the rasterizer ignores the key).
#
#     luxel render examples/scene_graph.yaml -o scene_graph.png
#     luxel render examples/scene_graph.yaml --renderer raytrace -o scene_graph_rt.png
#     luxel info examples/scene_graph.yaml        # the node paths and inherited materials
camera:
  eye: [0, 8, 14.5]
  target: [0, -0.9, 0]
  fovy_degrees: 41
  near: 1
  far: 60
ambient: 0.08
background: [0.015, 0.015, 0.03]
lights:
  # Inside the sun. 1/(d + d0): the earth (d = 4.5) gets 8.5 / 5.5 of it, the ringed
  # planet (d = 7.2) 8.5 / 8.2.
  - {type: point, position: [0, 0, 0], intensity: [8.5, 8.0, 7.0], d0: 1}
materials:
  sun: {diffuse: 0, emission: [1.0, 0.78, 0.32], transparency: 1}   # lets the light out
  path: {diffuse: 0, emission: [0.16, 0.17, 0.22]}      # faint orbit lines: emission only
  rock: {diffuse: [0.55, 0.53, 0.5], specular: 0.1, shininess: 8}
  ocean: {diffuse: [0.16, 0.36, 0.75], specular: 0.6, shininess: 40}
  sand: {diffuse: [0.82, 0.66, 0.42], specular: 0.2, shininess: 16}
meshes:
  ball: {primitive: sphere, radius: 1, slices: 48, stacks: 24}
  ring: {primitive: torus, major_radius: 1.9, minor_radius: 0.3, major_segments: 96, minor_segments: 16}
  earth_path: {primitive: torus, major_radius: 4.5, minor_radius: 0.02, major_segments: 192, minor_segments: 6}
  outer_path: {primitive: torus, major_radius: 7.2, minor_radius: 0.02, major_segments: 256, minor_segments: 6}
nodes:
  - name: sun
    mesh: ball
    material: sun
    transforms: [scale: 1.3]            # only the sun itself: it has no children

  - name: orbits
    material: path
    children:
      - {mesh: earth_path}
      - {mesh: outer_path}

  - name: earth_orbit                   # push: turn the whole earth system about the sun
    material: rock                      # inherited below unless a node gives its own
    transforms: [rotate: {axis: y, degrees: -35}]
    children:
      - name: earth_system              # push: out to the orbit
        transforms: [translate: [4.5, 0, 0]]
        children:
          - name: earth
            mesh: ball
            material: ocean
            transforms: [scale: 0.7, rotate: {axis: z, degrees: 23.4}]
          # pop: the earth's scale and tilt are gone here
          - name: moon_orbit            # push: turn about the earth
            transforms: [rotate: {axis: y, degrees: -115}]
            children:
              - name: moon              # no material: `rock`, from earth_orbit
                mesh: ball
                transforms: [scale: 0.2, translate: [1.3, 0, 0]]

  - name: ringed_orbit                  # a new branch: nothing from earth_orbit applies
    transforms: [rotate: {axis: y, degrees: 138}]
    children:
      - name: ringed_system
        material: sand                  # inherited by the planet and both rings
        transforms: [rotate: {axis: z, degrees: 25}, translate: [7.2, 0, 0]]   # tilt, then out
        children:
          - {name: ringed_planet, mesh: ball, transforms: [scale: 0.9]}
          - name: ring
            mesh: ring
            transforms: [scale: [1, 0.06, 1]]      # flatten the torus into a band
          - name: inner_ring            # the ring node again, smaller: an instance
            instance: ring
            transforms: [scale: 0.72]
