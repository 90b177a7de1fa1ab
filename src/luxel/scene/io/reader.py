"""Reading a scene file: its text through YAML with marks (`marks`, with long arrays cut
out first: `arrays`), validated by the schema (`schema`), then built into a Scene
(`_Reader`): cameras, lights, textures, materials, meshes and the node graph, every
problem a located one-line LuxelError."""

import math
import os
import re
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import yaml

from ... import data
from ... import transforms as T
from ...errors import LuxelError
from ...geometry import Mesh, primitives
from ...shading.textures import Texture
from ..materials import Material
from ..scene import Node, Scene
from ..camera import Camera, OrthographicCamera
from ..lights import LIGHT_TYPES
from .arrays import _Arrays, _Fallback, _Numbers
from .errors import _got, _shorten, _suggest, _validate
from .marks import _check_nesting, _compose, _Document, _Loader, _Python, _read_text
from .schema import (_CAMERAS, MAX_VERTEX_INDEX, _CheckerTexture, _FileMesh, _FileTexture,
                     _InlineMesh, _Rotate, _Scale, _SceneSpec, _Translate)

#: Inline mesh fields that a long array is validated for as a whole, with numpy:
#: field -> (columns, integers). Entries are then as the schema's (pydantic) rules say.
_ARRAY_FIELDS = {"positions": (3, False), "normals": (3, False), "uvs": (2, False),
                 "faces": (3, True)}


def _as_array(values, columns, integers):
    """``values`` (lists of numbers) as an (n, columns) array when every entry is valid
    (finite numbers; for faces, integers in [0, MAX_VERTEX_INDEX]), else None."""
    try:
        a = np.array(values)
    except (ValueError, TypeError, OverflowError):
        return None
    if a.ndim != 2 or a.shape[1] != columns:
        return None
    if integers:
        if a.dtype.kind != "i" or (a < 0).any() or (a > MAX_VERTEX_INDEX).any():
            return None
        return a.astype(np.int64)
    if a.dtype.kind not in "if" or not np.isfinite(a).all():
        return None
    return a.astype(np.float64)


def _prepare(doc, data):
    """(data for the schema, {(mesh name, field): array}): the document's top level with
    every cut-out array (`_Numbers`) parsed. Long inline mesh arrays whose entries are all
    valid are checked with numpy and given to the schema as empty lists (pydantic's
    validation, element by element, is slow on a big mesh: docs/performance.md); any other array
    becomes the Python lists YAML would have made. A top-level key the schema does not
    know is refused at the key, so its value is not parsed at all."""
    if data is None:
        raise LuxelError(f"{doc.label}:1:1: (document): the file is empty (expected a mapping "
                         f"with keys such as camera, lights, materials, meshes, nodes)")
    if not isinstance(data, dict):
        raise doc.error((), f"expected a mapping at the top level (camera, lights, materials, "
                            f"meshes, nodes), got {_got(_plain_lists(data))}")
    fast = {}
    if doc.arrays is None:
        return data, fast
    data = {k: (None if k not in _SceneSpec.model_fields else v) for k, v in data.items()}
    meshes = data.get("meshes")
    if isinstance(meshes, dict):
        meshes = data["meshes"] = dict(meshes)
        for name, entry in meshes.items():
            if not isinstance(entry, dict) or "positions" not in entry:
                continue
            entry = meshes[name] = dict(entry)
            for field, (columns, integers) in _ARRAY_FIELDS.items():
                if isinstance(entry.get(field), _Numbers):
                    values = entry[field].tolist()
                    array = _as_array(values, columns, integers)
                    if array is None:
                        entry[field] = values
                    else:
                        entry[field], fast[(name, field)] = [], array
    return _plain_lists(data), fast


def _plain_lists(value):
    """``value`` with every `_Numbers` in it parsed into lists (a walk with a stack: the
    document may nest MAX_NESTING levels)."""
    if isinstance(value, _Numbers):
        return value.tolist()
    if not isinstance(value, (dict, list)):
        return value
    top = [value]
    stack = [(value, None, None)]
    done = {}
    while stack:
        item, parent, key = stack.pop()
        if isinstance(item, _Numbers):
            parent[key] = item.tolist()
            continue
        if id(item) in done:
            continue
        done[id(item)] = True
        pairs = item.items() if isinstance(item, dict) else enumerate(item)
        for k, v in list(pairs):
            if isinstance(v, (dict, list, _Numbers)):
                stack.append((v, item, k))
    return top[0]


