# textured_cow.yaml — Spot the cow: an image texture on a mesh with UVs (SPEC §5).
#
# What it teaches:
#   - A texture from an image file, named once under `textures:` and used by a material
#     (`texture: spot`); `file: luxel:NAME` names a file that ships with luxel, like a
#     mesh's, so Keenan Crane's Spot and its painted texture render wherever luxel is.
#   - The mesh carries the (u, v) of every corner (OBJ `vt`, "f v/vt"), which map the
#     1024 x 1024 image onto the cow; v = 0 is the image's bottom row (OpenGL).
#   - Modulate: the texel colour multiplies ka and kd, so the material's diffuse is
#     white and the texture shows as it is, lit; the specular highlight is added after,
#     untextured — a white sheen on the painted hide.
#   - Trilinear filtering (the default): the texture is much finer than the pixels the
#     cow covers, so the rasterizer reads it from the mipmap level that fits, without
#     sparkle (the ray tracer reads the full-size level; --samples 4 smooths it).
#   - Two lights: a warm key from the front left and a cool rim from behind right that
#     picks out the back and the horns. Rasterized, the cow seems to float; ray traced,
#     the same file gets its two shadows (and the same texture, through the same
#     material, on every ray's hit).
#
#     luxel render examples/textured_cow.yaml -o textured_cow.png
#     luxel render examples/textured_cow.yaml --renderer raytrace --samples 4 -o cow_rt.png
camera:
  eye: [2.5, 0.9, 3.4]
  target: [0, 0.02, 0]
  fovy_degrees: 30
  near: 0.5
  far: 30
ambient: 0.1
background: [0.06, 0.07, 0.09]
lights:
  - {type: point, position: [-2.5, 3.5, 4.5], intensity: [6.5, 6.0, 5.2], d0: 1}    # warm key
  - {type: point, position: [3, 2.5, -3.5], intensity: [2.4, 3.0, 4.4], d0: 1}     # cool rim
textures:
  spot: {file: luxel:spot_texture.png}
materials:
  hide: {diffuse: 1, specular: 0.25, shininess: 40, texture: spot}
  ground: {diffuse: [0.42, 0.5, 0.34], specular: 0.05, shininess: 8}
meshes:
  spot: {file: luxel:spot_triangulated.obj}
  ground: {primitive: plane, width: 30, depth: 30, segments: 10}
nodes:
  # Spot's hooves are at y = -0.737: the ground is put there.
  - {name: ground, mesh: ground, material: ground, transforms: [translate: [0, -0.737, 0]]}
  - name: spot
    mesh: spot
    material: hide
    transforms: [rotate: {axis: y, degrees: 258}]
