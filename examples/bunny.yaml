# bunny.yaml — the Stanford bunny (16,301 triangles, a real 3D scan) under coloured lights.
#
# What it teaches:
#   - A mesh from a file: `file: luxel:NAME` names a file that ships with luxel (here
#     Stanford's own decimation of the scan, level 2), so the scene renders wherever luxel
#     is installed; any other `file:` is a path relative to this scene file's folder
#     (Mesh.load reads PLY, OBJ, STL, OFF, glTF). The PLY stores no normals: luxel computes area-weighted vertex
#     normals.
#   - Placing a model with transforms in order: the scan is about 0.15 units tall, so it
#     is first scaled by 20 (about the origin), then moved so that it sits on the floor
#     at the centre.
#   - Coloured lights add up per channel (eq. 26): a warm key from the front left, a cool blue
#     fill from the right (warm against cool models the shape) and a magenta rim light
#     from behind, which outlines the ears and the back. With the attenuation
#     1/(d + d0), a light 7 units away needs an intensity of about 8 to light a
#     surface fully.
#
#     luxel render examples/bunny.yaml -o bunny.png
camera:
  eye: [0.6, 3.0, 8.6]
  target: [0, 1.35, 0]
  fovy_degrees: 30
  near: 1
  far: 40
ambient: 0.04
background: [0.03, 0.032, 0.045]
lights:
  - {type: point, position: [-3.5, 5, 5.5], intensity: [8.5, 6.8, 4.8], d0: 1}      # warm key
  - {type: point, position: [5.5, 1.5, 3.5], intensity: [0.6, 1.2, 3.0], d0: 1}   # blue fill
  - {type: point, position: [-0.5, 4, -4], intensity: [3.2, 0.8, 3.0], d0: 1}     # magenta rim
materials:
  clay: {diffuse: [0.85, 0.82, 0.78], specular: 0.3, shininess: 30}
  floor: {diffuse: [0.32, 0.32, 0.34], specular: 0.1, shininess: 8}
meshes:
  bunny: {file: luxel:bun_zipper_res2.ply}
  floor: {primitive: plane, width: 40, depth: 40, segments: 20}
nodes:
  - {name: floor, mesh: floor, material: floor}
  - name: bunny
    mesh: bunny
    material: clay
    # The scan's box is x -0.095..0.061, y 0.033..0.187: scale, then lift its feet to
    # y = 0 and centre it.
    transforms: [scale: 20, translate: [0.34, -0.66, 0]]
