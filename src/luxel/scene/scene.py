"""The scene graph: nodes with transforms, meshes and materials, and the lights.

``Scene.flatten`` walks the graph with a matrix stack (push on the way down, pop on
the way up) and returns one world-space ``DrawList`` — the input of both renderers.
"""

from dataclasses import dataclass, replace

import numpy as np

from .. import _check
from .. import transforms as T
from .._numba.buffers import aligned_empty
from ..errors import LuxelError
from ..geometry import Mesh
from ..geometry.mesh import concatenate
from ..shading.textures import pack_textures
from .lights import Light, pack_lights
from .materials import DEFAULT_MATERIAL, Material


def _matrix(owner, transform):
    if transform is None:
        return np.eye(4)
    M = np.asarray(transform, dtype=np.float64)
    if M.shape != (4, 4):
        raise LuxelError(f"{owner}: transform must be a 4x4 matrix, got shape {M.shape}")
    if not np.all(np.isfinite(M)):
        raise LuxelError(f"{owner}: transform must be finite")
    return M


def _transform_normals(M, normals):
    """Unit normals (V, 3) by the inverse transpose of M (SPEC §2), renormalised.

    When M is a rotation times a uniform scale, every normal changes length by the same
    factor, so one division replaces a norm per vertex.
    """
    N = T.normal_matrix(M)
    n = normals @ N.T
    gram = N.T @ N
    if np.allclose(gram, gram[0, 0] * np.eye(3), rtol=0, atol=1e-12 * gram[0, 0]):
        return n / np.sqrt(gram[0, 0])
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)


class Node:
    """A scene-graph node: a local ``transform`` (4x4, applied to the node and its children),
    an optional ``mesh`` and ``material`` (``None``: inherit the parent's), and children."""

    def __init__(self, mesh=None, material=None, transform=None, name=None):
        if mesh is not None and not isinstance(mesh, Mesh):
            raise LuxelError(f"Node: mesh must be a luxel Mesh, got {type(mesh).__name__}")
        if material is not None and not isinstance(material, Material):
            raise LuxelError(f"Node: material must be a luxel Material, got {type(material).__name__}")
        self.mesh = mesh
        self.material = material
        self.transform = _matrix("Node", transform)
        self.name = name
        self.children = []

    def add(self, mesh=None, material=None, transform=None, name=None):
        """Attach and return a child node; its transform is relative to this node."""
        child = Node(mesh, material, transform, name)
        self.children.append(child)
        return child

    def walk(self, stack=None, material=DEFAULT_MATERIAL, paths=False):
        """Yield ``(node, world_matrix, material)`` for this node and its descendants, depth
        first, the material inherited from the nearest node that gives one. With
        ``paths=True``, ``(node, world_matrix, material, path)``: ``path`` the ((index among
        its parent's children, node), ...) of every node from below this one down to it."""
        yield from self._walk(stack if stack is not None else T.MatrixStack(), material,
                              () if paths else None, set())

    def _walk(self, stack, material, path, active):
        if id(self) in active:  # a node shared by two parents is fine; one inside itself not
            raise LuxelError(f"Scene: the scene graph has a cycle: node {self.name or self!r} "
                             f"contains itself")
        active.add(id(self))
        with stack.pushed():
            stack.mult(self.transform)
            material = self.material or material
            yield (self, stack.top, material) if path is None else (self, stack.top, material,
                                                                    path)
            for i, child in enumerate(self.children):
                yield from child._walk(stack, material, None if path is None
                                       else path + ((i, child),), active)
        active.discard(id(self))

    def __repr__(self):
        what = self.name or (self.mesh.name if self.mesh is not None else None) or "group"
        return f"Node({what!r}, {len(self.children)} children)"


VERTEX_POSITION = 0  # columns of DrawList.vertices: x, y, z
VERTEX_NORMAL = 3    # nx, ny, nz
VERTEX_UV = 6        # u, v


