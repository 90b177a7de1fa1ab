"""POV-Ray 3.7: the same luxel scene written in POV-Ray's language, rendered by `povray`.

    apt-get install -y povray

``scene_to_pov`` translates a luxel Scene and Camera (what SPEC §6 says the ray tracer
shares with POV-Ray) and ``render`` runs POV-Ray on it (+WT threads, antialiasing off,
linear output), returning the image and POV-Ray's own trace time as well as the
whole-process wall time. The mapping, term by term:

- camera: same location, look_at and sky; POV-Ray's `angle` is the horizontal field of
  view, 2·atan(tan(fovy/2)·W/H); `right -x*W/H` because POV-Ray's world is left-handed
  (with `right x` the picture comes out mirrored left-right); pixel centres agree.
- point light: luxel's Ip/(kc + kl·d) is POV-Ray's colour·2/(1 + d/fade_distance) with
  fade_power 1, fade_distance kc/kl and colour Ip/(2·kc); with kl = kq = 0 there is no
  fade and the colour is Ip/kc.
- area light: POV-Ray's `area_light` (shading from its centre, area_illumination off, as
  luxel's), its n x n grid spanning (n - 1)/n of each edge, so that its points are luxel's
  cell centres; `adaptive` deep enough to trace every one.
- material: pigment = kd (times the texel), finish ambient = ka/kd (POV-Ray multiplies
  it by the pigment) with global ambient_light Ia, diffuse 1, phong ks phong_size n
  (POV-Ray's phong is (R·V)^n with R the mirrored view ray, the same term, not
  multiplied by the pigment), reflection kr; transparency kt is `transmit kt` with
  `interior { ior }` (POV-Ray also scales ka and kd by 1 − kt: the same only for kd = 0).
- analytic spheres are `sphere`s, infinite planes (normal +y) `plane`s with their
  checker as POV-Ray's 3D `checker` laid on the plane's (u, v) = (x, -z), cubes `box`es
  under their `matrix`; every other mesh a `mesh2` in world space with its vertex normals
  and (u, v), a checker texture a `uv_mapping checker`.
- max_trace_level = max_depth + 1 (POV-Ray counts the primary ray as level 1),
  adc_bailout 0 (luxel has no bail-out), assumed_gamma 1 and File_Gamma 1 (linear).
"""

import math
import os
import re
import shutil
import subprocess
import tempfile
import time

import numpy as np
from PIL import Image

SMALL_TOLERANCE = 1e-3  # POV-Ray's checker adds this before floor(); shifted back below


def available():
    """(True, version line) when `povray` runs, else (False, why)."""
    exe = shutil.which("povray")
    if exe is None:
        return False, "povray not on PATH"
    out = subprocess.run([exe, "--version"], capture_output=True, text=True)
    lines = [line for line in (out.stdout + out.stderr).splitlines() if line.startswith("POV-Ray")]
    return True, lines[0] if lines else "povray"


def _v(x):
    return "<" + ", ".join(f"{float(c):.9g}" for c in x) + ">"


def _light(light, shadows):
    kc, kl, kq = (float(k) for k in light.attenuation)
    Ip = np.asarray(light.intensity, float)
    if kl == 0 and kq == 0:
        fade = ""
        colour = Ip / kc
    elif kq == 0:
        fade = f" fade_distance {kc / kl:.9g} fade_power 1"
        colour = Ip / (2 * kc)
    elif kl == 0:
        fade = f" fade_distance {math.sqrt(kc / kq):.9g} fade_power 2"
        colour = Ip / (2 * kc)
    else:
        raise ValueError(f"POV-Ray has no 1/(kc + kl d + kq d²) with kl and kq both > 0: {light!r}")
    kind = type(light).__name__
    area = ""
    if kind == "AreaLight" and light.samples > 1:
        # luxel's n x n cell centres over edge u are POV-Ray's n points from one end to the
        # other of u (n - 1)/n; adaptive deep enough that every point is traced (no jitter).
        n = light.samples
        area = (f" area_light {_v(light.u * (n - 1) / n)}, {_v(light.v * (n - 1) / n)}, {n}, {n}"
                f" adaptive {math.ceil(math.log2(n - 1)) + 1 if n > 2 else 1}")
    elif kind not in ("PointLight", "AreaLight"):
        raise ValueError(f"only point and area lights are translated, got {light!r}")
    return (f"light_source {{ {_v(light.position)} color rgb {_v(colour)}{fade}{area}"
            f"{'' if shadows else ' shadowless'} }}")


def _checker(material, plane_offset=None):
    """POV-Ray's checker for a luxel checker texture: on a mesh2 through its (u, v), on a
    +y plane at height plane_offset through (x, -z) (the plane's planar (u, v))."""
    tex, kd = material.texture, np.asarray(material.diffuse, float)
    checker = (tex.source or {}).get("checker")
    if checker is None or material.uv_rotation != 0:
        raise ValueError("only checker textures without uv_rotation are translated")
    a, b = (np.asarray(c[:3], float) * kd for c in checker["colors"])
    su, sv = np.asarray(material.uv_scale) * checker["squares"]
    ou, ov = np.asarray(material.uv_offset) * checker["squares"]
    if plane_offset is None:
        return (f"uv_mapping checker rgb {_v(a)}, rgb {_v(b)} "
                f"translate <{SMALL_TOLERANCE - ou:.9g}, {SMALL_TOLERANCE - ov:.9g}, 0> "
                f"scale <{1 / su:.9g}, {1 / sv:.9g}, 1>")
    # The 3D checker adds no tolerance (measured: with it, the squares' first 1e-3 took
    # the colour of the square before); pattern y = 1/2 on the plane adds nothing.
    return (f"checker rgb {_v(a)}, rgb {_v(b)} translate <{-ou:.9g}, {plane_offset - 0.5:.9g}, "
            f"{-ov:.9g}> scale <{1 / su:.9g}, 1, {-1 / sv:.9g}>")


