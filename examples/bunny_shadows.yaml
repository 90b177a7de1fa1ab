# bunny_shadows.yaml — the Stanford bunny casting two coloured shadows: shadow rays (SPEC §6).
#
# What it teaches:
#   - Two ways to the same shadows. The ray tracer casts one shadow ray per light at
#     every visible point and counts that light's term of eq. (26) only if nothing opaque
#     lies in between. The rasterizer shades each triangle on its own, so it has no
#     shadows unless asked (--shadows): then it first renders the scene's depth as each
#     light sees it (a shadow map: a cube of six for a point light) and drops a light's
#     term where the point lies behind what its map saw (less a small bias, so a surface
#     does not shadow itself). Compare the three pictures: no shadows, shadow maps,
#     shadow rays.
#   - Coloured lights make coloured shadows. An orange light on the left and a cyan one
#     on the right add up to about white on the floor where both reach it (eq. 26 sums
#     the lights per channel). The bunny hides the floor behind it from one light at a
#     time: in the orange light's shadow only the cyan light arrives, so that shadow is
#     cyan, and the cyan light's shadow is orange. Where the two shadows overlap, close
#     behind the bunny, neither light arrives: only the ambient term is left (eq. 20).
#   - The shadows are sharp, because point lights have no size (soft shadows would need
#     area lights and many shadow rays per point). --samples 4 smooths their edges and
#     those of the 16,301 triangles of the scan.
#   - A big mesh for a ray tracer: the triangles are put into a bounding volume
#     hierarchy (BVH) once, so that each ray is tested against a few of them, not all.
#
#     luxel render examples/bunny_shadows.yaml --renderer raytrace --samples 4 -o bunny_shadows.png
#     luxel render examples/bunny_shadows.yaml --shadows --samples 4 -o bunny_shadow_maps.png
#     luxel render examples/bunny_shadows.yaml -o bunny_no_shadows.png      # rasterized
camera:
  eye: [0, 4.2, 8.8]
  target: [0, 1.0, -0.6]
  fovy_degrees: 34
  near: 1
  far: 60
ambient: 0.06
background: [0.04, 0.045, 0.06]
lights:
  - {type: point, position: [-5.5, 6, 2.5], intensity: [10, 4.8, 1.0], d0: 1}    # orange, left
  - {type: point, position: [5.5, 6, 2.5], intensity: [1.0, 5.2, 8.4], d0: 1}     # cyan, right
materials:
  clay: {diffuse: [0.82, 0.8, 0.76], specular: 0.25, shininess: 30}
  floor: {diffuse: [0.62, 0.62, 0.62], specular: 0.05, shininess: 8}
meshes:
  bunny: {file: luxel:bun_zipper_res2.ply}
  floor: {primitive: plane, width: 40, depth: 40, segments: 20}
nodes:
  - {name: floor, mesh: floor, material: floor}
  - name: bunny
    mesh: bunny
    material: clay
    # The scan's box is x -0.095..0.061, y 0.033..0.187: scale by 20, then lift its
    # feet to y = 0 and centre it (as in bunny.yaml).
    transforms: [scale: 20, translate: [0.34, -0.66, 0]]
