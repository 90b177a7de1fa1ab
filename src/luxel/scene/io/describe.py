"""What ``luxel info`` prints about a loaded scene: its cameras (or the automatic one),
lights, materials, the meshes drawn and every node that draws one (its path in the graph,
its material and whether it is inherited), the totals and the world bounding box — as
plain data (`describe_scene`, ``--json``) and as text (`format_scene_info`)."""

import math

from ..framing import auto_camera, world_bounds
from ..lights import LIGHT_TYPES
from ..materials import DEFAULT_MATERIAL, Material

def _fmt(x):
    """A number for people: up to 4 significant digits, no '-0'."""
    text = f"{float(x):.4g}"
    return "0" if text in ("-0", "0") else text


def _vec(v):
    return "(" + ", ".join(_fmt(x) for x in v) + ")"


def _plain_list(v):
    return [float(x) for x in v]


def _drawn_nodes(scene):
    """[(path, node, world matrix, material, inherited)] for every node with a mesh, in
    drawing order (`Node.walk`'s). ``path`` names the node in the graph: node names joined
    by '/', ``[i]`` for an unnamed node (its index among its parent's children); the root
    is 'root'. ``inherited`` is None for a node whose material is its own, 'parent' when
    it comes from an ancestor, 'default' when no node on the way gives one."""
    root = scene.root
    out = []
    for node, world, material, path in root.walk(paths=True):
        if node.mesh is None:
            continue
        label = "/".join(n.name if n.name else f"[{i}]" for i, n in path) or "root"
        ancestors = [root] + [n for _, n in path[:-1]] if path else []
        inherited = (None if node.material is not None
                     else "parent" if any(n.material is not None for n in ancestors)
                     else "default")
        out.append((label, node, world, material, inherited))
    return out


def _fields_info(obj, fields, default=None):
    """{key: value} of the fields of ``obj``'s table that ``luxel info`` shows: every one
    written 'always', and those written when 'changed' that differ from ``default``'s
    (numbers as floats, angles in degrees; a texture as ``textured: true``; a light's
    fall-off as ``attenuation: {d0}`` or ``{kc, kl, kq}``)."""
    info = {}
    for f in fields.values():
        if not f.shown or f.key == "attenuation" or f.unchanged(obj, default):
            continue
        value = getattr(obj, f.attr)
        if f.key == "texture":
            info["textured"] = True
        elif f.key == "d0":
            kc, kl, kq = (float(x) for x in obj.attenuation)
            info["attenuation"] = {"d0": kc} if (kl, kq) == (1.0, 0.0) else \
                {"kc": kc, "kl": kl, "kq": kq}
        elif f.unit == "degrees":
            info[f.key] = math.degrees(value)
        elif f.kind == "number":
            info[f.key] = float(value)
        elif f.kind == "count":
            info[f.key] = int(value)
        else:
            info[f.key] = _plain_list(value)
    return info


def _camera_info(name, camera, default):
    return {"name": name, "default": default,
            "type": "orthographic" if camera.orthographic else "perspective",
            **_fields_info(camera, type(camera).FIELDS)}


def _light_info(light):
    kind = next((n for n, cls in LIGHT_TYPES.items() if type(light) is cls),
                type(light).__name__)
    return {"type": kind, **_fields_info(light, type(light).FIELDS)}


def _material_info(material):
    return _fields_info(material, Material.FIELDS, DEFAULT_MATERIAL)


def _mesh_source(mesh):
    source = getattr(mesh, "source", None) or {}
    if "primitive" in source:
        args = ", ".join(f"{k}={_fmt(v) if isinstance(v, float) else v}"
                         for k, v in source.items() if k != "primitive")
        return f"{source['primitive']}({args})"
    if "file" in source:
        return f"file {source['file']}"
    return "inline arrays"


def describe_scene(scene, label):
    """What a loaded scene file holds, as plain data (what ``luxel info --json`` prints)."""
    drawn = _drawn_nodes(scene)
    defined = list(scene.materials)           # a scene file's `materials:`, in its order
    used = {}                                 # name -> Material, as the nodes use them
    meshes, seen = [], set()
    nodes = []
    for path, node, _, material, inherited in drawn:
        mesh = node.mesh
        if id(mesh) not in seen:
            seen.add(id(mesh))
            meshes.append({"name": mesh.name, "source": _mesh_source(mesh),
                           "triangles": mesh.triangle_count, "vertices": mesh.vertex_count})
        name = material.name
        if name is not None:
            used.setdefault(name, material)
        nodes.append({"path": path, "mesh": mesh.name, "triangles": mesh.triangle_count,
                      "vertices": mesh.vertex_count,
                      "material": "(default)" if inherited == "default" else
                      (name or "(unnamed)"),
                      "material_inherited": inherited == "parent"})
    materials = []
    for name in defined or list(used):
        if name in used:
            materials.append({"name": name, "used": True, **_material_info(used[name])})
        else:
            materials.append({"name": name, "used": False})
    cameras = [_camera_info(n, c, i == 0) for i, (n, c) in enumerate(scene.cameras.items())]
    auto = auto_camera(scene) if not scene.cameras else None
    bounds = world_bounds([(node, M) for _, node, M, _, _ in drawn])
    return {
        "file": label,
        "cameras": cameras,
        "auto_camera": None if auto is None else _camera_info("auto", auto, True),
        "ambient": _plain_list(scene.ambient),
        "background": _plain_list(scene.background),
        "lights": [_light_info(light) for light in scene.lights],
        "materials": materials,
        "meshes": meshes,
        "nodes": nodes,
        "totals": {"nodes": len(nodes), "triangles": sum(n["triangles"] for n in nodes),
                   "vertices": sum(n["vertices"] for n in nodes)},
        "bounds": None if bounds is None else {
            "min": _plain_list(bounds[0]), "max": _plain_list(bounds[1]),
            "size": _plain_list(bounds[1] - bounds[0])},
    }


