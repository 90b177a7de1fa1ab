"""Geometric transformations: homogeneous matrices for 2D and 3D (SPEC §2).

Conventions (SPEC §1):

- Matrices are float64 NumPy arrays: 3x3 for 2D, 4x4 for 3D.
- Points are column vectors: a transform is applied as ``M @ p``, and
  ``A @ B`` applies ``B`` first (so ``compose(A, B, C) == A @ B @ C``).
- Angles are radians. Positive rotation follows the right-hand rule: about x,
  y turns towards z; about y, z towards x; about z, x towards y.
- The camera looks down its local -z; ``perspective`` and ``orthographic``
  produce OpenGL clip space (z_ndc in [-1, 1]) and ``viewport`` maps NDC to
  window coordinates with y up and depth in [0, 1].

Bad input raises `LuxelError` with a one-line message naming the function and
the argument.
"""

from contextlib import contextmanager

import numpy as np

from .errors import LuxelError

__all__ = [
    "translate2d", "scale2d", "rotate2d",
    "translate", "scale", "rotate_x", "rotate_y", "rotate_z", "rotate",
    "look_at", "perspective", "orthographic", "viewport",
    "apply", "normal_matrix", "inverse", "compose", "MatrixStack",
]

_EPS = np.finfo(np.float64).eps


# ----------------------------------------------------------------- validation

def _fmt(v):
    """Format a number or small vector compactly on one line."""
    a = np.asarray(v, dtype=np.float64)
    if a.ndim == 0:
        return f"{float(a):g}"
    return "(" + ", ".join(f"{x:g}" for x in a.ravel()) + ")"


def _floats(fn, name, value, what):
    """``value`` as a float64 array, or LuxelError: `fn`'s `name` must be `what`."""
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise LuxelError(f"{fn}: {name} must be {what}, got {value!r}") from None


def _scalar(fn, name, value):
    """A finite float, or LuxelError naming `fn` and `name`."""
    x = _floats(fn, name, value, "a number")
    if x.ndim != 0:
        raise LuxelError(f"{fn}: {name} must be a number, got shape {x.shape}")
    if not np.isfinite(x):
        raise LuxelError(f"{fn}: {name} must be finite, got {float(x)}")
    return float(x)


def _vector(fn, name, value, n):
    """A finite float64 vector of length n, or LuxelError."""
    v = _floats(fn, name, value, f"{n} numbers")
    if v.shape != (n,):
        raise LuxelError(f"{fn}: {name} must have shape ({n},), got {v.shape}")
    if not np.isfinite(v).all():
        raise LuxelError(f"{fn}: {name} must be finite, got {_fmt(v)}")
    return v


def _matrix(fn, name, value, sizes=(3, 4)):
    """A finite square float64 matrix whose size is in `sizes`, or LuxelError."""
    m = _floats(fn, name, value, "a matrix")
    if m.ndim != 2 or m.shape[0] != m.shape[1] or m.shape[0] not in sizes:
        want = " or ".join(f"{n}x{n}" for n in sizes)
        raise LuxelError(f"{fn}: {name} must be {want}, got shape {m.shape}")
    if not np.isfinite(m).all():
        raise LuxelError(f"{fn}: {name} must be finite, got non-finite entries")
    return m


def _about(m, fixed):
    """T(F) M T(-F): M acting about the fixed point F instead of the origin, eq. (12)."""
    n = len(fixed)
    t = np.eye(n + 1)
    t[:n, n] = fixed
    ti = np.eye(n + 1)
    ti[:n, n] = -fixed
    return t @ m @ ti


# ------------------------------------------------------------------------- 2D

def translate2d(tx, ty):
    """3x3 translation, eq. (1)(2): x' = x + Tx, y' = y + Ty."""
    m = np.eye(3)
    m[0, 2] = _scalar("translate2d", "tx", tx)
    m[1, 2] = _scalar("translate2d", "ty", ty)
    return m


def scale2d(sx, sy=None, about=None):
    """3x3 scaling, eq. (3)(4): x' = Sx x, y' = Sy y (sy defaults to sx).

    With ``about=(x, y)`` the scaling keeps that point fixed: T(F) S T(-F).
    """
    sx = _scalar("scale2d", "sx", sx)
    sy = sx if sy is None else _scalar("scale2d", "sy", sy)
    m = np.diag([sx, sy, 1.0])
    return m if about is None else _about(m, _vector("scale2d", "about", about, 2))


