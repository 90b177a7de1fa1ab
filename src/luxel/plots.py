"""Transformations drawn (SPEC §2): a shape before and after each step of a composition,
and a camera's view volume. Needs matplotlib: ``pip install 'luxel[plot]'``.

    import luxel.plots as lp
    from luxel import transforms as T
    fig = lp.transform2d(None, T.rotate2d(np.radians(30), about=(1, 1)), T.scale2d(2, 1))
    fig = lp.transform2d(None, "rotate2d(30deg, about=(1, 1)) @ scale2d(2, 1)")
    fig = lp.transform3d(None, "rotate_x(90deg)", "translate(1, 0, 0)")
    fig = lp.camera_frustum(lx.Camera(eye=(0, 1, 5)))

Steps are written as the product is (SPEC §1: ``A @ B`` applies B first): the panels
go in the order the steps act — the last step written first — and the last panel applies
the whole product at once, landing where the steps did. Each panel is labelled with its
matrix. A step is a matrix, a (label, matrix) pair, or text in transforms' own call
syntax, which is parsed (never evaluated): see parse_steps.
"""

import math
import re
from dataclasses import dataclass

import numpy as np

from . import transforms as T
from .errors import LuxelError
from .image import figure_pixels, save_image

# The steps text may call, with which argument is an angle (for deg / °).
STEPS_2D = {"translate2d": None, "scale2d": None, "rotate2d": 0}
STEPS_3D = {"translate": None, "scale": None, "rotate_x": 0, "rotate_y": 0, "rotate_z": 0,
            "rotate": 0}
EQUATIONS = {"translate2d": "eq. (1)(2)", "scale2d": "eq. (3)(4)", "rotate2d": "eq. (5)-(7)",
             "translate": "eq. (8)(9)", "scale": "eq. (10)-(13)", "rotate_z": "eq. (14)(15)",
             "rotate_x": "eq. (16)(17)", "rotate_y": "eq. (18)(19)", "rotate": "Rodrigues"}
# The notes' table of positive rotations (right-hand rule, SPEC §1).
POSITIVE_TURN = {"rotate_x": "y → z", "rotate_y": "z → x", "rotate_z": "x → y"}

# The letter F (it shows mirror images and turns): a polygon, counter-clockwise.
F_SHAPE = np.array([(0, 0), (0.4, 0), (0.4, 0.8), (1.0, 0.8), (1.0, 1.2), (0.4, 1.2), (0.4, 1.6),
                    (1.2, 1.6), (1.2, 2.0), (0, 2.0)], float)


@dataclass
class Step:
    """One step of a composition: what it is called (a label) and its matrix."""

    label: str
    matrix: np.ndarray
    name: str = None  # the transforms function it came from, when known

    @property
    def dims(self):
        return self.matrix.shape[0] - 1


# ------------------------------------------------------------------ the parser

_TOKEN = re.compile(r"\s*(?:(?P<number>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"
                    r"|(?P<name>[A-Za-z_][A-Za-z_0-9]*)|(?P<deg>°)|(?P<op>[(),=@\[\]*/]))")


def _tokens(text, where):
    """(kind, value, column) tokens of text; a LuxelError at the first character that is
    none of them."""
    out, i = [], 0
    while i < len(text):
        if text[i:].strip() == "":
            break
        m = _TOKEN.match(text, i)
        if not m or m.end() == i:
            col = i + len(text[i:]) - len(text[i:].lstrip())
            raise LuxelError(f"{where}: unexpected {text[col]!r} at column {col + 1} of "
                             f"{text!r}; expected a call such as 'rotate2d(30deg, about=(1, 1))'")
        kind = m.lastgroup
        out.append((kind, m.group(kind), m.start(kind)))
        i = m.end()
    out.append(("end", "", len(text)))
    return out