@dataclass
class DrawList:
    """The scene in world space, all meshes concatenated — what a renderer consumes.

    positions, normals: float64 (V, 3); uvs: float64 (V, 2) (zeros where a mesh has none);
    faces: int32 (F, 3) into the vertex arrays; face_material: int32 (F,) into
    materials, float64 (M, MATERIAL_SIZE); lights: float64 (L, LIGHT_SIZE); ambient: (3,);
    textures: the Textures the materials' MAT_TEXTURE entries index;
    parts: one (node, world matrix, first face, end face) per mesh-bearing node, in order;
    face_flat: bool (F,), faces of meshes marked flat (shaded with their face normal by the
    ray tracer); vertices: float64 (V, 8), the same positions, normals and uvs interleaved
    (columns VERTEX_POSITION, VERTEX_NORMAL, VERTEX_UV), one 64-byte cache line per vertex:
    what shading reads at a face's corners, so a corner costs one line, not three (built
    from the other three when not given); packed_textures: the textures as the kernels
    read them, (texels, table, n_levels) of ``pack_textures`` and has_alpha bool
    (n_textures,) (packed from ``textures`` when not given).
    """

    positions: np.ndarray
    normals: np.ndarray
    uvs: np.ndarray
    faces: np.ndarray
    face_material: np.ndarray
    materials: np.ndarray
    lights: np.ndarray
    ambient: np.ndarray
    textures: list
    parts: list
    face_flat: np.ndarray
    vertices: np.ndarray = None
    packed_textures: tuple = None

    def __post_init__(self):
        if self.vertices is None:
            self.vertices = interleave_vertices(self.positions, self.normals, self.uvs)
        if self.packed_textures is None:
            self.packed_textures = pack_for_kernels(self.textures)

    def for_camera(self, camera, aspect):
        """This DrawList as the rasterizer draws it through ``camera``: each infinite plane
        (``primitives.infinite_plane``, whose mesh is a stand-in square) becomes the quad
        of its plane that covers what the camera sees — the bounding rectangle, in the
        plane's (u, v), of the view frustum's eight corners projected onto the plane (the
        frustum's section lies inside it), with those (u, v). The rasterizer's clipping
        then cuts it to the frustum. Without infinite planes, this DrawList itself."""
        planes = [(M, start) for node, M, start, end in self.parts
                  if (node.mesh.source or {}).get("primitive") == "infinite_plane"]
        if not planes:
            return self
        ndc = np.array([[x, y, z, 1.0] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        corners = ndc @ np.linalg.inv(camera.projection_matrix(aspect) @ camera.view_matrix()).T
        corners = corners[:, :3] / corners[:, 3:]
        positions, uvs = self.positions.copy(), self.uvs.copy()
        for M, start in planes:
            # The stand-in's corners 0, 1, 3 are origin + (u, v) for (-1/2, -1/2), (1/2, -1/2)
            # and (-1/2, 1/2) in the plane's frame (geometry.primitives.infinite_plane).
            i = self.faces[start]
            a, b, d = (self.positions[k] for k in (i[0], i[1], self.faces[start + 1][2]))
            U, V = b - a, d - a
            origin = a + 0.5 * (U + V)
            G = np.linalg.inv([[U @ U, U @ V], [U @ V, V @ V]])
            uv = ((corners - origin) @ np.stack([U, V], 1)) @ G   # frame coordinates
            lo, hi = uv.min(0), uv.max(0)
            square = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
            vertex = [i[0], i[1], i[2], self.faces[start + 1][2]]
            positions[vertex] = origin + square[:, :1] * U + square[:, 1:] * V
            uvs[vertex] = square
        return replace(self, positions=positions, uvs=uvs, vertices=None)


def pack_for_kernels(textures):
    """pack_textures(textures) and each texture's has_alpha, bool (n_textures,) ([False]
    with none): what both renderers' kernels take."""
    return pack_textures(textures) + (np.array([t.has_alpha for t in textures] or [False]),)


def interleave_vertices(positions, normals, uvs):
    """positions (V, 3), normals (V, 3), uvs (V, 2) → float64 (V, 8), read-only, one row per
    vertex on its own 64-byte cache line (columns VERTEX_POSITION, VERTEX_NORMAL, VERTEX_UV)."""
    vertices = aligned_empty((len(positions), 8))
    vertices[:, VERTEX_POSITION:VERTEX_POSITION + 3] = positions
    vertices[:, VERTEX_NORMAL:VERTEX_NORMAL + 3] = normals
    vertices[:, VERTEX_UV:VERTEX_UV + 2] = uvs
    vertices.flags.writeable = False
    return vertices


def _concatenate(nodes, material_index):
    """World-space vertex and face arrays of ``(node, world matrix, material)`` triples:
    (positions (V, 3), normals (V, 3), uvs (V, 2), faces int32 (F, 3), face_material
    int32 (F,), face_flat bool (F,), parts, vertices (V, 8): see DrawList), each array
    read-only."""
    meshes, face_material, face_flat, parts = [], [], [], []
    base_face = 0
    for node, M, material in nodes:
        mesh = node.mesh
        # A mirroring transform turns counter-clockwise faces clockwise: keep them front-facing.
        corners = mesh.faces[:, ::-1] if np.linalg.det(M[:3, :3]) < 0 else mesh.faces
        meshes.append((T.transform_points(M, mesh.positions), _transform_normals(M, mesh.normals),
                       mesh.uvs, corners))
        face_material.append(np.full(len(mesh.faces), material_index[id(material)], np.int32))
        face_flat.append(np.full(len(mesh.faces), mesh.flat))
        parts.append((node, M, base_face, base_face + mesh.triangle_count))
        base_face += mesh.triangle_count
    positions, normals, uvs, faces = concatenate(meshes, uvs_always=True)
    arrays = (positions, normals, uvs, faces.astype(np.int32),
              np.concatenate(face_material) if nodes else np.zeros(0, np.int32),
              np.concatenate(face_flat) if nodes else np.zeros(0, bool))
    for a in arrays:
        a.flags.writeable = False
    return (*arrays, parts, interleave_vertices(*arrays[:3]))


class Scene:
    """Meshes placed by a scene graph, lit by lights, over an ambient intensity Ia (eq. 20).

    ``cameras`` maps names to cameras (insertion-ordered; the first is the default one);
    it starts empty. ``materials`` maps names to the materials a scene file defines (in
    the file's order, used by a node or not; what ``luxel info`` lists); it starts empty. ``Scene.from_file`` / ``to_file`` read and write scene files
    (YAML or JSON, see ``luxel.scene.io``).
    """

    def __init__(self, ambient=(0.2, 0.2, 0.2), background=(0.0, 0.0, 0.0)):
        self.ambient = _check.colour("Scene", "ambient", ambient)
        self.background = _check.colour("Scene", "background", background)
        self.root = Node(name="root")
        self.lights = []
        self._geometry = None  # (key, arrays) cached by flatten
        self._packed_textures = ([], pack_for_kernels([]))  # (textures, packed), by flatten
        self.cameras = {}
        self.materials = {}
        self.animation = None  # a luxel.animation.Animation, or None: a still

    def at(self, frame):
        """The scene at ``frame`` of its ``animation`` (0 <= frame < frames; only 0 for a
        still): a new Scene whose animated nodes, cameras, lights and materials carry the
        frame's values, sharing everything else with this one (see luxel.animation)."""
        from ..animation import scene_at
        return scene_at(self, frame)

    @classmethod
    def from_file(cls, path):
        """Read a scene file (YAML or JSON; format in ``luxel.scene.io``). Any problem
        raises LuxelError with one line ``file:line:column: path.in.document: what``."""
        from .io import load_scene
        return load_scene(path, cls)

    @classmethod
    def load_model(cls, path):
        """A scene holding the mesh file at ``path`` (OBJ, PLY, STL, OFF, glTF/GLB) with the
        file's own materials (OBJ's MTL, glTF's base colour and texture) and a key-and-fill
        pair of lights; no camera (``luxel.scene.framing.auto_camera(scene)`` frames it). See
        ``luxel.scene.model``. `Mesh.load` reads the same file as one bare Mesh."""
        from . import model
        return model.load_model(path, cls)

    def to_file(self, path):
        """Write this scene to ``path`` (YAML, or JSON for a .json name), atomically, so
        that ``Scene.from_file`` gives the same scene back."""
        from .io import save_scene
        save_scene(self, path)

    def add(self, mesh=None, material=None, transform=None, name=None):
        """Add a top-level node (``Node.add`` nests); returns it."""
        return self.root.add(mesh, material, transform, name)

    def add_light(self, light):
        """Add a light (world space); returns it."""
        if not isinstance(light, Light):
            raise LuxelError(f"Scene.add_light: expected a PointLight, DirectionalLight or SpotLight, "
                             f"got {type(light).__name__}")
        self.lights.append(light)
        return light

    def nodes(self):
        """``(node, world_matrix, material)`` for every node that has a mesh."""
        return [(n, M, m) for n, M, m in self.root.walk() if n.mesh is not None]

    def flatten(self):
        """One world-space DrawList of every mesh in the graph.

        The geometry (positions, normals, uvs, faces, face materials) is cached and
        reused while the graph holds the same meshes, world matrices and materials in the
        same order — meshes are read-only, so that is all it depends on. Materials, lights
        and the ambient are packed afresh every time (they may be edited in place).
        """
        materials, material_index, textures, texture_index = [], {}, [], {}
        nodes = self.nodes()
        for _, _, material in nodes:
            if id(material) not in material_index:
                material_index[id(material)] = len(materials)
                tex = material.texture
                if tex is not None and id(tex) not in texture_index:
                    texture_index[id(tex)] = len(textures)
                    textures.append(tex)
                materials.append(material.pack(texture_index.get(id(tex), -1)))
        materials = np.stack(materials) if materials else np.stack([DEFAULT_MATERIAL.pack()])
        key = [(id(node.mesh), node.mesh.flat, M.tobytes(), material_index[id(m)])
               for node, M, m in nodes]
        if self._geometry is None or self._geometry[0] != key:
            self._geometry = (key, _concatenate(nodes, material_index))
        (positions, normals, uvs, faces, face_material, face_flat, parts,
         vertices) = self._geometry[1]
        # Packing copies every mip level (22 MB for a 1024x1024 texture): once per set of
        # textures, which cannot change (a Texture's levels are read-only).
        cached = self._packed_textures[0]
        if len(cached) != len(textures) or any(a is not b for a, b in zip(cached, textures)):
            self._packed_textures = (textures, pack_for_kernels(textures))
        return DrawList(positions, normals, uvs, faces, face_material, materials,
                        pack_lights(self.lights), self.ambient, textures, parts, face_flat,
                        vertices, self._packed_textures[1])

    def __repr__(self):
        return f"Scene({len(self.nodes())} meshes, {len(self.lights)} lights)"
