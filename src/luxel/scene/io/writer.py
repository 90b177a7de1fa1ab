"""Writing a scene file (`save_scene`): a Scene as the document `load_scene` reads back
to the same scene (exact numbers, angles as the shortest degrees that read back to the
same radians, unit vectors that survive renormalisation), atomically."""

import json
import math
import os
import re
from pathlib import Path

import numpy as np
import yaml

from ... import data
from ...errors import LuxelError
from ...geometry import Mesh
from ...atomic import atomic_write
from ...shading.textures import Texture
from ..lights import LIGHT_TYPES
from ..materials import Material
from .marks import _Dumper
from .schema import _CAMERAS, _LIGHT_SPECS, _PRIMITIVES, _CheckerArgs

def _exact_degrees(radians):
    """Degrees d with math.radians(d) == radians when a nearby double has it: the one with
    the fewest decimals (30.0, not 29.999999999999996) when several have it."""
    d = math.degrees(radians)
    if math.isfinite(d):
        for digits in range(16):
            short = round(d, digits)
            if math.radians(short) == radians:
                return short
    if math.radians(d) == radians:
        return d
    for direction in (math.inf, -math.inf):
        x = d
        for _ in range(8):
            x = math.nextafter(x, direction)
            if math.radians(x) == radians:
                return x
    return d


def _stable_units(d, renormalise):
    """Rows w with ``renormalise(w) == d`` exactly, so a unit vector survives the reader's
    renormalisation bit for bit: d itself where that holds, else the first odd multiple
    c·d that does (a direction's length does not matter; d where none is found)."""
    d = np.atleast_2d(np.asarray(d, dtype=np.float64))
    w = d.copy()
    todo = ~np.all(renormalise(w) == d, axis=1)
    for c in range(3, 200, 2):
        if not todo.any():
            break
        trial = w.copy()
        trial[todo] = d[todo] * c
        ok = todo & np.all(renormalise(trial) == d, axis=1)
        w[ok] = trial[ok]
        todo &= ~ok
    return w


def _plain(v):
    """numpy scalars and arrays as Python numbers and lists."""
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v


_INLINE_TEXELS = 256          # a texture without a source and at most this many texels is
                              # written inline (`pixels:`); a bigger one as a PNG beside the file
_DEFAULT_MATERIAL = Material()


def _deep_plain(v):
    """_plain, through lists, tuples and dicts."""
    v = _plain(v)
    if isinstance(v, (list, tuple)):
        return [_deep_plain(x) for x in v]
    if isinstance(v, dict):
        return {k: _deep_plain(x) for k, x in v.items()}
    return v


_CAMERA_TYPES = {cls: name for name, (_, cls) in _CAMERAS.items()}


def _value(obj, f, value):
    """A field's value as the file writes it, exact: degrees that read back to the same
    radians, a unit vector that survives the reader's renormalisation, and a colour, pair
    or wrap mode that is only written when changed as one value when its parts are equal."""
    if f.unit == "degrees":
        return _exact_degrees(value)
    if f.kind == "number":
        return float(value)
    if f.kind == "count":
        return int(value)
    if f.kind == "unit":
        return _stable_units(value, lambda w: np.array(
            [getattr(type(obj)(**{f.attr: row}), f.attr) for row in w]))[0].tolist()
    if f.kind in ("filter", "name"):
        return value
    parts = list(value) if f.kind == "wrap" else value.tolist()
    if f.written == "changed" and f.kind != "pair" and all(p == parts[0] for p in parts):
        return parts[0]
    return parts


def _unique(name, default, taken):
    """``name`` (``default`` unless it is a non-empty str), made unique among the names
    ``taken`` by a suffix _2, _3, ...; added to them."""
    base = name if isinstance(name, str) and name else default
    name, k = base, 1
    while name in taken:
        k += 1
        name = f"{base}_{k}"
    taken.add(name)
    return name


