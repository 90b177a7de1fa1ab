"""Mesa's llvmpipe (OpenGL on the CPU) through moderngl: per-pixel Phong with luxel's eq. (26),
one to four point lights.

    pip install moderngl
    apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri     # EGL + the llvmpipe driver

The GLSL 330 shader below computes exactly what luxel's Phong mode does (SPEC §3, §4):
I = ka·Ia + Σ Ip·[kd·max(N·L, 0) + ks·max(R·V, 0)^n] / (kc + kl·d + kq·d²), with no diffuse
or specular when N·L <= 0, R = 2N(N·L) − L, N the interpolated world-space normal
renormalised, V from the point towards the eye. View and projection are luxel's own
matrices (uploaded column-major). Back faces (clockwise in the window) are culled (or not:
cull=False, lit one-sided as luxel's cull_backfaces=False), the depth test is LESS, the
framebuffer is RGBA8 and the frame is read back (as RGBA8, or as RGB8).
"""

import os
import time

import numpy as np

THREADS = 2
os.environ["LP_NUM_THREADS"] = str(THREADS)  # read by llvmpipe when the context is created

VERTEX = """
#version 330
uniform mat4 view;
uniform mat4 projection;
in vec3 in_position;   // world space
in vec3 in_normal;     // world space
out vec3 P;
out vec3 N;
void main() {
    P = in_position;
    N = in_normal;
    gl_Position = projection * view * vec4(in_position, 1.0);
}
"""

FRAGMENT = """
#version 330
#define MAX_LIGHTS 4
uniform vec3 eye;
uniform int n_lights;
uniform vec3 light_position[MAX_LIGHTS];
uniform vec3 Ip[MAX_LIGHTS];
uniform vec3 attenuation[MAX_LIGHTS];  // kc, kl, kq: the notes' 1/(d + d0) is (d0, 1, 0)
uniform vec3 Ia;
uniform vec3 ka;
uniform vec3 kd;
uniform vec3 ks;
uniform float shininess;
in vec3 P;
in vec3 N;
out vec4 colour;
void main() {
    vec3 n = normalize(N);
    vec3 V = normalize(eye - P);
    vec3 I = ka * Ia;                                            // eq. (20)
    for (int i = 0; i < n_lights; i++) {
        vec3 to_light = light_position[i] - P;
        float d = length(to_light);
        vec3 L = to_light / d;
        float ndotl = dot(n, L);
        if (ndotl > 0.0) {                                       // no light from behind
            vec3 R = 2.0 * n * ndotl - L;                        // eq. (29)
            float rv = dot(R, V);
            float specular = rv > 0.0 ? pow(rv, shininess) : 0.0;  // eq. (24)
            vec3 a = attenuation[i];
            float att = 1.0 / (a.x + a.y * d + a.z * d * d);
            I += Ip[i] * (kd * ndotl + ks * specular) * att;     // eq. (22), (25), (26)
        }
    }
    colour = vec4(clamp(I, 0.0, 1.0), 1.0);                      // alpha 1 marks coverage
}
"""


def _context():
    import moderngl
    return moderngl.create_standalone_context(backend="egl")


def available():
    """(True, 'GL_RENDERER | GL_VERSION') when an EGL llvmpipe context can be made, else
    (False, why)."""
    try:
        ctx = _context()
    except Exception as exc:  # ImportError, or no EGL / no Mesa driver
        return False, f"{type(exc).__name__}: {exc}".splitlines()[0]
    info = f"{ctx.info['GL_RENDERER']} | {ctx.info['GL_VERSION']}"
    ctx.release()
    return True, info


def _mat(M):
    """A row-major NumPy 4x4 as GLSL wants it: column-major float32 bytes."""
    return np.asarray(M, dtype="f4").T.tobytes()


MAX_LIGHTS = 4