class _Parser:
    """Recursive descent over: steps := call ('@' call)*; call := name '(' [arg (',' arg)*] ')';
    arg := [name '='] value; value := number [deg | ° | rad] | 'pi' | number '*' 'pi' | ... |
    '(' value (',' value)* ')'."""

    def __init__(self, text, where, allowed):
        self.text, self.where, self.allowed = text, where, allowed
        self.tokens, self.k = _tokens(text, where), 0

    def fail(self, expected):
        kind, value, col = self.tokens[self.k]
        found = "the end" if kind == "end" else repr(value)
        raise LuxelError(f"{self.where}: expected {expected} at column {col + 1} of "
                         f"{self.text!r}, found {found}")

    def peek(self, value=None, kind=None):
        k, v, _ = self.tokens[self.k]
        return (value is None or v == value) and (kind is None or k == kind)

    def take(self, value, expected=None):
        if not self.peek(value):
            self.fail(expected or repr(value))
        self.k += 1

    def steps(self):
        steps = [self.call()]
        while self.peek("@"):
            self.k += 1
            steps.append(self.call())
        if not self.peek(kind="end"):
            self.fail("'@' between steps, or the end")
        return steps

    def call(self):
        if not self.peek(kind="name"):
            self.fail("a step such as " + next(iter(self.allowed)) + "(...)")
        name, col = self.tokens[self.k][1], self.tokens[self.k][2]
        if name not in self.allowed:
            raise LuxelError(f"{self.where}: unknown step {name!r} at column {col + 1} of "
                             f"{self.text!r}; expected one of {', '.join(self.allowed)}")
        self.k += 1
        self.take("(", f"'(' after {name}")
        args, kwargs = [], {}
        while not self.peek(")"):
            if args or kwargs:
                self.take(",", "',' or ')'")
            if self.peek(kind="name") and self.tokens[self.k + 1][1] == "=":
                key = self.tokens[self.k][1]
                self.k += 2
                kwargs[key] = self.value(angle=False)
            else:
                if kwargs:
                    self.fail("a keyword argument (name=value) after a keyword argument")
                args.append(self.value(angle=len(args) == self.allowed[name]))
        self.k += 1
        end = self.tokens[self.k - 1][2] + 1
        label = " ".join(self.text[col:end].split())
        try:
            matrix = getattr(T, name)(*args, **kwargs)
        except TypeError as exc:  # wrong number or names of arguments
            detail = str(exc).split(") ", 1)[-1]
            raise LuxelError(f"{self.where}: {label}: {detail}") from None
        return Step(label, matrix, name)

    def value(self, angle):
        if self.peek("(") or self.peek("["):
            close = ")" if self.peek("(") else "]"
            self.k += 1
            items = [self.number(angle=False)]
            while self.peek(","):
                self.k += 1
                items.append(self.number(angle=False))
            self.take(close, f"',' or {close!r}")
            return tuple(items)
        return self.number(angle)

    def number(self, angle):
        x = self.factor()
        while self.peek("*") or self.peek("/"):
            op = self.tokens[self.k][1]
            self.k += 1
            y = self.factor()
            if op == "/" and y == 0:
                self.k -= 1
                self.fail("a divisor other than 0")
            x = x * y if op == "*" else x / y
        if self.peek("deg") or self.peek("°"):
            if not angle:
                self.fail("no unit here (deg / ° only on a rotation's angle)")
            self.k += 1
            return math.radians(x)
        if self.peek("rad"):
            if not angle:
                self.fail("no unit here (rad only on a rotation's angle)")
            self.k += 1
        return x

    def factor(self):
        kind, value, _ = self.tokens[self.k]
        if kind == "number":
            self.k += 1
            if self.peek("pi"):  # 2pi
                self.k += 1
                return float(value) * math.pi
            return float(value)
        if value == "pi":
            self.k += 1
            return math.pi
        if value == "-" or (kind == "name" and value == "minus"):
            self.k += 1
            return -self.factor()
        self.fail("a number (or pi), e.g. 30deg, -1.5, pi/6")


def parse_steps(text, dims=None, where="plot-transforms"):
    """The steps of ``text``, in transforms' call syntax: one call, or several joined by
    '@' as in Python (``rotate2d(30deg, about=(1, 1)) @ scale2d(2, 1)``). Angles are
    radians unless marked ``deg`` or ``°`` (``30deg``, ``pi/6``); points are tuples.
    Parsed, never evaluated: anything else is a one-line LuxelError saying what was
    expected where. dims: 2 or 3 to allow only that kind of step."""
    if not isinstance(text, str) or not text.strip():
        raise LuxelError(f"{where}: expected a step such as 'rotate2d(30deg, about=(1, 1))', "
                         f"got {text!r}")
    allowed = {2: STEPS_2D, 3: STEPS_3D}.get(dims, {**STEPS_2D, **STEPS_3D})
    return _Parser(text, where, allowed).steps()


