"""The contact sheet of an Explanation (``Explanation.save`` / ``.figure``): one panel
per term and per light, the formula under each, the combined image last.

Every colour panel is shown on one scale, the render's own (linear, clamped to [0, 1],
optionally sRGB-encoded): nothing is normalised per panel, so a term's brightness is its
magnitude, and each title gives the term's largest value, which shows what the clamp cut.
The scalar factors (attenuation, N·L, R·V, visibility) are in false colour with a colour
bar; the background, where they do not exist, is grey. Needs matplotlib (luxel[plot]).
"""

import textwrap

import numpy as np

from .errors import LuxelError
from .image import linear_to_srgb

PANEL_INCHES = 2.4
FORMULA_CHARS = 36  # about what fits under a panel at 8 pt
BACKGROUND_GREY = "#808080"


def _matplotlib():
    try:
        from matplotlib.figure import Figure
    except ImportError:
        raise LuxelError("explain: the contact sheet needs matplotlib: "
                         "pip install 'luxel[plot]'") from None
    return Figure


def selected_lights(ex, lights):
    """The light indices to show: all by default; a LuxelError for one out of range."""
    n = len(ex.lights)
    if lights is None:
        return list(range(n))
    if isinstance(lights, (int, np.integer)):
        lights = [lights]
    chosen = []
    for k in lights:
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 0 <= k < n:
            have = f"lights 0 to {n - 1}" if n > 1 else ("light 0" if n == 1 else "no lights")
            raise LuxelError(f"explain: no light {k!r}: the scene has {n} light"
                             f"{'' if n == 1 else 's'} ({have})")
        chosen.append(int(k))
    return chosen


def _rows(ex, lights):
    """The sheet's panels, row by row: (kind, array, title, formula), kind "colour" or
    "scalar"."""
    from .explain import formulas
    tex = "tex·" if ex.textured else ""
    spec = "(N·H)" if ex.specular_model == "blinn" else "(R·V)"
    s = "·s" if ex.shadows else ""
    rows = [[("colour", ex.ambient, "ambient", f"{tex}ka·Ia"),
             ("colour", ex.diffuse, "diffuse, all lights", f"Σ {tex}kd·Ip·(N·L)·f{s}"),
             ("colour", ex.specular, "specular, all lights", f"Σ ks·Ip·{spec}^n·f{s}"),
             ("colour", ex.emission, "emission", "ke")]]
    for k in lights:
        lt = ex.lights[k]
        diffuse, specular, attenuation = formulas(ex, lt)
        name = f"light {k} ({type(lt.light).__name__.replace('Light', '').lower()})"
        row = [("colour", lt.diffuse, f"{name}: diffuse", diffuse),
               ("colour", lt.specular, f"{name}: specular", specular),
               ("scalar", lt.attenuation, f"light {k}: attenuation f", attenuation),
               ("scalar", lt.n_dot_l, f"light {k}: N·L", "max(N·L, 0), cos θ"),
               ("scalar", lt.r_dot_v, f"light {k}: {spec[1:-1]}",
                f"max{spec[:-1]}, 0) where lit")]
        if lt.visible is not None:
            row.append(("scalar", lt.visible, f"light {k}: visible s",
                        "shadow ray: 1 lit, 0 blocked, Π kt" if ex.renderer == "raytrace"
                        else "shadow map: 1 lit, 0 in shadow"))
        rows.append(row)
    combined = ("colour", ex.color, "colour (the render)",
                "clamp(local + kr·I_refl + kt·I_refr)" if ex.local is not None
                else "clamp(ambient + diffuse + specular + ke)")
    if ex.local is not None:
        rows.append([("colour", ex.local, "local (first hit)", "ka·Ia + Σ(diffuse + specular) + ke"),
                     ("colour", ex.reflected, "reflected", "kr·I_refl"),
                     ("colour", ex.refracted, "refracted", "kt·I_refr"), combined])
    else:
        rows.append([combined])
    return rows


def _scalar_range(array, title):
    if "attenuation" in title:
        top = float(np.nanmax(array)) if np.isfinite(array).any() else 1.0
        return 0.0, top if top > 0 else 1.0
    return 0.0, 1.0


def contact_sheet(ex, lights=None, srgb=False):
    """The labelled contact sheet of Explanation ``ex`` as a matplotlib Figure."""
    Figure = _matplotlib()
    from matplotlib import colormaps
    rows = _rows(ex, selected_lights(ex, lights))
    ncols = max(len(r) for r in rows)
    h, w = ex.color.shape[:2]
    panel_h = PANEL_INCHES * h / w
    fig = Figure(figsize=(ncols * PANEL_INCHES, len(rows) * (panel_h + 0.8) + 0.5),
                 layout="constrained")
    how = (f"{ex.shading} shading" if ex.renderer == "raster" else "ray traced") + \
        f", {ex.specular_model} specular"
    fig.suptitle(f"eq. (26) term by term — {w}x{h}, {how}; colour panels on the render's "
                 f"scale (linear, clamped to [0, 1]{', sRGB' if srgb else ''})", fontsize=9)
    grid = fig.add_gridspec(len(rows), ncols)
    cmap = colormaps["viridis"].with_extremes(bad=BACKGROUND_GREY)
    for i, row in enumerate(rows):
        for j, (kind, array, title, formula) in enumerate(row):
            ax = fig.add_subplot(grid[i, j])
            ax.set_xticks([])
            ax.set_yticks([])
            if kind == "colour":
                shown = linear_to_srgb(array) if srgb else np.clip(array, 0.0, 1.0)
                ax.imshow(shown, interpolation="nearest")
                peak = float(array.max()) if array.size else 0.0
                ax.set_title(f"{title}\n(max {peak:.3g})", fontsize=8)
            else:
                lo, hi = _scalar_range(array, title)
                image = ax.imshow(np.ma.masked_invalid(array), cmap=cmap, vmin=lo, vmax=hi,
                                  interpolation="nearest")
                fig.colorbar(image, ax=ax, fraction=0.046, pad=0.02).ax.tick_params(labelsize=6)
                ax.set_title(title, fontsize=8)
            ax.set_xlabel(_fitted(formula), fontsize=8, family="DejaVu Sans")
    return fig


def _fitted(formula):
    """formula on two lines, split at a space near its middle, when it is wider than a panel
    (FORMULA_CHARS): constrained layout does not widen the figure for a label that
    overhangs its panel, so the first column's was cut off at the left edge."""
    if len(formula) <= FORMULA_CHARS:
        return formula
    return textwrap.fill(formula, len(formula) // 2 + 4, break_long_words=False)
