# orbit.yaml — an animation: the camera orbits a model while a light sweeps and a node turns.
#
# What it teaches: keyframed tracks (luxel.animation). The `animation:` section gives the
# number of frames and the frame rate, and tracks that move properties of the scene
# between keys:
#   - the camera's eye goes round the model on a circle of radius 7 at height 3, through
#     nine keys 45 degrees apart; `interpolation: smooth` (a cubic Hermite spline with
#     Catmull-Rom tangents) makes the path round between them — linear would fly an
#     octagon;
#   - the warm key light sweeps from the left to the right of the scene and back,
#     linearly;
#   - the ring node turns twice about its own tilted axis: rotation tracks interpolate
#     the angle about a fixed axis (0 to 720 degrees is two turns, not none);
#   - the ball's diffuse colour goes from red to blue and back.
# Every animated property acts after the node's own transforms; frame 96 is the
# starting view again (360 degrees), so frames 0..95 loop seamlessly.
#
#     luxel render examples/orbit.yaml --frame 30 -o orbit_30.png     # one frame, a still
#     luxel animate examples/orbit.yaml -o orbit.gif --frames 0:96    # the loop, as a GIF
#     luxel animate examples/orbit.yaml -o frames/ --workers 2        # PNGs, on 2 Dask workers
camera:
  eye: [0, 3, 7]
  target: [0, 0.9, 0]
  fovy_degrees: 40
  near: 0.5
  far: 40
ambient: 0.06
background: [0.04, 0.045, 0.06]
lights:
  - {type: point, position: [-5, 5, 4], intensity: [7.5, 6.2, 4.8], d0: 1}    # warm key, moves
  - {type: point, position: [4, 3, -4], intensity: [1.2, 1.8, 3.2], d0: 1}    # cool fill
materials:
  floor: {diffuse: [0.35, 0.35, 0.38], specular: 0.05, shininess: 8}
  ball: {diffuse: [0.85, 0.15, 0.1], specular: 0.8, shininess: 64}
  ring: {diffuse: [0.9, 0.7, 0.25], specular: 0.9, shininess: 96}
  post: {diffuse: [0.6, 0.62, 0.66], specular: 0.3, shininess: 24}
meshes:
  floor: {primitive: plane, width: 40, depth: 40, segments: 10}
  ball: {primitive: sphere, radius: 0.75, slices: 48, stacks: 24}
  ring: {primitive: torus, major_radius: 1.45, minor_radius: 0.12, major_segments: 96, minor_segments: 16}
  post: {primitive: cube, size: 0.5}
nodes:
  - {name: floor, mesh: floor, material: floor}
  - {name: ball, mesh: ball, material: ball, transforms: [translate: [0, 1.2, 0]]}
  - name: ring
    mesh: ring
    material: ring
    transforms: [rotate: {axis: x, degrees: 70}, translate: [0, 1.2, 0]]
  - {name: post_left, mesh: post, material: post, transforms: [translate: [-2.6, 0.25, 0.8]]}
  - {name: post_right, mesh: post, material: post, transforms: [translate: [2.4, 0.25, -1.2]]}
animation:
  frames: 97
  fps: 24
  tracks:
    - target: camera.eye
      interpolation: smooth
      keys:
        - {frame: 0, value: [0, 3, 7]}                # 0 degrees
        - {frame: 12, value: [4.9497, 3, 4.9497]}     # 45
        - {frame: 24, value: [7, 3, 0]}               # 90
        - {frame: 36, value: [4.9497, 3, -4.9497]}    # 135
        - {frame: 48, value: [0, 3, -7]}              # 180
        - {frame: 60, value: [-4.9497, 3, -4.9497]}   # 225
        - {frame: 72, value: [-7, 3, 0]}              # 270
        - {frame: 84, value: [-4.9497, 3, 4.9497]}    # 315
        - {frame: 96, value: [0, 3, 7]}               # 360: the start again
    - target: lights[0].position
      keys:
        - {frame: 0, value: [-5, 5, 4]}
        - {frame: 48, value: [5, 4, 4]}
        - {frame: 96, value: [-5, 5, 4]}
    - target: nodes.ring.rotate
      axis: [0, 0.342, 0.940]       # the ring's own axis after its 70-degree tilt
      about: [0, 1.2, 0]            # through its centre
      keys: [{frame: 0, value: 0}, {frame: 96, value: 720}]
    - target: materials.ball.diffuse
      interpolation: smooth
      keys:
        - {frame: 0, value: [0.85, 0.15, 0.1]}
        - {frame: 48, value: [0.15, 0.3, 0.9]}
        - {frame: 96, value: [0.85, 0.15, 0.1]}