def rotate2d(angle, about=None):
    """3x3 rotation by `angle`, eq. (5)-(7): x' = x cos - y sin, y' = x sin + y cos.

    Counter-clockwise for positive angles; ``about=(x, y)`` rotates about that point.
    """
    a = _scalar("rotate2d", "angle", angle)
    c, s = np.cos(a), np.sin(a)
    m = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return m if about is None else _about(m, _vector("rotate2d", "about", about, 2))


# ------------------------------------------------------------------------- 3D

def translate(tx, ty, tz):
    """4x4 translation, eq. (8)(9)."""
    m = np.eye(4)
    m[:3, 3] = [_scalar("translate", n, v) for n, v in (("tx", tx), ("ty", ty), ("tz", tz))]
    return m


def scale(sx, sy=None, sz=None, about=None):
    """4x4 scaling about the origin, eq. (10)(11); uniform when only `sx` is given.

    With ``about=F`` it is T(F) S T(-F), eq. (12)(13), whose last column is
    ((1 - Sx) xF, (1 - Sy) yF, (1 - Sz) zF).
    """
    sx = _scalar("scale", "sx", sx)
    if sy is None and sz is None:
        sy = sz = sx
    elif sy is None or sz is None:
        raise LuxelError("scale: give sx alone (uniform) or all of sx, sy, sz; "
                         f"got sy={sy!r}, sz={sz!r}")
    else:
        sy, sz = _scalar("scale", "sy", sy), _scalar("scale", "sz", sz)
    m = np.diag([sx, sy, sz, 1.0])
    return m if about is None else _about(m, _vector("scale", "about", about, 3))


def _axis_rotation(fn, angle, i, j):
    """Rotation turning axis i towards axis j (right-hand rule)."""
    a = _scalar(fn, "angle", angle)
    c, s = np.cos(a), np.sin(a)
    m = np.eye(4)
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def rotate_x(angle):
    """4x4 rotation about x, eq. (16)(17): y' = y cos - z sin, z' = y sin + z cos."""
    return _axis_rotation("rotate_x", angle, 1, 2)


def rotate_y(angle):
    """4x4 rotation about y, eq. (18)(19) as corrected in SPEC §2.

    Upper 3x3 [[c, 0, s], [0, 1, 0], [-s, 0, c]]: x' = x cos + z sin, z' = -x sin + z cos.
    """
    return _axis_rotation("rotate_y", angle, 2, 0)


def rotate_z(angle):
    """4x4 rotation about z, eq. (14)(15): x' = x cos - y sin, y' = x sin + y cos."""
    return _axis_rotation("rotate_z", angle, 0, 1)


def rotate(angle, axis, about=None):
    """4x4 rotation by `angle` about `axis` (3,), through the point `about` (3,) if given.

    Rodrigues' formula R = cI + s[k]x + (1 - c) k k^T with k = axis/|axis|; for the
    coordinate axes it equals rotate_x/y/z (right-hand rule). About a point: T(F) R T(-F).
    """
    a = _scalar("rotate", "angle", angle)
    k = _vector("rotate", "axis", axis, 3)
    n = np.linalg.norm(k)
    if n == 0.0:
        raise LuxelError(f"rotate: axis must be non-zero, got {_fmt(k)}")
    x, y, z = k / n
    c, s = np.cos(a), np.sin(a)
    cross = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    m = np.eye(4)
    m[:3, :3] = c * np.eye(3) + s * cross + (1.0 - c) * np.outer([x, y, z], [x, y, z])
    return m if about is None else _about(m, _vector("rotate", "about", about, 3))


# ------------------------------------------------------------ camera, viewing

