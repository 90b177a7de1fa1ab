# teapot.yaml — the Utah teapot (Martin Newell, 1975) in glazed porcelain, coloured lights.
#
# What it teaches:
#   - An OBJ mesh that ships with luxel, named `file: luxel:teapot.obj`.
#   - The elementary illumination model, eq. (26), term by term: a small ambient term
#     (eq. 20) keeps the shadow side from going black; two coloured point lights give the
#     Lambert diffuse term (eq. 21-22) — orange from the left, teal from the right,
#     mixing to white where both reach — and each leaves its own Phong highlight
#     (R·V)^n (eq. 24-25) in its own colour, since the specular reflectance ks is white.
#     Shininess 90 keeps the highlights small: a glazed surface.
#   - Back-face culling on an open mesh: the teapot is not watertight (its lid, body and
#     spout are separate patches). Culled, you see no inside through the gaps; try
#     `--no-cull` to draw the back faces too.
#   - Welding: the file repeats the vertices where its patches meet, so each side of a
#     seam would get its own computed vertex normals and show a faint line. `weld: true`
#     computes the normals over the positions welded where they are equal, so the body
#     is smooth across its seams (delete it to see them).
#
#     luxel render examples/teapot.yaml -o teapot.png
camera:
  eye: [1.2, 4.3, 9.0]
  target: [0.2, 1.35, 0]
  fovy_degrees: 36
  near: 1
  far: 50
ambient: 0.07
background: [0.04, 0.04, 0.05]
lights:
  - {type: point, position: [-5, 5.5, 7], intensity: [9.0, 5.0, 2.2], d0: 1}    # orange, left
  - {type: point, position: [6, 4, 4], intensity: [1.6, 5.4, 6.4], d0: 1}     # teal, right
  - {type: point, position: [0, 7, -6], intensity: [2.5, 2.5, 2.5], d0: 1}    # white, behind
materials:
  porcelain: {diffuse: [0.8, 0.8, 0.78], specular: 0.8, shininess: 90}
  table: {diffuse: [0.28, 0.27, 0.26], specular: 0.15, shininess: 12}
meshes:
  teapot: {file: luxel:teapot.obj, weld: true}
  table: {primitive: plane, width: 40, depth: 40, segments: 20}
nodes:
  - {name: table, mesh: table, material: table}
  - name: teapot
    mesh: teapot
    material: porcelain
    # The model's box is x -3..3.43, y 0..3.15 (the spout points +x): turn it a little
    # towards the camera; its base already rests on y = 0.
    transforms: [rotate: {axis: y, degrees: -20}]