_CLASSES = (Camera, OrthographicCamera, *LIGHT_TYPES.values())

#: A constructor's argument -> the file's key, where they differ (angles: the file's degrees)
_FILE_NAMES = {"angle": "degrees", **{f.attr: f.key for cls in (*_CLASSES, Material)
                                      for f in cls.FIELDS.values() if f.attr != f.key}}


def _kwargs(spec, skip=()):
    """Keyword arguments for a luxel constructor: given fields only, *_degrees in radians."""
    out = {}
    for name, value in spec:
        if value is None or name in skip:
            continue
        if name.endswith("_degrees"):
            name, value = name[: -len("_degrees")], math.radians(value)
        out[name] = value
    return out


class _Reader:
    def __init__(self, doc, spec, folder):
        self.doc, self.spec, self.folder = doc, spec, folder
        self.materials, self.meshes, self.textures = {}, {}, {}
        self.names = {}            # node name -> [(spec, path)]
        self.built = {}            # id(node spec) -> Node
        self.paths = {}            # id(node spec) -> path

    @contextmanager
    def luxel_errors(self, path):
        """Re-raise a luxel constructor's LuxelError at `path`, or at the key it names."""
        try:
            yield
        except LuxelError as e:
            message = str(e)
            m = re.match(r"^[\w.]+: (\w+)(?:\[(\d+)\])?", message)
            if m:
                key = _FILE_NAMES.get(m.group(1), m.group(1))
                if self.doc.has(path + (key,)):
                    path = path + (key,)
                    if m.group(2) is not None and self.doc.has(path + (int(m.group(2)),)):
                        path = path + (int(m.group(2)),)
            raise self.doc.error(path, message) from None

    def scene(self, scene_type):
        s = self.spec
        if s.camera is not None and s.cameras is not None:
            raise self.doc.error(("cameras",), "give 'camera' or 'cameras', not both", key=True)
        kwargs = {k: getattr(s, k) for k in ("ambient", "background") if getattr(s, k) is not None}
        with self.luxel_errors(()):
            scene = scene_type(**kwargs)
        cameras = {"default": s.camera} if s.camera is not None else (s.cameras or {})
        where = ("camera",) if s.camera is not None else ("cameras",)
        for name, cam in cameras.items():
            path = where if s.camera is not None else where + (name,)
            with self.luxel_errors(path):
                scene.cameras[name] = _CAMERAS[cam.type][1](**_kwargs(cam, skip=("type",)))
        for i, light in enumerate(s.lights or []):
            path = ("lights", i)
            if getattr(light, "d0", None) is not None and light.attenuation is not None:
                raise self.doc.error(path + ("attenuation",),
                                     "give d0 or attenuation, not both", key=True)
            with self.luxel_errors(path):
                scene.add_light(LIGHT_TYPES[light.type](**_kwargs(light, skip=("type",))))
        for name, tex in (s.textures or {}).items():
            self.textures[name] = self.texture(name, tex, ("textures", name))
        for name, mat in (s.materials or {}).items():
            path = ("materials", name)
            kwargs = _kwargs(mat)
            if mat.texture is not None:
                if mat.texture not in self.textures:
                    hint = (_suggest(mat.texture, list(self.textures)) if self.textures
                            else " (no textures are defined)")
                    raise self.doc.error(path + ("texture",),
                                         f"unknown texture {mat.texture!r}{hint}")
                kwargs["texture"] = self.textures[mat.texture]       # shared, not copied
            with self.luxel_errors(path):
                self.materials[name] = Material(**kwargs, name=name)
        scene.materials.update(self.materials)
        for name, mesh in (s.meshes or {}).items():
            self.meshes[name] = self.mesh(name, mesh, ("meshes", name))
        top = s.nodes or []
        self.check_nodes(top, ("nodes",))
        self.check_cycles(top, ("nodes",))
        for i, node in enumerate(top):
            scene.root.children.append(self.node(node, ("nodes", i)))
        return scene

    def load_file(self, name, path, loader):
        """``loader`` (Mesh.load, Texture.load) on a file named relative to the scene file,
        its errors located at ``path.file``."""
        try:
            shipped = data.resolve(name)           # `luxel:teapot.obj`: luxel.data's file
        except LuxelError as e:
            raise self.doc.error(path + ("file",), str(e).removeprefix("luxel.data: ")) from None
        file = Path(name)
        full = shipped or (file if file.is_absolute() else self.folder / file)
        shown = _got(name)
        try:
            exists = full.exists()
        except OSError as e:                        # a name too long for the system, ...
            raise self.doc.error(path + ("file",), f"cannot read {shown}: "
                                 f"{e.strerror or type(e).__name__}") from None
        if not exists:
            raise self.doc.error(path + ("file",), f"no such file {shown}")
        try:
            loaded = loader(full)
        except LuxelError as e:
            message = str(e).removeprefix(f"{full}: ")
            raise self.doc.error(path + ("file",), f"cannot load {shown}: {message}") from None
        except OSError as e:                        # a name too long for the system, ...
            raise self.doc.error(path + ("file",), f"cannot read {shown}: "
                                 f"{e.strerror or type(e).__name__}") from None
        if shipped:
            loaded.source = {**loaded.source, "file": name}     # written back as luxel:NAME
        return loaded

    def mesh(self, name, spec, path):
        if isinstance(spec, _FileMesh):
            mesh = self.load_file(spec.file, path, lambda f: Mesh.load(f, weld=bool(spec.weld)))
        elif isinstance(spec, _InlineMesh):
            with self.luxel_errors(path):
                mesh = Mesh(spec.positions, np.array(spec.faces, dtype=np.int64).reshape(-1, 3),
                            spec.normals, spec.uvs)
        else:
            with self.luxel_errors(path):
                mesh = getattr(primitives, spec.primitive)(**_kwargs(spec, skip=("primitive",)))
        mesh.name = name
        return mesh

    def texture(self, name, spec, path):
        if isinstance(spec, _FileTexture):
            texture = self.load_file(spec.file, path, Texture.load)
        elif isinstance(spec, _CheckerTexture):
            args = {k: v for k, v in spec.checker if v is not None}
            with self.luxel_errors(path + ("checker",)):
                texture = Texture.checker(**args)
        else:
            rows = spec.pixels
            width, channels = len(rows[0]), len(rows[0][0])
            for j, row in enumerate(rows):
                if len(row) != width:
                    raise self.doc.error(path + ("pixels", j), f"expected {width} texels (as "
                                         f"in the first row), got {len(row)}")
                for i, texel in enumerate(row):
                    if len(texel) != channels:
                        raise self.doc.error(path + ("pixels", j, i), f"expected {channels} "
                                             f"numbers (as in the first texel), got {len(texel)}")
            with self.luxel_errors(path + ("pixels",)):
                texture = Texture(np.array(rows, dtype=np.float64))
        texture.name = name
        return texture

    # --- nodes
    def check_nodes(self, specs, path):
        """Names index, and every mesh and material reference defined."""
        for i, s in enumerate(specs):
            p = path + (i,)
            self.paths[id(s)] = p
            if s.name is not None:
                self.names.setdefault(s.name, []).append((s, p))
            for what, table in (("mesh", self.meshes), ("material", self.materials)):
                ref = getattr(s, what)
                if ref is not None and ref not in table:
                    plural = {"mesh": "meshes", "material": "materials"}[what]
                    hint = _suggest(ref, list(table)) if table else f" (no {plural} are defined)"
                    raise self.doc.error(p + (what,), f"unknown {what} {ref!r}{hint}")
            self.check_nodes(s.children or [], p + ("children",))

    def target(self, s, p):
        """The node spec an `instance:` names."""
        found = self.names.get(s.instance)
        if not found:
            hint = _suggest(s.instance, list(self.names)) if self.names else " (no node has a name)"
            raise self.doc.error(p + ("instance",), f"unknown node {s.instance!r}{hint}")
        if len(found) > 1:
            lines = ", ".join(str(self.doc.locate(q)[0].line + 1) for _, q in found)
            raise self.doc.error(p + ("instance",), f"node name {s.instance!r} is ambiguous: "
                                 f"{len(found)} nodes have it (lines {lines})")
        return found[0][0]

    def check_cycles(self, specs, path):
        done, stack = set(), []

        def visit(s, p):
            if id(s) in done:
                return
            stack.append(s)
            for i, c in enumerate(s.children or []):
                visit(c, p + ("children", i))
            if s.instance is not None:
                t = self.target(s, p)
                if any(t is x for x in stack):
                    start = next(i for i, x in enumerate(stack) if x is t)
                    chain = [x.name for x in stack[start:] if x.name is not None]
                    raise self.doc.error(p + ("instance",), f"cycle: node {t.name!r} would "
                                         f"contain itself ({' -> '.join(chain + [t.name])})")
                visit(t, self.paths[id(t)])
            stack.pop()
            done.add(id(s))

        for i, s in enumerate(specs):
            visit(s, path + (i,))

    def transform(self, t, p):
        if isinstance(t, _Translate):
            return T.translate(*t.translate)
        if isinstance(t, _Scale):
            f = t.scale.factors
            if 0.0 in f:
                raise self.doc.error(p + ("scale", "factors"),
                                     f"scale factors must be non-zero, got {list(f)}")
            return T.scale(*f, about=t.scale.about)
        if isinstance(t, _Rotate):
            r = t.rotate
            if not any(r.axis):
                raise self.doc.error(p + ("rotate", "axis"), "the rotation axis must not be zero")
            return T.rotate(math.radians(r.degrees), r.axis, about=r.about)
        M = np.array(t.matrix, dtype=np.float64)
        if T._singular(M[:3, :3]):
            raise self.doc.error(p + ("matrix",), "the matrix's upper 3x3 is singular")
        return M

    def node(self, s, p):
        if s.instance is not None and s.model_fields_set == {"instance"}:
            t = self.target(s, p)
            return self.node(t, self.paths[id(t)])
        if id(s) in self.built:
            return self.built[id(s)]
        M = np.eye(4)
        for j, t in enumerate(s.transforms or []):
            M = self.transform(t, p + ("transforms", j)) @ M      # first entry acts first
        node = Node(self.meshes.get(s.mesh), self.materials.get(s.material), M, s.name)
        for i, c in enumerate(s.children or []):
            node.children.append(self.node(c, p + ("children", i)))
        if s.instance is not None:
            t = self.target(s, p)
            node.children.append(self.node(t, self.paths[id(t)]))
        self.built[id(s)] = node
        return node