class _Writer:
    def __init__(self, scene, folder, stem="scene"):
        self.scene, self.folder, self.stem = scene, folder, stem
        self.materials, self.meshes, self.textures = {}, {}, {}     # id -> (name, entry)
        self.mesh_names, self.texture_names, self.image_names = set(), set(), set()
        self.images = []              # (file name in folder, uint8 image) to write beside
        self.written = set()

    def document(self):
        s = self.scene
        doc = {}
        cameras = getattr(s, "cameras", None) or {}
        if not isinstance(cameras, dict):
            raise LuxelError(f"Scene.to_file: cameras must be a dict name -> Camera, "
                             f"got {type(cameras).__name__}")
        entries = {}
        for name, cam in cameras.items():
            if not isinstance(name, str):
                raise LuxelError(f"Scene.to_file: camera names must be str, got {name!r}")
            entries[name] = self.camera(name, cam)
        if list(entries) == ["default"]:
            doc["camera"] = entries["default"]
        elif entries:
            doc["cameras"] = entries
        doc["ambient"] = s.ambient.tolist()
        doc["background"] = s.background.tolist()
        doc["lights"] = [self.light(i, light) for i, light in enumerate(s.lights)]
        self.name_counts = self.count_names()
        root = s.root
        plain_root = (root.mesh is None and root.material is None
                      and np.array_equal(root.transform, np.eye(4)))
        if plain_root:
            nodes = [self.node(c, set()) for c in root.children]
        else:
            nodes = [self.node(root, set())]
        animation = getattr(s, "animation", None)
        if animation is not None:          # before the materials: it may name one more
            from .animation import write_animation
            animation = write_animation(animation, s, self)
        if self.textures:
            doc["textures"] = {name: entry for name, entry in self.textures.values()}
        doc["materials"] = {name: entry for name, entry in self.materials.values()}
        doc["meshes"] = {name: entry for name, entry in self.meshes.values()}
        doc["nodes"] = nodes
        if animation is not None:
            doc["animation"] = animation
        return doc

    def camera(self, name, cam):
        kind = _CAMERA_TYPES.get(type(cam))
        if kind is None:
            raise LuxelError(f"Scene.to_file: cameras[{name!r}] is a {type(cam).__name__}; "
                             f"scene files hold Camera and OrthographicCamera")
        return {"type": kind, **self.fields(cam, type(cam).FIELDS)}

    def light(self, i, light):
        names = [n for n, cls in LIGHT_TYPES.items() if type(light) is cls and n in _LIGHT_SPECS]
        if not names:
            raise LuxelError(f"Scene.to_file: lights[{i}] is a {type(light).__name__}, which "
                             f"scene files do not know (LIGHT_TYPES: {', '.join(LIGHT_TYPES)})")
        return {"type": names[0], **self.fields(light, type(light).FIELDS)}

    def material(self, m):
        if id(m) not in self.materials:
            name = f"material_{len(self.materials) + 1}"
            entry = self.fields(m, Material.FIELDS, _DEFAULT_MATERIAL, name)
            if m.ambient is m.diffuse:     # ka follows kd (also where a track animates kd)
                entry.pop("ambient", None)
            self.materials[id(m)] = (name, entry)
        return self.materials[id(m)][0]

    def fields(self, obj, fields, default=None, name=None):
        """The entry of ``obj`` (a camera, light or material) by its field table: every
        field written 'always', and those written when 'changed' that differ from
        ``default``'s, each exactly (see `_value`). ``name``: the material's, for a
        texture's errors."""
        entry = {}
        for f in fields.values():
            if f.unchanged(obj, default):
                continue
            value = getattr(obj, f.attr)
            if f.key == "texture":
                entry[f.key] = self.texture(value, name)
            elif f.key == "d0":                 # d0, or the general triple when it is not one
                kc, kl, kq = obj.attenuation.tolist()
                entry.update({"d0": kc} if kl == 1.0 and kq == 0.0 else
                             {"attenuation": [kc, kl, kq]})
            elif f.key != "attenuation":
                entry[f.key] = _value(obj, f, value)
        return entry

    def texture(self, tex, material_name):
        if not isinstance(tex, Texture):
            raise LuxelError(f"Scene.to_file: the texture of a material ({material_name}) is a "
                             f"{type(tex).__name__}, not a luxel Texture")
        if id(tex) in self.textures:
            return self.textures[id(tex)][0]
        name = _unique(tex.name, "texture", self.texture_names)
        source = getattr(tex, "source", None) or {}
        checker = source.get("checker") if set(source) == {"checker"} else None
        if set(source) == {"file"}:
            entry = {"file": self.file_name(source["file"])}
        elif isinstance(checker, dict) and set(checker) <= set(_CheckerArgs.model_fields):
            entry = {"checker": _deep_plain(checker)}
        else:
            image = np.asarray(tex.levels[0], dtype=np.float64)[::-1]     # row 0 at the top
            if (image[:, :, 3] == 1.0).all():
                image = image[:, :, :3]
            if tex.width * tex.height <= _INLINE_TEXELS:
                grey = image.shape[2] == 3 and (image == image[:, :, :1]).all()
                # exact: the float32 texels as doubles; one number for a grey texel
                entry = {"pixels": (image[:, :, 0] if grey else image).tolist()}
            else:
                entry = {"file": self.image_file(name)}
                self.images.append((entry["file"], np.round(np.clip(image, 0, 1) * 255)
                                    .astype(np.uint8)))
        self.textures[id(tex)] = (name, entry)
        return name

    def file_name(self, file):
        """How the new scene file names a mesh or image file: ``luxel:NAME`` as it was
        read, else its path relative to the new file's folder."""
        if isinstance(file, str) and file.startswith(data.SCHEME):
            return file                         # loaded as `luxel:NAME`: stays so
        file = os.path.abspath(os.fspath(file))
        try:
            return Path(os.path.relpath(file, self.folder)).as_posix()
        except ValueError:                      # another drive (Windows): keep it absolute
            return file

    def image_file(self, name):
        """`<scene stem>.<texture name>.png`, made safe as a file name and unique."""
        safe = re.sub(r"[^\w.-]", "_", name).strip(".") or "texture"
        file, k = f"{self.stem}.{safe}.png", 1
        while file.lower() in self.image_names:
            k += 1
            file = f"{self.stem}.{safe}_{k}.png"
        self.image_names.add(file.lower())
        return file

    def mesh(self, mesh):
        if id(mesh) in self.meshes:
            return self.meshes[id(mesh)][0]
        name = _unique(mesh.name, "mesh", self.mesh_names)
        source = getattr(mesh, "source", None) or {}
        primitive = _PRIMITIVES.get(source.get("primitive"))
        if primitive is not None and set(source) <= set(primitive.model_fields):
            entry = {k: _plain(v) for k, v in source.items()}
        elif "file" in source:
            entry = {"file": self.file_name(source["file"])}
            if source.get("weld"):
                entry["weld"] = True
        else:
            normals = _stable_units(mesh.normals,
                                    lambda w: Mesh(mesh.positions, mesh.faces, w).normals)
            entry = {"positions": mesh.positions.tolist(), "faces": mesh.faces.tolist(),
                     "normals": normals.tolist()}
            if mesh.uvs is not None:
                entry["uvs"] = mesh.uvs.tolist()
        self.meshes[id(mesh)] = (name, entry)
        return name

    def count_names(self):
        """How many distinct Node objects carry each name; refuses a cyclic graph."""
        counts, seen = {}, set()

        def walk(node, active):
            if id(node) in active:
                raise LuxelError(f"Scene.to_file: the scene graph has a cycle: node "
                                 f"{node.name or node!r} contains itself")
            if id(node) in seen:
                return
            seen.add(id(node))
            if node.name is not None:
                counts[str(node.name)] = counts.get(str(node.name), 0) + 1
            active.add(id(node))
            for c in node.children:
                walk(c, active)
            active.discard(id(node))

        walk(self.scene.root, set())
        return counts

    def node(self, node, active):
        if id(node) in self.written and node.name is not None \
                and self.name_counts.get(str(node.name)) == 1:
            return {"instance": str(node.name)}
        self.written.add(id(node))
        entry = {}
        if node.name is not None:
            entry["name"] = str(node.name)
        if node.mesh is not None:
            entry["mesh"] = self.mesh(node.mesh)
        if node.material is not None:
            entry["material"] = self.material(node.material)
        M = node.transform
        if np.array_equal(M[:, :3], np.eye(4)[:, :3]):      # a pure translation (or none)
            if M[:3, 3].any():
                entry["transforms"] = [{"translate": M[:3, 3].tolist()}]
        else:
            entry["transforms"] = [{"matrix": M.tolist()}]
        if node.children:
            entry["children"] = [self.node(c, active) for c in node.children]
        return entry


