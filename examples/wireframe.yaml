# wireframe.yaml — the triangles behind Gouraud and Phong shading, drawn as lines (SPEC §4).
#
# What it teaches: a coarse sphere (10 x 5 facets) lit by one light, with each triangle's
# edges drawn over the shaded image. Gouraud lights only the vertices — where the edges
# meet — and blends their colours across each triangle, so the highlight can only sit on a
# vertex and is smeared along the edges; Phong lights every pixel, so the highlight stays
# round inside one triangle. The wireframe alone shows the hidden-line removal: the edges
# are depth-tested against the surface, so only the near side's appear.
#
#     luxel render examples/wireframe.yaml --shading gouraud --edges -o gouraud_edges.png
#     luxel render examples/wireframe.yaml --shading phong --edges -o phong_edges.png
#     luxel render examples/wireframe.yaml --shading wireframe -o wireframe.png
camera:
  eye: [0, 0.6, 4.2]
  target: [0, 0, 0]
  fovy_degrees: 36
  near: 1
  far: 20
ambient: 0.08
background: [0.05, 0.055, 0.07]
lights:
  - {type: point, position: [-2.5, 3, 4], intensity: [7, 6.4, 5.6], d0: 1}
materials:
  coral: {diffuse: [0.75, 0.26, 0.18], specular: 0.9, shininess: 60}
meshes:
  coarse: {primitive: sphere, radius: 1.2, slices: 10, stacks: 5}
nodes:
  - name: sphere
    mesh: coarse
    material: coral
    transforms: [rotate: {axis: x, degrees: 20}]
