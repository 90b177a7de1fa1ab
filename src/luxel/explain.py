"""``lx.explain``: every term of eq. (26) as its own picture (SPEC §3, "Terms, one by one").

The terms come out of the kernels that render: ``lx.render``'s own shading kernels
(rasterizer) and ``trace`` (ray tracer) take a ``terms`` array, and where they are
handed one they write each term beside the colour, from the same products they add up
(where they are handed None, as in a render, Numba compiles that code out). So the
pictures cannot disagree with the renders: ``Explanation.color`` is the render's colour,
bit for bit, and the terms add up to it before the clamp.
"""

import io
from dataclasses import dataclass

import numpy as np

from ._numba.buffers import frame_buffers
from .errors import LuxelError
from .image import Frame, figure_pixels, save_image
from .raster import shadows as shadow_maps
from .render import checked_job, run_job
from .scene.lights import DirectionalLight, SpotLight
from .shading import illumination as il


@dataclass(repr=False)
class LightTerms:
    """One light's share of eq. (26) at every pixel (row 0 at the top).

    diffuse, specular: float32 (H, W, 3), Ip kd (N·L) f · s and Ip ks (R·V)^n f · s
    (the texel multiplies the diffuse term, SPEC §5); attenuation: f = 1/(d + d0), or
    1/(kc + kl d + kq d²), or 1 for a directional light, times a spot light's factor;
    n_dot_l: max(N·L, 0); r_dot_v: what n raises, max(R·V, 0) (N·H with Blinn), 0 where
    the light does not reach the surface (N·L <= 0, outside a spot's cone) — each
    float32 (H, W), NaN where the pixel shows the background. visible: float32 (H, W),
    s. Ray tracer: the shadow ray's verdict (1 reaches, 0 blocked, the product of kt
    through transparent occluders: the mean of the channels; transmission has them
    (H, W, 3)); 0 too where the light does not shine at all (outside a spot's cone: no
    shadow ray is cast there), 1 everywhere with shadows off. Rasterizer with
    shadows=True: the shadow maps' verdict (1 lit, 0 in shadow, the share of the texels
    that pass with PCF) where the surface is seen, as the render weighs the light by it
    (flat: at the face's centroid; Gouraud: at the vertices, interpolated); None for the
    rasterizer without shadow maps. Every array is a view into one array of the run.
    """

    light: object
    diffuse: np.ndarray
    specular: np.ndarray
    attenuation: np.ndarray
    n_dot_l: np.ndarray
    r_dot_v: np.ndarray
    visible: np.ndarray = None
    transmission: np.ndarray = None

    def __repr__(self):
        return f"LightTerms({self.light!r})"


