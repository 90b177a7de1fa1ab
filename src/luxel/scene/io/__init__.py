"""Scene files: a whole `Scene` (cameras, lights, textures, materials, meshes, graph) in YAML.

JSON is valid YAML, so a ``.json`` file in the same structure is read as well, and
`save_scene` writes JSON when the file name ends in ``.json``. Reading uses only
PyYAML's safe machinery (no tag ever builds a Python object), and the whole document
is validated (pydantic models, unknown keys refused) before anything is built.

The format
----------
::

    camera:                      # one camera, or `cameras:` a mapping name -> camera
      type: perspective          # (default) or orthographic (with `height:` instead of fovy)
      eye: [0, 2, 8]
      target: [0, 0, 0]
      up: [0, 1, 0]              # default
      fovy_degrees: 45           # angles in scene files are always degrees (SPEC §1)
      near: 0.1
      far: 100
    ambient: [0.2, 0.2, 0.2]     # Ia, eq. (20): three numbers or one grey level
    background: [0, 0, 0]
    lights:
      - {type: point, position: [4, 5, 6], intensity: [1, 1, 1], d0: 1}
      - {type: point, position: [0, 3, 0], attenuation: [1, 0.1, 0.01]}   # instead of d0
      - {type: directional, direction: [0, -1, -1], intensity: 0.5}
      - {type: spot, position: [0, 4, 0], direction: [0, -1, 0], cutoff_degrees: 25, exponent: 8}
    textures:                    # images for materials (SPEC §5), shared by name
      wood: {file: img/wood.png}                         # relative to this file's folder
      board: {checker: {squares: 8, colors: [[1, 1, 1], [0, 0, 0]], texels_per_square: 8}}
      dots: {pixels: [[[1, 0, 0], [0, 1, 0]], [0.5, [0, 0, 1]]]}   # rows, top row first
    materials:
      red: {diffuse: [0.8, 0.1, 0.1], specular: 1, shininess: 64}      # ambient defaults to diffuse
      white: {ambient: 0.1, diffuse: 0.9, emission: [0, 0, 0]}
      floor:
        diffuse: 1                   # the texel colour multiplies ka and kd (modulate)
        texture: board               # a name from `textures:`
        texture_wrap: repeat         # repeat | clamp | mirror, or [s, t]: [repeat, clamp]
        texture_filter: trilinear    # nearest | bilinear | trilinear
        uv_scale: [4, 4]             # or one number; uv' = offset + R(rotation) S(scale) uv
        uv_offset: [0, 0]
        uv_rotation_degrees: 0
      glass: {diffuse: 0, specular: 0.5, shininess: 120, transparency: 0.9, ior: 1.5}
      mirror: {diffuse: 0.05, reflectivity: [0.9, 0.9, 0.9]}    # the ray tracer's keys
    meshes:
      ball: {primitive: sphere, radius: 1, slices: 48}   # the primitive's keyword arguments
      floor: {primitive: plane, width: 20, depth: 20}
      ground: {primitive: infinite_plane, normal: [0, 1, 0], offset: 0}   # no edges; planar uv
      bunny: {file: models/bunny.ply}                    # relative to this file's folder
      teapot: {file: luxel:teapot.obj, weld: true}       # shipped with luxel; normals welded
      tri: {positions: [[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces: [[0, 1, 2]]}  # + normals, uvs
    nodes:
      - {name: floor, mesh: floor, material: floor, transforms: [translate: [0, -1, 0]]}
      - name: pair
        material: red                # inherited by the children that name no material
        transforms:
          - rotate: {axis: y, degrees: 30}           # axis: x | y | z | [x, y, z]; about: optional
        children:
          - {mesh: ball, transforms: [translate: [-2, 0, 0]]}
          - name: big
            mesh: ball
            transforms:
              - scale: 2                             # or [sx, sy, sz]
              - scale: {factors: [1, 2, 1], about: [0, 1, 0]}   # with a fixed point
              - translate: [2, 0, 0]
              - matrix: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]  # rows
      - instance: big                # node `big` itself again (shared, not copied)
      - {name: big2, instance: big, transforms: [translate: [0, 3, 0]]}  # a new node over `big`

Transform order: a node's ``transforms`` list is the order in which the transforms are
applied to the object: the first entry acts first. So

    transforms: [scale: 2, translate: [1, 0, 0]]

is ``M = translate(1, 0, 0) @ scale(2)``: the origin goes to (1, 0, 0) and (1, 0, 0) to
(3, 0, 0), while ``[translate: [1, 0, 0], scale: 2]`` (``M = S @ T``) sends (1, 0, 0) to
(4, 0, 0). A child's world matrix is its parent's world matrix times its own:
``world(child) = world(parent) @ M(child)`` (SPEC §1).

Other rules:

- ``material:`` on a node is inherited by its descendants that give none; a top-level
  node without one gets ``Material()``. Meshes and materials are named once and may be
  used by any number of nodes (the same object is shared); so are textures, by any
  number of materials.
- ``file: luxel:NAME`` (a mesh or a texture) names a file that ships with luxel, in
  `luxel.data` (``lx.data.names()`` lists them: ``teapot.obj``, ``spot_triangulated.obj``,
  ``spot_texture.png``, ``bun_zipper_res2.ply``, ...), wherever luxel is installed. Any
  other ``file:`` is a path, relative to the scene file's folder unless absolute. The
  mesh's or texture's ``source["file"]`` is ``luxel:NAME`` as written, and `save_scene`
  writes it back so.
- A mesh from a file may add ``weld: true``: its normals are computed over positions
  welded where they are equal (`Mesh.load(path, weld=True)`), so seams of split vertices
  shade smooth.
- A texture is one of ``file:`` (an image `lx.Texture.load` reads: PNG, JPEG, ...),
  ``checker:`` (`lx.Texture.checker`'s arguments, all optional: ``squares`` 8,
  ``colors`` white and black, ``texels_per_square`` 8; ``checker: {}`` for all the
  defaults) or ``pixels:`` (rows of texels, the top row first as in an image file; a
  texel is [r, g, b], [r, g, b, a] or one grey level, in [0, 1]). The texture's ``name``
  is its key in ``textures:``.
- A material's texture keys are those of `Material` (``texture_wrap``,
  ``texture_filter``, ``uv_scale``, ``uv_offset``), with the rotation in degrees:
  ``uv_rotation_degrees``.
- ``reflectivity`` (kr) and ``transparency`` (kt), colours like ``diffuse`` (three
  numbers or one grey level, >= 0; default 0), and ``ior`` (the index of refraction
  inside the object, a number > 0; default 1) are the ray tracer's (SPEC §6:
  colour = local + kr · reflected + kt · refracted); the rasterizer ignores them.
- ``instance: <node name>`` reuses a named node (it must be the only node with that
  name). Alone in its entry, it *is* that node, placed a second time under this parent;
  with other keys (name, mesh, material, transforms, children) the entry is a new node
  that has the named one as its last child. A node that would contain itself is an
  error ("cycle").
- A single ``camera:`` becomes ``Scene.cameras["default"]``; with ``cameras:`` the first
  one listed is the default.
- Empty sections (``lights:`` with nothing after it) mean none.

Limits
------
A scene file is at most 64 MB (`MAX_SCENE_BYTES`; the environment variable
``LUXEL_MAX_SCENE_BYTES`` or ``load_scene(path, max_bytes=)`` sets another) and nests
lists and mappings at most 200 levels deep (`MAX_NESTING`); an inline face's vertex index
is at most 2^31 - 1; primitive counts are bounded by ``primitives.MAX_SEGMENTS``. Long
arrays of numbers are read without a YAML node per number (`_Arrays`), with the same
values and errors.

Errors
------
Every problem raises `LuxelError` with one line
``<file>:<line>:<column>: <path in document>: <what>``, line and column 1-based, of the
offending value (of the key, for unknown or conflicting keys; of the enclosing mapping,
for missing keys). The path is ``(document)`` for problems with the file as a whole. A
scene file that does not exist or cannot be read has no position: ``<file>: <what>``.
"""

from .marks import MAX_NESTING, MAX_SCENE_BYTES, max_scene_bytes
from .reader import load_scene
from .schema import MAX_VERTEX_INDEX
from .writer import save_scene

__all__ = ["load_scene", "save_scene", "MAX_SCENE_BYTES", "max_scene_bytes", "MAX_NESTING",
           "MAX_VERTEX_INDEX"]