def as_steps(steps, dims, where):
    """Steps (matrices, (label, matrix) pairs, Step or text) → [Step], all of one size."""
    out = []
    for i, s in enumerate(steps):
        if isinstance(s, str):
            out.extend(parse_steps(s, dims, where))
            continue
        if isinstance(s, Step):
            out.append(s)
            continue
        label = f"M{i + 1}"
        if isinstance(s, tuple) and len(s) == 2 and isinstance(s[0], str):
            label, s = s
        try:
            m = np.asarray(s, dtype=np.float64)
        except (TypeError, ValueError):
            raise LuxelError(f"{where}: step {i + 1} must be a matrix or text such as "
                             f"'rotate2d(30deg)', got {type(s).__name__}") from None
        out.append(Step(label, m))
    if not out:
        raise LuxelError(f"{where}: needs at least one step")
    for s in out:
        if s.matrix.shape != (dims + 1, dims + 1) or not np.isfinite(s.matrix).all():
            raise LuxelError(f"{where}: step {s.label!r} must be a finite {dims + 1}x{dims + 1} "
                             f"matrix ({dims}D), got shape {s.matrix.shape}")
    return out


# --------------------------------------------------------------------- drawing

def _figure(**kwargs):
    try:
        from matplotlib.figure import Figure
    except ImportError:
        raise LuxelError("plots need matplotlib: pip install 'luxel[plot]'") from None
    return Figure(layout="constrained", **kwargs)


def matrix_text(m):
    """A matrix as bracketed rows of numbers (monospace), for a panel's label."""
    cells = [[("0" if abs(x) < 5e-13 else f"{x:.3g}") for x in row] for row in m]
    width = max(len(c) for row in cells for c in row)
    n = len(cells)
    lines = []
    for i, row in enumerate(cells):
        left, right = ("⎡", "⎤") if i == 0 else (("⎣", "⎦") if i == n - 1 else ("⎢", "⎥"))
        lines.append(left + " ".join(c.rjust(width) for c in row) + right)
    return "\n".join(lines)


def _title(step):
    eq = EQUATIONS.get(step.name)
    return step.label + (f"  [{eq}]" if eq else "")


def _wrapped(text, width=38):
    import textwrap
    return "\n".join(textwrap.wrap(text, width, break_on_hyphens=False))


def _product_label(steps):
    return " @ ".join(s.label for s in steps)


def _panels(steps, points, inches):
    """A Figure for the composition and its panels: (step, points before, after, title
    prefix) for each step in the order they act (A @ B applies B first), then the product
    at once; and the bounds of all the points (and of the origin)."""
    acting = steps[::-1]
    stages = [points]
    for s in acting:
        stages.append(T.apply(s.matrix, stages[-1]))
    product = T.compose(*[s.matrix for s in steps])
    at_once = T.apply(product, points)
    every = np.concatenate(stages + [at_once, np.zeros((1, points.shape[1]))])
    panels = [(s, stages[i], stages[i + 1], f"step {i + 1}: ") for i, s in enumerate(acting)]
    panels.append((Step(_product_label(steps), product), points, at_once, "all at once: M = "))
    fig = _figure(figsize=(inches[0] * len(panels), inches[1]))
    fig.suptitle(f"M = {_product_label(steps)}: the steps act right to left "
                 f"(A @ B applies B first)", fontsize=10)
    return fig, panels, stages[-1], every.min(0), every.max(0)


def transform2d(shape=None, *steps):
    """A 2D polygon (N, 2) — default the letter F — before and after each step of the
    composition ``steps[0] @ steps[1] @ ...``, in the order they act (the last first), then
    the whole product applied at once. Each panel: the shape before (dashed) and after
    (filled), the step and its 3x3 matrix. Returns a matplotlib Figure."""
    steps = as_steps(steps, 2, "transform2d")
    shape = F_SHAPE if shape is None else np.asarray(shape, dtype=np.float64)
    if shape.ndim != 2 or shape.shape[1] != 2 or len(shape) < 3:
        raise LuxelError(f"transform2d: shape must be a polygon of (x, y) points, (N >= 3, 2), "
                         f"got shape {shape.shape}")
    fig, panels, last, lo, hi = _panels(steps, shape, (3.2, 4.4))
    pad = 0.08 * max(hi - lo) + 0.2
    n = len(panels)
    for i, (step, before, after, prefix) in enumerate(panels):
        ax = fig.add_subplot(1, n, i + 1)
        ax.set_aspect("equal")
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.axhline(0, color="#999", lw=0.6)
        ax.axvline(0, color="#999", lw=0.6)
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.fill(*before.T, fill=False, ls="--", ec="#777", lw=1, label="before")
        ax.fill(*after.T, fc="#4c8bd6", ec="#1f4f8f", alpha=0.75, lw=1.2, label="after")
        ax.plot(*after[0], "o", color="#c0392b", ms=4)  # the first corner, to follow it
        if i == n - 1:
            ax.plot(*last.T[:, list(range(len(shape))) + [0]], color="#e67e22", lw=1,
                    ls=":", label="after the steps")
        if step.name in ("rotate2d", "scale2d") and "about" in step.label:
            fixed = _fixed_point(step.matrix)
            if fixed is not None:
                ax.plot(*fixed, "+", color="#c0392b", ms=10, mew=2)
        ax.set_title(_wrapped(prefix + _title(step)), fontsize=8)
        ax.set_xlabel(matrix_text(step.matrix), fontsize=8, family="DejaVu Sans Mono")
        ax.tick_params(labelsize=7)
        if i == 0:
            ax.legend(fontsize=7, loc="best")
    return fig