def save_scene(scene, path):
    """Write `scene` to `path` atomically (a temporary file beside it, then a rename): YAML,
    or JSON when the name ends in .json. `load_scene` of the result gives the same scene:
    each node's transform is written as one exact ``matrix:`` (``translate:`` when it is a
    pure translation), meshes by their ``source`` (primitive parameters, or the file path
    relative to the new file's folder) or as inline arrays, materials under generated names
    (one per distinct object), and a node met twice as ``instance:`` when its name is
    unique (else written again). Meshes and materials no node uses are not written.

    Textures are written once each, under their ``name`` (made unique), by their
    ``source``: the image file (its path relative to the new file's folder) or the checker
    parameters. A texture without a source (made from an array) is written inline as
    ``pixels:`` when it has at most 256 texels (exact: the float32 texels as numbers), and
    otherwise saved beside the scene file as ``<scene stem>.<texture name>.png``
    (atomically, before the scene file) and referenced by ``file:``. A PNG holds 8 bits
    per channel: the texels come back exactly when they are k/255 (any texture made from
    uint8 data), else rounded to the nearest k/255 (a texel's alpha stays on its side of
    0.5).
    A material's texture keys are written only when they differ from `Material`'s
    defaults, the rotation (like a camera's fovy and a spot's cutoff) as the shortest
    degrees that read back to the same radians. Every angle made from degrees
    (``math.radians(d)``) has such degrees, but about 9% of arbitrary doubles have none
    (``math.radians`` multiplies by pi/180, which skips some doubles): those come back one
    unit in the last place away."""
    label = os.fsdecode(os.fspath(path))
    target = Path(label)
    folder = Path(os.path.abspath(label)).parent
    if not folder.is_dir():
        raise LuxelError(f"{label}: folder {folder} does not exist")
    writer = _Writer(scene, folder, target.stem)
    doc = writer.document()
    if target.suffix.lower() == ".json":
        text = json.dumps(doc, indent=2) + "\n"
    else:
        text = "# luxel scene file\n" + yaml.dump(doc, Dumper=_Dumper, sort_keys=False,
                                                  allow_unicode=True, width=100)
    for file, image in writer.images:            # before the scene file that names them
        atomic_write(folder / file, lambda fh, image=image: _save_png(fh, image))
    atomic_write(target, lambda fh: fh.write(text.encode("utf-8")))


def _save_png(fh, image):
    from PIL import Image

    Image.fromarray(image, "RGBA" if image.shape[2] == 4 else "RGB").save(fh, format="PNG")
