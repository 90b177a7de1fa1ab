"""Mesa's llvmpipe (OpenGL on the CPU) through moderngl: per-pixel Phong with luxel's eq. (26).

    pip install moderngl
    apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri     # EGL + the llvmpipe driver

The GLSL 330 shader below computes exactly what luxel's Phong mode does (SPEC §3, §4):
I = ka·Ia + Ip·[kd·max(N·L, 0) + ks·max(R·V, 0)^n] / (kc + kl·d + kq·d²), with no diffuse
or specular when N·L <= 0, R = 2N(N·L) − L, N the interpolated world-space normal
renormalised, V from the point towards the eye. View and projection are luxel's own
matrices (uploaded column-major). Back faces (clockwise in the window) are culled, the
depth test is LESS, the framebuffer is RGBA8 and the frame is read back.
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
uniform vec3 eye;
uniform vec3 light_position;
uniform vec3 Ip;
uniform vec3 attenuation;          // kc, kl, kq: the notes' 1/(d + d0) is (d0, 1, 0)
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
    vec3 to_light = light_position - P;
    float d = length(to_light);
    vec3 L = to_light / d;
    vec3 I = ka * Ia;                                            // eq. (20)
    float ndotl = dot(n, L);
    if (ndotl > 0.0) {                                           // no light from behind
        vec3 R = 2.0 * n * ndotl - L;                            // eq. (29)
        float rv = dot(R, V);
        float specular = rv > 0.0 ? pow(rv, shininess) : 0.0;    // eq. (24)
        float att = 1.0 / (attenuation.x + attenuation.y * d + attenuation.z * d * d);
        I += Ip * (kd * ndotl + ks * specular) * att;            // eq. (22), (25), (26)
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


class Phong:
    """One mesh (world space), one point light and one material, uploaded once;
    ``frame`` renders and reads back one image."""

    def __init__(self, mesh, light, material, ambient, background=(0.0, 0.0, 0.0), samples=0):
        """samples > 1: draw into a multisampled framebuffer of that many samples, resolved
        into a single-sampled one by glBlitFramebuffer (ctx.copy_framebuffer) before the
        read-back; llvmpipe offers 4."""
        import moderngl
        self.ctx = ctx = _context()
        self.prog = ctx.program(vertex_shader=VERTEX, fragment_shader=FRAGMENT)
        values = {"light_position": light.position, "Ip": light.intensity,
                  "attenuation": light.attenuation, "Ia": ambient, "ka": material.ambient,
                  "kd": material.diffuse, "ks": material.specular}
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
        ctx.enable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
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

    def frame(self, camera, width, height):
        """(uint8 (H, W, 3) image, bool (H, W) coverage, seconds). The timed frame is
        clear + draw + glFinish + glReadPixels (RGBA8); row 0 of the result is the top."""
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
        data = fbo.read(components=4, alignment=1)
        seconds = time.perf_counter() - t
        rgba = np.frombuffer(data, np.uint8).reshape(height, width, 4)[::-1]  # GL row 0 is the bottom
        return np.ascontiguousarray(rgba[..., :3]), rgba[..., 3] > 0, seconds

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