def _table(rows, indent="    "):
    """Rows of cells as aligned text lines (the last cell is not padded)."""
    if not rows:
        return []
    widths = [max(len(r[i]) for r in rows if i < len(r)) for i in range(max(map(len, rows)))]
    return [indent + "  ".join(c.ljust(widths[i]) if i < len(r) - 1 else c
                               for i, c in enumerate(r)).rstrip() for r in rows]


def _camera_cells(c):
    cells = [("* " if c["default"] else "  ") + c["name"], c["type"],
             f"eye {_vec(c['eye'])}", f"target {_vec(c['target'])}"]
    if c["type"] == "perspective":
        cells.append(f"fovy {_fmt(c['fovy_degrees'])}°")
    else:
        cells.append(f"height {_fmt(c['height'])}")
    cells.append(f"near {_fmt(c['near'])}  far {_fmt(c['far'])}")
    return cells


def format_scene_info(info):
    """The text ``luxel info`` prints for describe_scene's `info`."""
    n = lambda k: f"{k:,}"  # noqa: E731
    lines = [f"{info['file']}: a valid luxel scene"]
    cams = info["cameras"]
    lines.append(f"  cameras ({len(cams)})" + ("  * = the default" if cams else ""))
    if cams:
        lines += _table([_camera_cells(c) for c in cams])
    else:
        auto = info["auto_camera"]
        if auto is None:
            lines.append("    none, and nothing to frame: 'luxel render' needs a camera")
        else:
            lines.append("    none: 'luxel render' frames the scene's bounding box with")
            lines += _table([_camera_cells({**auto, "default": False})])
    lights = info["lights"]
    lines.append(f"  lights ({len(lights)})")
    rows = []
    for light in lights:
        cells = [light["type"]]
        if "position" in light:
            cells.append(f"position {_vec(light['position'])}")
        if "direction" in light:
            cells.append(f"direction {_vec(light['direction'])}")
        cells.append(f"intensity {_vec(light['intensity'])}")
        a = light.get("attenuation")
        if a is not None:
            cells.append(f"1/(d + {_fmt(a['d0'])})" if "d0" in a else
                         f"1/({_fmt(a['kc'])} + {_fmt(a['kl'])} d + {_fmt(a['kq'])} d²)")
        if "cutoff_degrees" in light:
            cells.append(f"cutoff {_fmt(light['cutoff_degrees'])}°  "
                         f"exponent {_fmt(light['exponent'])}")
        if "samples" in light:
            cells.append(f"u {_vec(light['u'])}  v {_vec(light['v'])}  "
                         f"{light['samples']}x{light['samples']} shadow samples")
        rows.append(cells)
    lines += _table(rows)
    if not lights:
        lines.append("    none: only the ambient term (eq. 20) and emission will show")
    lines.append(f"  ambient {_vec(info['ambient'])}  background {_vec(info['background'])}")
    mats = info["materials"]
    lines.append(f"  materials ({len(mats)})")
    rows = []
    for m in mats:
        if not m["used"]:
            rows.append([m["name"], "(no node uses it)"])
            continue
        cells = [m["name"], f"ka {_vec(m['ambient'])}", f"kd {_vec(m['diffuse'])}",
                 f"ks {_vec(m['specular'])}", f"n {_fmt(m['shininess'])}"]
        if any(m["emission"]):
            cells.append(f"emission {_vec(m['emission'])}")
        if m.get("textured"):
            cells.append("textured")
        for extra, short in (("reflectivity", "kr"), ("transparency", "kt")):
            if extra in m:
                cells.append(f"{short} {_vec(m[extra])}")
        rows.append(cells)
    lines += _table(rows)
    meshes = info["meshes"]
    lines.append(f"  meshes ({len(meshes)} drawn)")
    lines += _table([[m["name"] or "(unnamed)", m["source"], f"{n(m['triangles'])} triangles",
                      f"{n(m['vertices'])} vertices"] for m in meshes])
    nodes = info["nodes"]
    lines.append(f"  nodes with a mesh ({len(nodes)})")
    lines += _table([[d["path"], d["mesh"] or "(unnamed)", f"{n(d['triangles'])} triangles",
                      "material " + d["material"] + (" (inherited)" if d["material_inherited"]
                                                     else "")] for d in nodes])
    t = info["totals"]
    lines.append(f"  total: {n(t['nodes'])} mesh{'es' if t['nodes'] != 1 else ''} drawn, "
                 f"{n(t['triangles'])} triangles, {n(t['vertices'])} vertices")
    b = info["bounds"]
    if b is None:
        lines.append("  bounding box: empty (nothing is drawn)")
    else:
        lines.append(f"  bounding box (world): min {_vec(b['min'])}  max {_vec(b['max'])}  "
                     f"size {_vec(b['size'])}")
    return "\n".join(lines)