class Phong:
    """One mesh (world space), one to MAX_LIGHTS point lights and one material, uploaded
    once; ``frame`` renders and reads back one image."""

    def __init__(self, mesh, light, material, ambient, background=(0.0, 0.0, 0.0), samples=0,
                 cull=True):
        """light: a PointLight, or a list of them. samples > 1: draw into a multisampled
        framebuffer of that many samples, resolved into a single-sampled one by
        glBlitFramebuffer (ctx.copy_framebuffer) before the read-back; llvmpipe offers 4.
        cull: back faces culled (luxel's cull_backfaces), else drawn and lit one-sided."""
        import moderngl
        self.ctx = ctx = _context()
        self.prog = ctx.program(vertex_shader=VERTEX, fragment_shader=FRAGMENT)
        lights = list(light) if isinstance(light, (list, tuple)) else [light]
        assert 1 <= len(lights) <= MAX_LIGHTS
        self.prog["n_lights"].value = len(lights)
        for name, attr in (("light_position", "position"), ("Ip", "intensity"),
                           ("attenuation", "attenuation")):
            rows = [tuple(float(x) for x in getattr(li, attr)) for li in lights]
            self.prog[name].value = rows + [(0.0, 0.0, 1.0)] * (MAX_LIGHTS - len(rows))
        values = {"Ia": ambient, "ka": material.ambient, "kd": material.diffuse,
                  "ks": material.specular}
        for name, value in values.items():
            self.prog[name].value = tuple(float(x) for x in value)
        self.prog["shininess"].value = float(material.shininess)
        vertices = np.hstack([mesh.positions, mesh.normals]).astype("f4")
        vbo = ctx.buffer(vertices.tobytes())
        ibo = ctx.buffer(np.ascontiguousarray(mesh.faces, dtype="i4").tobytes())
        self.vao = ctx.vertex_array(self.prog, [(vbo, "3f 3f", "in_position", "in_normal")],
                                    index_buffer=ibo, index_element_size=4)
        self.background = tuple(float(c) for c in background)
        self.fbo, self.resolved, self.size = None, None, None
        self.samples = samples if samples > 1 else 0  # 1: a plain single-sampled framebuffer
        ctx.enable(moderngl.DEPTH_TEST | (moderngl.CULL_FACE if cull else 0))
        ctx.depth_func = "<"
        ctx.front_face = "ccw"
        ctx.cull_face = "back"

    def _framebuffer(self, width, height):
        if self.size != (width, height):
            for old in (self.fbo, self.resolved):
                if old is not None:
                    old.release()
            self.fbo, self.resolved = (self.ctx.framebuffer(
                color_attachments=[self.ctx.renderbuffer((width, height), 4, samples=n,
                                                         dtype="f1")],
                depth_attachment=self.ctx.depth_renderbuffer((width, height), samples=n))
                for n in (self.samples, 0))
            self.size = (width, height)
        return self.fbo

    def frame(self, camera, width, height, components=4):
        """(uint8 (H, W, 3) image, bool (H, W) coverage, seconds). The timed frame is
        clear + draw + glFinish + glReadPixels (RGBA8; components=3: read back as RGB8, and
        the coverage is then None); row 0 of the result is the top."""
        fbo = self._framebuffer(width, height)
        self.prog["view"].write(_mat(camera.view_matrix()))
        self.prog["projection"].write(_mat(camera.projection_matrix(width / height)))
        self.prog["eye"].value = tuple(float(x) for x in camera.eye)
        t = time.perf_counter()
        fbo.use()
        fbo.clear(*self.background, 0.0, depth=1.0)
        self.vao.render()
        if self.samples > 1:  # the resolve: glBlitFramebuffer into the single-sampled one
            self.ctx.copy_framebuffer(self.resolved, fbo)
            fbo = self.resolved
        self.ctx.finish()
        data = fbo.read(components=components, alignment=1)
        seconds = time.perf_counter() - t
        pixels = np.frombuffer(data, np.uint8).reshape(height, width, components)[::-1]  # GL row 0 is the bottom
        covered = pixels[..., 3] > 0 if components == 4 else None
        return np.ascontiguousarray(pixels[..., :3]), covered, seconds

    def release(self):
        self.ctx.release()


def render_phong(mesh, camera, light, material, width, height, ambient=(0.1, 0.1, 0.1)):
    """One frame of ``mesh`` (world space) → (uint8 (H, W, 3) image, seconds)."""
    gl = Phong(mesh, light, material, ambient)
    try:
        image, _, seconds = gl.frame(camera, width, height)
    finally:
        gl.release()
    return image, seconds