@dataclass(repr=False)
class Explanation:
    """What ``lx.explain`` returns: the terms of eq. (26), linear and unclamped.

    ambient (ka Ia), diffuse (Σ lights), specular (Σ lights), emission (ke): float32
    (H, W, 3), textured as SPEC §5 says (the texel multiplies ka and kd), 0 on the
    background; lights: one LightTerms per light, in the scene's order; color: the
    render's colour, bit for bit; frame: the render's Frame (depth, face_id, ...);
    mask: bool (H, W), the pixels that see a surface.

    Ray tracer: local (the first hit's eq. (26), its lights weighted by their shadow
    rays), reflected (kr · I_refl) and refracted (kt · I_refr, the internal mirror ray on
    total internal reflection), float32 (H, W, 3); clamp(local + reflected + refracted)
    is color. None for the rasterizer.

    Where a surface is seen, clamp(ambient + diffuse + specular + emission, 0, 1) is
    color (to float32 rounding) for flat and Phong shading and for the ray tracer's local
    colour, except where flat shading clamps a textured face's ka Ia + diffuse or its
    specular + emission above 1 before the texel multiplies (OpenGL's primary and
    secondary colours). Gouraud lights each term at the vertices and interpolates it as
    it does the colour; the colour is the interpolation of vertex colours each clamped to
    [0, 1] (SPEC §4), so where a vertex's sum exceeded 1 (a highlight) the colour is less
    than the clamped sum of the interpolated terms.
    """

    ambient: np.ndarray
    diffuse: np.ndarray
    specular: np.ndarray
    emission: np.ndarray
    lights: list
    color: np.ndarray
    frame: Frame
    mask: np.ndarray
    renderer: str
    shading: str
    specular_model: str
    textured: bool = False
    shadows: bool = False
    local: np.ndarray = None
    reflected: np.ndarray = None
    refracted: np.ndarray = None

    @property
    def total(self):
        """ambient + diffuse + specular + emission (ray tracer: local + reflected +
        refracted), float32 (H, W, 3), before the clamp."""
        if self.local is not None:
            return self.local + self.reflected + self.refracted
        return self.ambient + self.diffuse + self.specular + self.emission

    def __repr__(self):
        how = self.shading if self.renderer == "raster" else "ray traced"
        return (f"Explanation({self.color.shape[1]}x{self.color.shape[0]}, {how}, "
                f"{len(self.lights)} lights, terms {', '.join(_term_names(self))})")

    def figure(self, lights=None, srgb=False):
        """The contact sheet as a matplotlib Figure (for notebooks): one panel per term
        and per light, the formula under each, the combined image last (see save).
        lights: the indices of the lights to show (default all)."""
        from .sheet import contact_sheet
        return contact_sheet(self, lights=lights, srgb=srgb)

    def to_image(self, lights=None, srgb=False, dpi=100):
        """The contact sheet as uint8 (h, w, 3) pixels."""
        return figure_pixels(self.figure(lights, srgb), dpi)

    def save(self, path, lights=None, srgb=False, dpi=100):
        """Write the labelled contact sheet to ``path`` (format from the extension),
        atomically. Colour panels share one scale (the render's: linear, clamped to
        [0, 1], optionally sRGB-encoded), scalar factors are in false colour with a bar."""
        save_image(self.to_image(lights, srgb, dpi), path)

    def _repr_png_(self):  # the sheet, in notebooks
        from PIL import Image
        buf = io.BytesIO()
        Image.fromarray(self.to_image()).save(buf, format="PNG")
        return buf.getvalue()


def _term_names(ex):
    names = ["ambient", "diffuse", "specular", "emission"]
    if ex.local is not None:
        names += ["local", "reflected", "refracted"]
    return names


def explain(scene, camera, width=640, height=480, shading="phong", specular="phong",
            cull_backfaces=True, renderer="raster", max_depth=5, shadows=None, fresnel=False,
            analytic=True, samples=1, progress=None, shadow_map_size=shadow_maps.DEFAULT_SIZE,
            shadow_filter="none"):
    """Render ``scene`` as ``lx.render`` does with the same arguments and return every term
    of eq. (26) apart: an Explanation (see there for what each array is).

    The terms are written by the same kernels that render (no second copy of the model:
    one compiled kernel serves both), in the same pass (benchmarks/raster.py prints what
    one explain costs against one render). With shadows=True the rasterizer's terms are
    those of the shadowed render (its shadow maps, shadow_map_size, shadow_filter, as
    lx.render takes them), each light's visible the maps' verdict. The terms are those
    of the surface seen through each pixel centre, so samples must be 1: a multisampled
    pixel (or ray-traced samples) averages the colours of several surfaces and of the
    background, which is no term of eq. (26) and has no N·L or attenuation; a wireframe
    has no terms.
    """
    job = checked_job("explain", scene, camera, width, height, shading, specular,
                      cull_backfaces, renderer, max_depth, samples, shadows, fresnel, analytic,
                      progress, False, None)
    if job.get("side", job.get("samples")) != 1:
        raise LuxelError(f"explain: samples must be 1, got {samples}: a multisampled pixel "
                         f"averages several surfaces and the background, which have no one "
                         f"term of eq. (26) (explain at a larger size instead)")
    if renderer == "raster" and shadows:
        try:
            job["shadow_maps"] = (shadow_maps.check_size(shadow_map_size),
                                  shadow_maps.check_filter(shadow_filter))
        except LuxelError as exc:  # render's checks, named for explain
            raise LuxelError("explain:" + str(exc).split(":", 1)[1]) from None
    if renderer == "raster" and shading == "wireframe":
        raise LuxelError("explain: a wireframe has no terms of eq. (26); choose 'flat', "
                         "'gouraud' or 'phong'")
    n_lights = len(scene.lights)
    rows = il.term_rows(n_lights, 1 if _shadow_mapped(job) else 0)
    if renderer == "raytrace":
        from .raytrace.terms import path_rows
        rows = path_rows(n_lights)
    terms = frame_buffers.empty((job["height"], job["width"], rows), np.float32)
    frame = run_job(job, terms)
    return _explanation(scene, job, frame, terms)