def load_scene(path, scene_type=None, max_bytes=None):
    """Read the scene file at `path` (YAML or JSON, see the module docstring) into a
    Scene; any problem raises LuxelError with ``file:line:column: path: what``. A file
    larger than ``max_bytes`` (default `max_scene_bytes()`: MAX_SCENE_BYTES, or the
    LUXEL_MAX_SCENE_BYTES environment variable) is refused before it is read."""
    scene_type = Scene if scene_type is None else scene_type
    try:
        label = os.fspath(path)
    except TypeError:
        raise LuxelError(f"Scene.from_file: path must be a str or os.PathLike, "
                         f"got {type(path).__name__}") from None
    file = os.fsdecode(label)
    label = _shorten(file)                          # as messages name the file
    text = _read_text(file, max_bytes)
    if text.lstrip()[:1] in ("{", "["):
        text = text.replace("\t", " ")           # JSON's tabs: as _compose does
    arrays = _Arrays(text)
    short = arrays.cut()
    try:
        if short is text:
            raise _Fallback()
        try:
            _check_nesting(label, short)
        except LuxelError:
            raise _Fallback() from None             # to locate it in the file's own text
        root = yaml.compose(short, Loader=_Loader)
        doc = _Document(label, root, arrays)
        data, fast = _prepare(doc, None if root is None else _Python(doc).convert(root))
    except (_Fallback, yaml.YAMLError):        # parse the file as it is, errors and all
        _check_nesting(label, text)
        root = _compose(label, text)
        doc = _Document(label, root)
        data, fast = _prepare(doc, None if root is None else _Python(doc).convert(root))
    spec = _validate(doc, data, _SceneSpec)
    for (name, field), array in fast.items():
        setattr(spec.meshes[name], field, array)
    reader = _Reader(doc, spec, Path(os.path.abspath(file)).parent)
    scene = reader.scene(scene_type)
    if spec.animation is not None:
        from .animation import read_animation
        scene.animation = read_animation(doc, data["animation"], reader, scene)
    return scene