def _texture(material, plane_offset=None):
    kd, ka = np.asarray(material.diffuse, float), np.asarray(material.ambient, float)
    ambient = np.divide(ka, kd, out=np.zeros(3), where=kd > 0)
    kt = float(np.mean(material.transparency))
    if material.texture is None:
        pigment = f"rgbt <{kd[0]:.9g}, {kd[1]:.9g}, {kd[2]:.9g}, {kt:.9g}>"
    else:
        pigment = _checker(material, plane_offset)
    finish = (f"ambient rgb {_v(ambient)} diffuse {1 if kd.any() else 0} "
              f"phong {float(np.mean(material.specular)):.9g} "
              f"phong_size {float(material.shininess):.9g} "
              f"reflection {{ rgb {_v(material.reflectivity)} }}")
    text = f"texture {{ pigment {{ {pigment} }} finish {{ {finish} }} }}"
    if kt > 0:
        text += f" interior {{ ior {float(material.ior):.9g} }}"
    return text


def _mesh2(node, M, material):
    from luxel.scene.scene import _transform_normals
    from luxel.transforms import transform_points
    mesh = node.mesh
    P = transform_points(M, mesh.positions)
    N = _transform_normals(M, mesh.normals)
    faces = mesh.faces[:, ::-1] if np.linalg.det(M[:3, :3]) < 0 else mesh.faces
    uv = mesh.uvs if mesh.uvs is not None else np.zeros((len(P), 2))
    rows = lambda a: ",\n".join(_v(r) for r in a)  # noqa: E731
    return (f"mesh2 {{\n vertex_vectors {{ {len(P)},\n{rows(P)} }}\n"
            f" normal_vectors {{ {len(N)},\n{rows(N)} }}\n"
            f" uv_vectors {{ {len(uv)},\n{rows(uv)} }}\n"
            f" face_indices {{ {len(faces)},\n{rows(faces)} }}\n"
            f" {_texture(material)}\n}}")


def scene_to_pov(scene, camera, width, height, max_depth=5, shadows=True):
    """POV-Ray 3.7 scene text for a luxel Scene seen through a perspective Camera."""
    from luxel.raytrace.pipeline import _analytic_sphere
    aspect = width / height
    angle = math.degrees(2 * math.atan(math.tan(camera.fovy / 2) * aspect))
    out = ["#version 3.7;",
           f"global_settings {{ assumed_gamma 1.0 max_trace_level {max_depth + 1} "
           f"adc_bailout 0 ambient_light rgb {_v(scene.ambient)} }}",
           f"background {{ rgb {_v(scene.background)} }}",
           f"camera {{ perspective location {_v(camera.eye)} sky {_v(camera.up)} up y "
           f"right -x*{aspect:.9g} angle {angle:.9g} look_at {_v(camera.target)} }}"]
    out += [_light(light, shadows) for light in scene.lights]
    for node, M, material in scene.root.walk():
        if node.mesh is None:
            continue
        sphere = _analytic_sphere(node, M)
        source = node.mesh.source or {}
        if sphere is not None:
            out.append(f"sphere {{ {_v(sphere[0])}, {sphere[1]:.9g} {_texture(material)} }}")
        elif source.get("primitive") == "infinite_plane":
            n, offset = np.asarray(source["normal"], float), float(source["offset"])
            if not (np.allclose(n, (0, 1, 0)) and np.allclose(M, np.eye(4))):
                raise ValueError("only untransformed infinite planes facing +y are translated")
            out.append(f"plane {{ <0, 1, 0>, {offset:.9g} {_texture(material, offset)} }}")
        elif source.get("primitive") == "cube" and material.texture is None:
            h = 0.5 * float(source["size"])
            A = M[:3, :3] * h  # POV-Ray's matrix lists the images of x, y, z, then the origin
            columns = ", ".join(f"{c:.17g}" for c in np.concatenate([A.T.ravel(), M[:3, 3]]))
            out.append(f"box {{ <-1, -1, -1>, <1, 1, 1> matrix <{columns}> {_texture(material)} }}")
        else:
            out.append(_mesh2(node, M, material))
    return "\n".join(out) + "\n"


TRACE_TIME = re.compile(r"Trace Time:.*\(\s*([\d.]+) seconds\)")


def render(pov_text, width, height, threads=2):
    """Run POV-Ray on the scene text → (uint8 (H, W, 3) image, POV-Ray's trace time in
    seconds (its 'Render Time: Trace Time' statistic), whole-process wall seconds)."""
    with tempfile.TemporaryDirectory() as folder:  # POV-Ray writes where it runs
        with open(os.path.join(folder, "scene.pov"), "w") as fh:
            fh.write(pov_text)
        cmd = ["povray", "+Iscene.pov", "+Oimage.png", "+FN8", f"+W{width}", f"+H{height}",
               f"+WT{threads}", "-A", "-D", "-P", "-V", "+GS", "File_Gamma=1.0"]
        t = time.perf_counter()
        out = subprocess.run(cmd, cwd=folder, capture_output=True, text=True)
        wall = time.perf_counter() - t
        if out.returncode != 0 or not os.path.exists(os.path.join(folder, "image.png")):
            raise RuntimeError(f"povray failed ({out.returncode}): {out.stderr[-2000:]}")
        image = np.asarray(Image.open(os.path.join(folder, "image.png")).convert("RGB"))
    match = TRACE_TIME.search(out.stderr)
    return image.copy(), (float(match.group(1)) if match else float("nan")), wall