def _cross(a, b):
    """a x b of two 3-vectors: np.cross's products, without its general-axis set-up
    (most of a look-at's time: docs/performance.md)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def look_at(eye, target, up):
    """4x4 view matrix as gluLookAt: `eye` goes to the origin, `target` onto -z.

    eye, target, up: (3,). Rows of the rotation are s = f x up, u = s x f, -f,
    with f = (target - eye)/|target - eye|; then the eye is translated to the origin.
    """
    eye = _vector("look_at", "eye", eye, 3)
    target = _vector("look_at", "target", target, 3)
    up = _vector("look_at", "up", up, 3)
    d = target - eye
    dn = np.linalg.norm(d)
    if dn == 0.0 or dn <= 8 * _EPS * max(np.linalg.norm(eye), np.linalg.norm(target)):
        raise LuxelError(f"look_at: eye and target must differ, both are {_fmt(eye)}")
    un = np.linalg.norm(up)
    if un == 0.0:
        raise LuxelError("look_at: up must be non-zero, got (0, 0, 0)")
    f = d / dn
    s = _cross(f, up / un)
    sn = np.linalg.norm(s)
    if sn <= 1e-12:
        raise LuxelError(f"look_at: up {_fmt(up)} is parallel to the view direction {_fmt(f)}")
    s /= sn
    u = _cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fovy, aspect, near, far):
    """4x4 projection as gluPerspective: eye space to OpenGL clip space.

    fovy: full vertical field of view in (0, pi); aspect = width/height > 0;
    0 < near < far. The plane z = -near maps to z_ndc = -1, z = -far to +1.
    """
    fovy = _scalar("perspective", "fovy", fovy)
    aspect = _scalar("perspective", "aspect", aspect)
    near = _scalar("perspective", "near", near)
    far = _scalar("perspective", "far", far)
    if not 0.0 < fovy < np.pi:
        raise LuxelError(f"perspective: fovy must be in (0, pi) radians, got {fovy:g}")
    if aspect <= 0.0:
        raise LuxelError(f"perspective: aspect must be > 0, got {aspect:g}")
    if near <= 0.0:
        raise LuxelError(f"perspective: near must be > 0, got {near:g}")
    if far <= near:
        raise LuxelError(f"perspective: far must be > near ({near:g}), got {far:g}")
    f = 1.0 / np.tan(fovy / 2.0)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = f / aspect, f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def orthographic(left, right, bottom, top, near, far):
    """4x4 projection as glOrtho: the box [l, r] x [b, t] x [-near, -far] to [-1, 1]^3.

    near and far are distances along -z (they may be negative), as in glOrtho.
    """
    v = {n: _scalar("orthographic", n, x) for n, x in
         (("left", left), ("right", right), ("bottom", bottom),
          ("top", top), ("near", near), ("far", far))}
    for lo, hi in (("left", "right"), ("bottom", "top"), ("near", "far")):
        if v[lo] == v[hi]:
            raise LuxelError(f"orthographic: {lo} and {hi} must differ, both are {v[lo]:g}")
    l, r, b, t, n, f = v.values()
    m = np.eye(4)
    m[0, 0], m[0, 3] = 2.0 / (r - l), -(r + l) / (r - l)
    m[1, 1], m[1, 3] = 2.0 / (t - b), -(t + b) / (t - b)
    m[2, 2], m[2, 3] = -2.0 / (f - n), -(f + n) / (f - n)
    return m


def viewport(width, height):
    """4x4 map from NDC to window coordinates (SPEC §1).

    x_w = (x + 1) W/2, y_w = (y + 1) H/2 (y up), z_w = (z + 1)/2. width, height > 0.
    """
    w = _scalar("viewport", "width", width)
    h = _scalar("viewport", "height", height)
    if w <= 0.0:
        raise LuxelError(f"viewport: width must be > 0, got {w:g}")
    if h <= 0.0:
        raise LuxelError(f"viewport: height must be > 0, got {h:g}")
    return np.array([[w / 2, 0.0, 0.0, w / 2],
                     [0.0, h / 2, 0.0, h / 2],
                     [0.0, 0.0, 0.5, 0.5],
                     [0.0, 0.0, 0.0, 1.0]])


# ------------------------------------------------------------ using matrices

def apply(M, points):
    """Apply M to an array of points; the leading shape is kept.

    - 3x3 M with (..., 2) points, or 4x4 M with (..., 3) points: the points get w = 1,
      are transformed, and divided by the resulting w (an error if w = 0).
    - 3x3 M with (..., 3) or 4x4 M with (..., 4) homogeneous points: M @ p, undivided.
    """
    M = _matrix("apply", "M", M)
    n = M.shape[0]
    try:
        p = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise LuxelError(f"apply: points must be an array of numbers, got {points!r}") from None
    if p.ndim == 0 or p.shape[-1] not in (n - 1, n):
        raise LuxelError(f"apply: points must have shape (..., {n - 1}) for a {n}x{n} matrix, "
                         f"got {p.shape} (or (..., {n}) homogeneous points)")
    bad = np.argwhere(~np.isfinite(p))
    if len(bad):
        raise LuxelError(f"apply: points must be finite, got {p[tuple(bad[0])]} "
                         f"at index {tuple(int(i) for i in bad[0])}")
    if p.shape[-1] == n:
        return p @ M.T
    h = p @ M[:, :-1].T + M[:, -1]
    w = h[..., -1]
    if np.all(w == 1.0):
        return h[..., :-1]
    zero = np.argwhere(w == 0.0)
    if len(zero):
        raise LuxelError(f"apply: the point at index {tuple(int(i) for i in zero[0])} maps to "
                         f"w = 0 (at infinity); pass (..., {n}) homogeneous points to keep w")
    return h[..., :-1] / w[..., None]


def _singular(m):
    """True when m is numerically singular (the criterion of numpy.linalg.matrix_rank)."""
    sv = np.linalg.svd(m, compute_uv=False)
    return sv[-1] <= sv[0] * m.shape[0] * _EPS


def inverse(M):
    """Inverse of a 3x3 or 4x4 matrix M; singular matrices raise LuxelError."""
    M = _matrix("inverse", "M", M)
    if _singular(M):
        raise LuxelError(f"inverse: M is singular ({M.shape[0]}x{M.shape[0]}), it has no inverse")
    return np.linalg.inv(M)


def transform_points(M, points):
    """Points (V, 3) by a 4x4 M: one matrix product and a translation when M is affine (a
    scene graph's matrices are: no divide by w), else `apply`'s divide by w."""
    if M[3, 0] == M[3, 1] == M[3, 2] == 0.0 and M[3, 3] == 1.0:
        return points @ M[:3, :3].T + M[:3, 3]
    return apply(M, points)


def normal_matrix(M):
    """3x3 matrix for normals: the inverse transpose of the upper 3x3 of M (SPEC §2).

    M: 4x4 (or 3x3). Normals n' = N @ n stay perpendicular to tangents t' = M3 @ t.
    The result is not normalised: renormalise the transformed normals.
    """
    a = _matrix("normal_matrix", "M", M)[:3, :3]
    if _singular(a):
        raise LuxelError("normal_matrix: the upper 3x3 of M is singular, normals are undefined")
    return np.linalg.inv(a).T


def compose(*Ms):
    """Product of the matrices in order: compose(A, B, C) == A @ B @ C (C applied first)."""
    if not Ms:
        raise LuxelError("compose: needs at least one matrix, got none")
    out = _matrix("compose", "Ms[0]", Ms[0]).copy()
    for i, m in enumerate(Ms[1:], 1):
        m = _matrix("compose", f"Ms[{i}]", m)
        if m.shape != out.shape:
            raise LuxelError(f"compose: Ms[{i}] has shape {m.shape}, Ms[0] has {out.shape}")
        out = out @ m
    return out


# --------------------------------------------------------------- matrix stack

class MatrixStack:
    """A stack of 4x4 matrices as OpenGL's modelview stack; starts with the identity.

    ``mult`` and the conveniences post-multiply (top = top @ M), so the most
    recently multiplied transform is applied to objects first, as glMultMatrix.
    The conveniences return the stack, so calls chain.
    """

    def __init__(self):
        self._stack = [np.eye(4)]

    def __len__(self):
        return len(self._stack)

    def __repr__(self):
        return f"MatrixStack(depth={len(self._stack)})"

    @property
    def top(self):
        """A copy of the current 4x4 matrix (changing it does not change the stack)."""
        return self._stack[-1].copy()

    def push(self):
        """Duplicate the top matrix (glPushMatrix)."""
        self._stack.append(self._stack[-1].copy())
        return self

    def pop(self):
        """Remove the top matrix and return it (glPopMatrix); the last one cannot be popped."""
        if len(self._stack) == 1:
            raise LuxelError("MatrixStack.pop: cannot pop the last matrix (more pops than pushes)")
        return self._stack.pop()

    def load(self, M):
        """Replace the top matrix with M (4x4), as glLoadMatrix."""
        self._stack[-1] = _matrix("MatrixStack.load", "M", M, sizes=(4,)).copy()
        return self

    def mult(self, M):
        """top = top @ M (4x4): M acts on objects first, as glMultMatrix."""
        self._stack[-1] = self._stack[-1] @ _matrix("MatrixStack.mult", "M", M, sizes=(4,))
        return self

    def translate(self, tx, ty, tz):
        """Post-multiply by translate(tx, ty, tz)."""
        return self.mult(translate(tx, ty, tz))

    def scale(self, sx, sy=None, sz=None, about=None):
        """Post-multiply by scale(sx, sy, sz, about)."""
        return self.mult(scale(sx, sy, sz, about))

    def rotate(self, angle, axis, about=None):
        """Post-multiply by rotate(angle, axis, about)."""
        return self.mult(rotate(angle, axis, about))

    @contextmanager
    def pushed(self):
        """``with stack.pushed(): ...`` pushes on entry and restores the depth on exit,
        even if the block raises."""
        depth = len(self._stack)
        self.push()
        try:
            yield self
        finally:
            del self._stack[depth:]