def _fixed_point(m):
    """The point a 2D affine map keeps fixed (the 'about' of a rotation or scaling)."""
    a = m[:2, :2] - np.eye(2)
    if abs(np.linalg.det(a)) < 1e-12:
        return None
    return np.linalg.solve(a, -m[:2, 2])


def f_mesh():
    """The letter F as a 3D mesh: three boxes (stem, top arm, middle arm), 0.4 deep."""
    from .geometry import Mesh, primitives
    boxes = [((0.2, 1.0, 0.2), (0.4, 2.0, 0.4)), ((0.8, 1.8, 0.2), (0.8, 0.4, 0.4)),
             ((0.7, 1.0, 0.2), (0.6, 0.4, 0.4))]
    cube = primitives.cube(size=1.0)
    positions, faces = [], []
    for centre, size in boxes:
        faces.append(cube.faces + sum(len(p) for p in positions))
        positions.append(cube.positions * size + centre)
    return Mesh(np.concatenate(positions), np.concatenate(faces), name="F")


def _draw_mesh(ax, positions, faces, **style):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    ax.add_collection3d(Poly3DCollection(positions[faces], **style))


def _axes_arrows(ax, length, turn=None):
    """The world axes x, y, z from the origin, and for a rotation about one of them an arc
    showing its positive direction (the notes' table: x: y → z, y: z → x, z: x → y)."""
    for k, (name, colour) in enumerate((("x", "#c0392b"), ("y", "#27ae60"), ("z", "#2c6fbb"))):
        tip = np.zeros(3)
        tip[k] = length
        ax.quiver(0, 0, 0, *tip, color=colour, arrow_length_ratio=0.12, lw=1.5)
        ax.text(*(tip * 1.08), name, color=colour, fontsize=9, weight="bold")
    if turn in POSITIVE_TURN:
        axis = "xyz".index(turn[-1])
        i, j = (axis + 1) % 3, (axis + 2) % 3  # x: y → z, y: z → x, z: x → y
        t = np.linspace(0.0, 1.35, 30)
        arc = np.zeros((len(t), 3))
        arc[:, i] = 0.45 * length * np.cos(t)
        arc[:, j] = 0.45 * length * np.sin(t)
        ax.plot(*arc.T, color="#8e44ad", lw=2)
        ax.quiver(*arc[-2], *(arc[-1] - arc[-2]) * 4, color="#8e44ad", arrow_length_ratio=1.0)


def transform3d(mesh=None, *steps):
    """A mesh — default a 3D letter F — before and after each step of the composition
    ``steps[0] @ steps[1] @ ...`` in the order they act, then the product at once, with the
    world axes and, for rotate_x / rotate_y / rotate_z, the positive direction of the
    turn (x: y → z, y: z → x, z: x → y). Each panel is labelled with its 4x4 matrix."""
    steps = as_steps(steps, 3, "transform3d")
    if mesh is None:
        mesh = f_mesh()
    positions = np.asarray(getattr(mesh, "positions", None), dtype=np.float64)
    faces = np.asarray(getattr(mesh, "faces", None))
    if positions.ndim != 2 or positions.shape[1] != 3:
        raise LuxelError("transform3d: mesh must be a luxel Mesh (positions (V, 3), faces (F, 3))")
    fig, panels, _, lo, hi = _panels(steps, positions, (3.6, 5.6))
    centre, half = (lo + hi) / 2, (hi - lo).max() / 2 + 0.3
    n = len(panels)
    for i, (step, before, after, prefix) in enumerate(panels):
        ax = fig.add_subplot(1, n, i + 1, projection="3d")
        _draw_mesh(ax, before, faces, facecolor=(0.6, 0.6, 0.6, 0.12), edgecolor=(0.4, 0.4, 0.4, 0.3),
                   lw=0.4)
        _draw_mesh(ax, after, faces, facecolor=(0.3, 0.55, 0.85, 0.6), edgecolor="#1f4f8f", lw=0.5)
        _axes_arrows(ax, max(1.0, 0.8 * half), step.name)
        for axis, setter in enumerate((ax.set_xlim, ax.set_ylim, ax.set_zlim)):
            setter(centre[axis] - half, centre[axis] + half)
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(elev=22, azim=35, vertical_axis="y")
        ax.set_xlabel("x", fontsize=7)
        ax.set_ylabel("y", fontsize=7)
        ax.set_zlabel("z", fontsize=7)
        ax.tick_params(labelsize=6)
        turn = POSITIVE_TURN.get(step.name)
        title = _wrapped(prefix + _title(step), 44) + (f"\npositive turn: {turn}" if turn else "")
        ax.set_title(title, fontsize=8)
        ax.text2D(0.5, -0.02, matrix_text(step.matrix), transform=ax.transAxes, ha="center",
                  va="top", fontsize=8, family="DejaVu Sans Mono")
    return fig


