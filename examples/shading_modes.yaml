# shading_modes.yaml — the notes' three shading modes: flat, Gouraud, Phong (SPEC §4).
#
# What it teaches: the same two spheres, one coarse (12 x 6 facets) and one fine
# (64 x 32), lit by a warm key light and a cool fill light. A scene file does not
# choose the shading mode — the renderer does — so render it once per mode:
#
#     luxel render examples/shading_modes.yaml --shading flat    -o flat.png
#     luxel render examples/shading_modes.yaml --shading gouraud -o gouraud.png
#     luxel render examples/shading_modes.yaml --shading phong   -o phong.png
#
# (scripts/gallery.py puts the three side by side in a labelled strip.) Look for:
# flat shading shows every facet on both spheres; Gouraud smooths the colours but on the
# coarse sphere the highlight is smeared into a star, or missed between vertices;
# Phong keeps the highlight round and sharp even on the coarse sphere. On the fine
# sphere Gouraud and Phong are almost the same picture: more triangles buy what
# per-pixel lighting gives for free.
camera:
  eye: [0, 0.5, 7.3]
  target: [0, 0, 0]
  fovy_degrees: 36
  near: 1
  far: 30
ambient: 0.08
background: [0.05, 0.055, 0.07]
lights:
  # Point lights fall off as 1/(d + d0) (eq. 22, 25): at ~8 units away an intensity
  # of ~8 gives a lit side of about 0.9.
  - {type: point, position: [-4, 5, 6], intensity: [8.5, 7.4, 6.0], d0: 1}   # warm key
  - {type: point, position: [6, -1, 4], intensity: [2.0, 2.8, 5.0], d0: 1}   # cool fill
materials:
  coral: {diffuse: [0.75, 0.26, 0.18], specular: 0.9, shininess: 80}
  teal: {diffuse: [0.12, 0.50, 0.55], specular: 0.9, shininess: 80}
meshes:
  coarse: {primitive: sphere, radius: 1.25, slices: 12, stacks: 6}
  fine: {primitive: sphere, radius: 1.25, slices: 64, stacks: 32}
nodes:
  # Tilted towards the camera so the facets near the pole show.
  - name: coarse_sphere
    mesh: coarse
    material: coral
    transforms: [rotate: {axis: x, degrees: 20}, translate: [-1.55, 0, 0]]
  - name: fine_sphere
    mesh: fine
    material: teal
    transforms: [rotate: {axis: x, degrees: 20}, translate: [1.55, 0, 0]]