def _explanation(scene, job, frame, terms):
    """The Explanation of one run: views into its terms array, the sums over lights too
    (the kernels add them up as they store the terms). No copies and no passes over the
    frame here: a pass over the strided views costs about as much as a render
    (docs/performance.md)."""
    n = len(scene.lights)
    raytrace = job["renderer"] == "raytrace"
    shadow_mapped = _shadow_mapped(job)
    from .raytrace.terms import PATH_ROWS, VISIBILITY_ROWS

    def colour(first):
        return terms[..., first:first + 3]

    lights = []
    for k, light in enumerate(scene.lights):
        row = il.TERM_LIGHTS + il.LIGHT_TERMS * k
        if raytrace:
            transmission = colour(il.visibility_row(n, k, VISIBILITY_ROWS))
            visible = transmission.mean(axis=2)
        else:
            transmission = None
            visible = terms[..., il.visibility_row(n, k, 1)] if shadow_mapped else None
        lights.append(LightTerms(
            light, colour(row + il.LT_DIFFUSE), colour(row + il.LT_SPECULAR),
            terms[..., row + il.LT_ATTENUATION], terms[..., row + il.LT_N_DOT_L],
            terms[..., row + il.LT_R_DOT_V], visible, transmission))
    paths = {}
    if raytrace:
        first = terms.shape[2] - PATH_ROWS  # the paths are the last rows (path_rows)
        paths = dict(local=colour(first), reflected=colour(first + 3),
                     refracted=colour(first + 6))
    textured = any(node.material is not None and node.material.texture is not None
                   for node, _, _ in scene.nodes())
    return Explanation(colour(il.TERM_AMBIENT), colour(il.TERM_DIFFUSE),
                       colour(il.TERM_SPECULAR), colour(il.TERM_EMISSION),
                       lights, frame.color, frame, frame.face_id != -1, job["renderer"],
                       job["shading"] if not raytrace else None, job["specular"],
                       textured=textured,
                       shadows=bool(job["shadows"]) if raytrace else shadow_mapped, **paths)


def _shadow_mapped(job):
    """Whether a checked job is a rasterizer frame with shadow maps (each light's
    visibility then has a row of the terms)."""
    return job["renderer"] == "raster" and job.get("shadow_maps") is not None


def formulas(ex, light_terms):
    """The formulas under a light's panels: (diffuse, specular, attenuation)."""
    light = light_terms.light
    tex = "tex·" if ex.textured else ""
    base = "(N·H)" if ex.specular_model == "blinn" else "(R·V)"
    if isinstance(light, DirectionalLight):
        f = ""
        att = "1 (directional)"
    else:
        kc, kl, kq = light.attenuation
        if kl == 1.0 and kq == 0.0:
            f, att = "/(d+d0)", f"1/(d+d0), d0={kc:g}"
        else:
            f, att = "/(kc+kl·d+kq·d²)", f"1/({kc:g}+{kl:g}d+{kq:g}d²)"
        if isinstance(light, SpotLight):
            f = "·spot" + f
            att += "·spot"
    s = "·s" if ex.shadows else ""
    return (f"{tex}kd·Ip·(N·L){f}{s}", f"ks·Ip·{base}^n{f}{s}", att)