def camera_frustum(camera, aspect=4 / 3):
    """A sketch of a camera's view volume in world space: the eye, the view direction, the
    near and far planes (a perspective camera's frustum, or an orthographic camera's box)
    and the field of view, for an image of width/height ``aspect``."""
    from .scene.camera import Camera
    if not isinstance(camera, Camera):
        raise LuxelError(f"camera_frustum: camera must be a luxel Camera or OrthographicCamera, "
                         f"got {type(camera).__name__}")
    if not aspect > 0:
        raise LuxelError(f"camera_frustum: aspect must be positive, got {aspect!r}")
    V = camera.view_matrix()
    right, up, back = V[0, :3], V[1, :3], V[2, :3]
    eye, forward = camera.eye, -back

    def rectangle(distance):
        if camera.orthographic:
            h = camera.height / 2
        else:
            h = distance * math.tan(camera.fovy / 2)
        w = h * aspect
        c = eye + distance * forward
        return np.array([c + sx * w * right + sy * h * up
                         for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])

    near, far = rectangle(camera.near), rectangle(camera.far)
    fig = _figure(figsize=(6.4, 5.2))
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    ax.add_collection3d(Poly3DCollection([near], facecolor=(0.2, 0.6, 0.3, 0.35),
                                         edgecolor="#1e7d3a"))
    ax.add_collection3d(Poly3DCollection([far], facecolor=(0.2, 0.4, 0.8, 0.15),
                                         edgecolor="#2c5aa0"))
    for a, b in zip(near if camera.orthographic else [eye] * 4, far):
        ax.plot(*np.stack([a, b]).T, color="#777", lw=0.8)
    ax.scatter(*eye, color="#c0392b", s=30)
    ax.text(*eye, "  eye", color="#c0392b", fontsize=8)
    ax.quiver(*eye, *(forward * camera.near * 1.6), color="#c0392b", arrow_length_ratio=0.25)
    ax.plot(*np.stack([eye, camera.target]).T, color="#c0392b", lw=0.8, ls="--")
    ax.text(*camera.target, " target", fontsize=8)
    ax.text(*near[2], f" near = {camera.near:g}", fontsize=8, color="#1e7d3a")
    ax.text(*far[2], f" far = {camera.far:g}", fontsize=8, color="#2c5aa0")
    if camera.orthographic:
        what = f"orthographic, height {camera.height:g}, aspect {aspect:.3g}"
    else:
        fovx = 2 * math.degrees(math.atan(math.tan(camera.fovy / 2) * aspect))
        what = (f"perspective, fovy = {math.degrees(camera.fovy):.3g}°, fovx = {fovx:.3g}° "
                f"(aspect {aspect:.3g})")
    ax.set_title(f"camera view volume: {what}\nthe camera looks down its −z; only what lies "
                 f"between near and far is seen", fontsize=9)
    points = np.concatenate([near, far, [eye, camera.target]])
    lo, hi = points.min(0), points.max(0)
    centre, half = (lo + hi) / 2, (hi - lo).max() / 2
    for axis, setter in enumerate((ax.set_xlim, ax.set_ylim, ax.set_zlim)):
        setter(centre[axis] - half, centre[axis] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=18, azim=-50, vertical_axis="y")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    return fig


def save_figure(fig, path, dpi=100):
    """Write a Figure to ``path`` (format from the extension), atomically."""
    save_image(figure_pixels(fig, dpi), path)
