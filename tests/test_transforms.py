"""Tests for luxel.transforms: hand-worked cases of SPEC §2 and independent references
(PyGLM, transforms3d)."""

import math

import numpy as np
import pytest
from pyglm import glm  # the independent references: test dependencies, never skipped
from transforms3d import axangles

from luxel import transforms as T
from luxel.errors import LuxelError

SEEDS = [0, 1, 2, 3, 4]
PI = math.pi


def G(m):
    """A PyGLM matrix as a NumPy matrix in math layout (glm stores columns)."""
    return np.array(m.to_list(), dtype=np.float64).T


def rand_unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


# ------------------------------------------------------------------ basics

def test_glm_layout_helper():
    # the helper puts glm's translation in the last column, as our matrices have it
    np.testing.assert_array_equal(G(glm.translate(glm.dmat4(1), glm.dvec3(1, 2, 3)))[:3, 3],
                                  [1, 2, 3])


@pytest.mark.parametrize("M", [
    T.translate2d(1, 2), T.scale2d(2), T.rotate2d(0.3), T.translate(1, 2, 3), T.scale(2),
    T.rotate_x(0.1), T.rotate_y(0.1), T.rotate_z(0.1), T.rotate(0.1, (1, 1, 0)),
    T.look_at((0, 0, 5), (0, 0, 0), (0, 1, 0)), T.perspective(1, 1, 1, 10),
    T.orthographic(-1, 1, -1, 1, 1, 10), T.viewport(640, 480),
    T.normal_matrix(T.scale(1, 2, 3)), T.inverse(T.scale(2)), T.compose(T.scale(2)),
])
def test_float64_arrays(M):
    assert isinstance(M, np.ndarray) and M.dtype == np.float64


def test_translate2d():
    np.testing.assert_allclose(T.apply(T.translate2d(3, -2), [1, 1]), [4, -1])
    np.testing.assert_array_equal(T.translate2d(3, -2), [[1, 0, 3], [0, 1, -2], [0, 0, 1]])


def test_scale2d():
    np.testing.assert_array_equal(T.scale2d(2, 3), np.diag([2, 3, 1]))
    np.testing.assert_array_equal(T.scale2d(2), np.diag([2, 2, 1]))  # sy defaults to sx
    np.testing.assert_allclose(T.apply(T.scale2d(0.5), [4, 2]), [2, 1])  # < 1 shrinks


def test_scale2d_about_fixed_point():
    F = np.array([3.0, -1.0])
    M = T.scale2d(2, 5, about=F)
    np.testing.assert_allclose(M[:2, 2], [(1 - 2) * 3, (1 - 5) * -1])
    np.testing.assert_allclose(T.apply(M, F), F)
    np.testing.assert_allclose(T.apply(M, F + [1, 1]), F + [2, 5])


def test_rotate2d_quarter_turn():
    np.testing.assert_allclose(T.apply(T.rotate2d(PI / 2), [1, 0]), [0, 1], atol=1e-15)
    np.testing.assert_allclose(T.apply(T.rotate2d(PI / 2), [0, 1]), [-1, 0], atol=1e-15)


@pytest.mark.parametrize("seed", SEEDS)
def test_rotate2d_expanded_formulas(seed):
    # eq. (5)-(7): a point at radius R, angle alpha, rotated by beta lands at alpha + beta:
    # x' = R cos(a+b) = R cos a cos b - R sin a sin b,
    # y' = R sin(a+b) = R cos a sin b + R sin a cos b  (the "+" of the corrected eq. 6)
    rng = np.random.default_rng(seed)
    R, alpha, beta = rng.uniform(0.1, 5), rng.uniform(-PI, PI), rng.uniform(-PI, PI)
    p = R * np.array([math.cos(alpha), math.sin(alpha)])
    q = T.apply(T.rotate2d(beta), p)
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    np.testing.assert_allclose(q, [R * ca * cb - R * sa * sb, R * ca * sb + R * sa * cb],
                               atol=1e-12)
    np.testing.assert_allclose(q, R * np.array([math.cos(alpha + beta), math.sin(alpha + beta)]),
                               atol=1e-12)
    x, y = p
    np.testing.assert_allclose(q, [x * cb - y * sb, x * sb + y * cb], atol=1e-12)


def test_rotate2d_about_point():
    M = T.rotate2d(PI / 2, about=(1, 1))
    np.testing.assert_allclose(T.apply(M, [1, 1]), [1, 1], atol=1e-15)
    np.testing.assert_allclose(T.apply(M, [2, 1]), [1, 2], atol=1e-15)


# ------------------------------------------------------------------- 3D

def test_translate():
    np.testing.assert_allclose(T.apply(T.translate(1, 2, 3), [1, 1, 1]), [2, 3, 4])
    np.testing.assert_array_equal(T.translate(1, 2, 3)[:3, 3], [1, 2, 3])


def test_scale_uniform_and_axes():
    np.testing.assert_array_equal(T.scale(2), np.diag([2, 2, 2, 1]))
    np.testing.assert_array_equal(T.scale(2, 3, 4), np.diag([2, 3, 4, 1]))


@pytest.mark.parametrize("seed", SEEDS)
def test_scale_about_fixed_point(seed):
    rng = np.random.default_rng(seed)
    S = rng.uniform(-3, 3, size=3)
    F = rng.uniform(-5, 5, size=3)
    M = T.scale(*S, about=F)
    # eq. (12)(13): last column ((1-Sx) xF, (1-Sy) yF, (1-Sz) zF) and F stays put
    np.testing.assert_allclose(M[:3, 3], (1 - S) * F, atol=1e-12)
    np.testing.assert_allclose(np.diag(M), [*S, 1], atol=1e-12)
    np.testing.assert_allclose(T.apply(M, F), F, atol=1e-12)
    np.testing.assert_allclose(M, T.translate(*F) @ T.scale(*S) @ T.translate(*-F), atol=1e-12)
    p = rng.normal(size=3)
    np.testing.assert_allclose(T.apply(M, F + p), F + S * p, atol=1e-12)


def test_rotate_y_corrected_eq19():
    a = 0.7
    c, s = math.cos(a), math.sin(a)
    np.testing.assert_allclose(T.rotate_y(a)[:3, :3], [[c, 0, s], [0, 1, 0], [-s, 0, c]])
    # x' = x cos + z sin (eq. 18 with z, not y), z' = -x sin + z cos
    x, y, z = 1.5, -2.0, 0.5
    np.testing.assert_allclose(T.apply(T.rotate_y(a), [x, y, z]),
                               [x * c + z * s, y, -x * s + z * c])
    np.testing.assert_allclose(T.apply(T.rotate_y(PI / 2), [0, 0, 1]), [1, 0, 0], atol=1e-15)


def test_rotate_x_and_z_formulas():
    a = 0.4
    c, s = math.cos(a), math.sin(a)
    x, y, z = 1.5, -2.0, 0.5
    np.testing.assert_allclose(T.apply(T.rotate_z(a), [x, y, z]), [x * c - y * s, x * s + y * c, z])
    np.testing.assert_allclose(T.apply(T.rotate_x(a), [x, y, z]), [x, y * c - z * s, y * s + z * c])


@pytest.mark.parametrize("rot, frm, to", [
    (T.rotate_x, [0, 1, 0], [0, 0, 1]),  # about x, y turns towards z
    (T.rotate_y, [0, 0, 1], [1, 0, 0]),  # about y, z towards x
    (T.rotate_z, [1, 0, 0], [0, 1, 0]),  # about z, x towards y
])
def test_right_hand_rule(rot, frm, to):
    np.testing.assert_allclose(T.apply(rot(PI / 2), frm), to, atol=1e-15)
    # a small positive angle moves the point towards `to`
    assert np.dot(T.apply(rot(0.1), frm), to) > 0


@pytest.mark.parametrize("axis, rot", [((1, 0, 0), T.rotate_x), ((0, 1, 0), T.rotate_y),
                                       ((0, 0, 1), T.rotate_z)])
@pytest.mark.parametrize("angle", [-2.0, 0.3, PI / 2, 3.0])
def test_rotate_axis_matches_coordinate_rotations(axis, rot, angle):
    np.testing.assert_allclose(T.rotate(angle, axis), rot(angle), atol=1e-15)
    np.testing.assert_allclose(T.rotate(angle, 7 * np.array(axis)), rot(angle), atol=1e-15)


@pytest.mark.parametrize("seed", SEEDS)
def test_rotate_arbitrary_axis_through_point(seed):
    rng = np.random.default_rng(seed)
    axis, F, angle = rng.normal(size=3), rng.uniform(-5, 5, size=3), rng.uniform(-PI, PI)
    M = T.rotate(angle, axis, about=F)
    on_axis = F + np.outer(rng.uniform(-3, 3, size=4), axis)
    np.testing.assert_allclose(T.apply(M, on_axis), on_axis, atol=1e-12)
    # the rigid part is a proper rotation, and the distance to the axis is kept
    R = M[:3, :3]
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    p = rng.normal(size=3) * 3
    k = axis / np.linalg.norm(axis)
    def dist(q):
        return np.linalg.norm(np.cross(q - F, k))
    assert dist(T.apply(M, p)) == pytest.approx(dist(p))


@pytest.mark.parametrize("seed", SEEDS)
def test_rotate_against_transforms3d_and_glm(seed):
    rng = np.random.default_rng(seed)
    axis, angle = rng.normal(size=3), rng.uniform(-PI, PI)
    np.testing.assert_allclose(T.rotate(angle, axis)[:3, :3], axangles.axangle2mat(axis, angle),
                               atol=1e-12)
    ref = G(glm.rotate(glm.dmat4(1), angle, glm.dvec3(*axis)))
    np.testing.assert_allclose(T.rotate(angle, axis), ref, atol=1e-12)


@pytest.mark.parametrize("seed", SEEDS)
def test_translate_scale_against_glm(seed):
    rng = np.random.default_rng(seed)
    t, s = rng.normal(size=3), rng.uniform(0.1, 3, size=3)
    np.testing.assert_allclose(T.translate(*t), G(glm.translate(glm.dmat4(1), glm.dvec3(*t))))
    np.testing.assert_allclose(T.scale(*s), G(glm.scale(glm.dmat4(1), glm.dvec3(*s))))
    # glm.translate(M, v) is M @ T(v): the same order as compose / MatrixStack.mult
    R = glm.rotate(glm.dmat4(1), 0.5, glm.dvec3(0, 1, 0))
    np.testing.assert_allclose(T.compose(T.rotate_y(0.5), T.translate(*t)),
                               G(glm.translate(R, glm.dvec3(*t))), atol=1e-12)


# ------------------------------------------------------------ camera

@pytest.mark.parametrize("seed", SEEDS)
def test_look_at_against_glm(seed):
    rng = np.random.default_rng(seed)
    eye, target, up = rng.normal(size=3) * 5, rng.normal(size=3), rng.normal(size=3)
    ref = G(glm.lookAt(glm.dvec3(*eye), glm.dvec3(*target), glm.dvec3(*up)))
    np.testing.assert_allclose(T.look_at(eye, target, up), ref, atol=1e-12)


@pytest.mark.parametrize("seed", SEEDS)
def test_look_at_maps_eye_to_origin_target_to_minus_z(seed):
    rng = np.random.default_rng(seed)
    eye, target, up = rng.normal(size=3) * 5, rng.normal(size=3), rng.normal(size=3)
    V = T.look_at(eye, target, up)
    np.testing.assert_allclose(T.apply(V, eye), 0, atol=1e-12)
    np.testing.assert_allclose(T.apply(V, target), [0, 0, -np.linalg.norm(target - eye)],
                               atol=1e-12)
    R = V[:3, :3]
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)  # right-handed, no mirror
    # up projects to +y in view space (x = 0, y > 0)
    u = R @ up
    assert abs(u[0]) < 1e-12 and u[1] > 0


def test_look_at_hand_case():
    V = T.look_at((0, 0, 5), (0, 0, 0), (0, 1, 0))
    np.testing.assert_allclose(V, T.translate(0, 0, -5))
    V = T.look_at((5, 0, 0), (0, 0, 0), (0, 1, 0))  # looking down -x: x_world -> -z_view
    np.testing.assert_allclose(T.apply(V, [0, 0, 0]), [0, 0, -5], atol=1e-15)
    np.testing.assert_allclose(T.apply(V, [5, 0, -1]), [1, 0, 0], atol=1e-15)


@pytest.mark.parametrize("seed", SEEDS)
def test_perspective_against_glm(seed):
    rng = np.random.default_rng(seed)
    fovy, aspect = rng.uniform(0.1, 3.0), rng.uniform(0.3, 3)
    near = rng.uniform(0.01, 2)
    far = near + rng.uniform(0.5, 100)
    ref = G(glm.perspectiveRH_NO(fovy, aspect, near, far))  # float32 in PyGLM
    np.testing.assert_allclose(T.perspective(fovy, aspect, near, far), ref, rtol=2e-6, atol=1e-6)


@pytest.mark.parametrize("seed", SEEDS)
def test_perspective_near_far_planes(seed):
    rng = np.random.default_rng(seed)
    fovy, aspect = rng.uniform(0.1, 3.0), rng.uniform(0.3, 3)
    near = rng.uniform(0.01, 2)
    far = near + rng.uniform(0.5, 100)
    P = T.perspective(fovy, aspect, near, far)
    x, y = rng.normal(size=2)
    assert T.apply(P, [x, y, -near])[2] == pytest.approx(-1.0)
    assert T.apply(P, [x, y, -far])[2] == pytest.approx(1.0)
    # the top edge of the frustum at the near plane maps to y_ndc = 1, right edge to x_ndc = 1
    h = near * math.tan(fovy / 2)
    np.testing.assert_allclose(T.apply(P, [aspect * h, h, -near]), [1, 1, -1], atol=1e-9)
    # clip-space w is the distance in front of the eye
    np.testing.assert_allclose(T.apply(P, [x, y, -3.0, 1.0])[3], 3.0)


@pytest.mark.parametrize("seed", SEEDS)
def test_orthographic_against_glm(seed):
    rng = np.random.default_rng(seed)
    l, b, n = rng.uniform(-5, 0, size=3)
    r, t, f = l + rng.uniform(0.5, 5), b + rng.uniform(0.5, 5), n + rng.uniform(0.5, 50)
    ref = G(glm.orthoRH_NO(l, r, b, t, n, f))
    M = T.orthographic(l, r, b, t, n, f)
    np.testing.assert_allclose(M, ref, rtol=2e-6, atol=1e-6)
    np.testing.assert_allclose(T.apply(M, [l, b, -n]), [-1, -1, -1], atol=1e-12)
    np.testing.assert_allclose(T.apply(M, [r, t, -f]), [1, 1, 1], atol=1e-12)


def test_viewport_maps_ndc_corners_to_window_corners():
    W, H = 640, 480
    M = T.viewport(W, H)
    ndc = np.array([[-1, -1, -1], [1, -1, 1], [1, 1, -1], [-1, 1, 1], [0, 0, 0]])
    win = [[0, 0, 0], [W, 0, 1], [W, H, 0], [0, H, 1], [W / 2, H / 2, 0.5]]
    np.testing.assert_allclose(T.apply(M, ndc), win)


def test_full_pipeline_centre_of_view():
    # a point straight ahead of the camera lands at the window centre
    V = T.look_at((1, 2, 3), (4, 5, 6), (0, 1, 0))
    P = T.perspective(1.0, 4 / 3, 0.1, 100)
    win = T.apply(T.viewport(800, 600) @ P @ V, [4, 5, 6])
    np.testing.assert_allclose(win[:2], [400, 300])
    assert 0 < win[2] < 1


# ------------------------------------------------------------ apply

def test_apply_shapes():
    M = T.translate(1, 2, 3)
    pts = np.zeros((2, 5, 3))
    out = T.apply(M, pts)
    assert out.shape == (2, 5, 3)
    np.testing.assert_allclose(out, np.broadcast_to([1, 2, 3], (2, 5, 3)))
    assert T.apply(M, [0, 0, 0]).shape == (3,)
    assert T.apply(M, np.zeros((0, 3))).shape == (0, 3)
    assert T.apply(T.translate2d(1, 1), np.zeros((4, 2))).shape == (4, 2)


def test_apply_homogeneous_is_undivided():
    P = T.perspective(1.0, 1.0, 1.0, 10.0)
    h = T.apply(P, [[0, 0, -2, 1], [1, 1, -4, 1]])
    assert h.shape == (2, 4)
    np.testing.assert_allclose(h[:, 3], [2, 4])  # w_clip = -z_eye
    np.testing.assert_allclose(T.apply(P, [[0, 0, -2], [1, 1, -4]]), h[:, :3] / h[:, 3:])
    h2 = T.apply(T.scale2d(2), [1, 1, 2])  # 3x3 with homogeneous 2D points
    np.testing.assert_allclose(h2, [2, 2, 2])


def test_apply_matches_matmul():
    rng = np.random.default_rng(7)
    M = rng.normal(size=(4, 4))
    p = rng.normal(size=(10, 3))
    h = (M @ np.c_[p, np.ones(10)].T).T
    np.testing.assert_allclose(T.apply(M, p), h[:, :3] / h[:, 3:])


# ------------------------------------------------------------ normals, inverse, compose

@pytest.mark.parametrize("seed", SEEDS)
def test_normal_matrix_keeps_normals_perpendicular(seed):
    rng = np.random.default_rng(seed)
    M = T.compose(T.translate(*rng.normal(size=3)), T.rotate(1.0, rng.normal(size=3)),
                  T.scale(*rng.uniform(0.2, 4, size=3)))
    n = rand_unit(rng)
    t = np.cross(n, rng.normal(size=3))  # a tangent, perpendicular to n
    t2 = M[:3, :3] @ t
    n2 = T.normal_matrix(M) @ n
    assert abs(np.dot(n2, t2)) < 1e-12 * np.linalg.norm(n2) * np.linalg.norm(t2) * 10
    # and the plain upper 3x3 would not (non-uniform scale)
    n_wrong = M[:3, :3] @ n
    assert abs(np.dot(n_wrong, t2)) > 1e-6
    ref = G(glm.inverseTranspose(glm.dmat3(*[glm.dvec3(*c) for c in M[:3, :3].T])))
    np.testing.assert_allclose(T.normal_matrix(M), ref, atol=1e-12)


def test_normal_matrix_shape_and_rotation():
    R = T.rotate(0.8, (1, 2, 3))
    assert T.normal_matrix(R).shape == (3, 3)
    np.testing.assert_allclose(T.normal_matrix(R), R[:3, :3], atol=1e-15)
    np.testing.assert_allclose(T.normal_matrix(T.scale(2, 4, 8)), np.diag([0.5, 0.25, 0.125]))


@pytest.mark.parametrize("seed", SEEDS)
def test_inverse_and_compose(seed):
    rng = np.random.default_rng(seed)
    A, B, C = (T.rotate(rng.uniform(-3, 3), rng.normal(size=3)), T.translate(*rng.normal(size=3)),
               T.scale(*rng.uniform(0.5, 2, size=3)))
    M = T.compose(A, B, C)
    np.testing.assert_allclose(M, A @ B @ C)
    np.testing.assert_allclose(T.inverse(M) @ M, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(T.inverse(M), T.compose(T.inverse(C), T.inverse(B), T.inverse(A)),
                               atol=1e-12)
    p = rng.normal(size=3)
    np.testing.assert_allclose(T.apply(M, p), T.apply(A, T.apply(B, T.apply(C, p))), atol=1e-12)
    np.testing.assert_allclose(T.inverse(T.translate2d(1, 2)), T.translate2d(-1, -2))


def test_compose_returns_new_array():
    A = T.scale(2)
    out = T.compose(A)
    out[0, 0] = 99
    assert A[0, 0] == 2


# ------------------------------------------------------------ MatrixStack

def test_stack_push_pop():
    s = T.MatrixStack()
    assert len(s) == 1
    np.testing.assert_array_equal(s.top, np.eye(4))
    s.translate(1, 0, 0)
    s.push()
    assert len(s) == 2
    np.testing.assert_array_equal(s.top, T.translate(1, 0, 0))  # push duplicates the top
    s.scale(2)
    np.testing.assert_allclose(s.top, T.translate(1, 0, 0) @ T.scale(2))
    popped = s.pop()
    np.testing.assert_allclose(popped, T.translate(1, 0, 0) @ T.scale(2))
    assert len(s) == 1
    np.testing.assert_array_equal(s.top, T.translate(1, 0, 0))


def test_stack_mult_order_is_post_multiply():
    s = T.MatrixStack()
    s.translate(5, 0, 0).rotate(PI / 2, (0, 0, 1))
    # the rotation (last multiplied) acts on objects first, then the translation
    np.testing.assert_allclose(T.apply(s.top, [1, 0, 0]), [5, 1, 0], atol=1e-15)
    A, B = T.rotate_x(0.3), T.translate(1, 2, 3)
    s2 = T.MatrixStack().load(A).mult(B)
    np.testing.assert_allclose(s2.top, A @ B)


def test_stack_top_is_copy_safe():
    s = T.MatrixStack()
    top = s.top
    top[0, 3] = 42
    np.testing.assert_array_equal(s.top, np.eye(4))
    M = T.scale(3)
    s.load(M)
    M[0, 0] = -1
    assert s.top[0, 0] == 3


def test_stack_pop_last_raises():
    s = T.MatrixStack()
    with pytest.raises(LuxelError, match="pop") as e:
        s.pop()
    assert "\n" not in str(e.value)
    assert len(s) == 1


def test_stack_pushed_context_manager():
    s = T.MatrixStack().translate(1, 2, 3)
    before = s.top
    with s.pushed() as st:
        assert st is s and len(s) == 2
        s.rotate(1.0, (0, 1, 0))
        assert not np.allclose(s.top, before)
    assert len(s) == 1
    np.testing.assert_array_equal(s.top, before)


def test_stack_pushed_pops_on_exception():
    s = T.MatrixStack()
    with pytest.raises(RuntimeError):
        with s.pushed():
            s.scale(5)
            s.push()  # left unbalanced inside the block
            raise RuntimeError("boom")
    assert len(s) == 1
    np.testing.assert_array_equal(s.top, np.eye(4))


def test_stack_nested_pushed():
    s = T.MatrixStack()
    with s.pushed():
        s.translate(1, 0, 0)
        with s.pushed():
            s.translate(0, 1, 0)
            assert len(s) == 3
            np.testing.assert_allclose(s.top, T.translate(1, 1, 0))
        np.testing.assert_allclose(s.top, T.translate(1, 0, 0))
    np.testing.assert_allclose(s.top, np.eye(4))


# ------------------------------------------------------------ bad input

NAN, INF = float("nan"), float("inf")

BAD = [
    (lambda: T.translate2d(NAN, 0), "tx"),
    (lambda: T.scale2d(1, INF), "sy"),
    (lambda: T.scale2d(1, about=(0, NAN)), "about"),
    (lambda: T.scale2d(1, about=(0, 0, 0)), "about"),
    (lambda: T.rotate2d(INF), "angle"),
    (lambda: T.rotate2d("x"), "angle"),
    (lambda: T.translate(0, 0, NAN), "tz"),
    (lambda: T.scale(1, 2), "sz"),
    (lambda: T.scale(1, NAN, 1), "sy"),
    (lambda: T.scale(2, about=(1, 2)), "about"),
    (lambda: T.rotate_x(NAN), "angle"),
    (lambda: T.rotate_y(INF), "angle"),
    (lambda: T.rotate_z(np.array([1.0, 2.0])), "angle"),
    (lambda: T.rotate(1.0, (0, 0, 0)), "axis must be non-zero"),
    (lambda: T.rotate(1.0, (0, NAN, 1)), "axis"),
    (lambda: T.rotate(1.0, (0, 1)), "axis"),
    (lambda: T.rotate(1.0, (0, 0, 1), about=(INF, 0, 0)), "about"),
    (lambda: T.look_at((1, 2, 3), (1, 2, 3), (0, 1, 0)), "eye and target must differ"),
    (lambda: T.look_at((0, 0, 0), (0, 5, 0), (0, 1, 0)), "up .* parallel"),
    (lambda: T.look_at((0, 0, 0), (0, 5, 0), (0, -2, 0)), "up .* parallel"),
    (lambda: T.look_at((0, 0, 0), (0, 0, -1), (0, 0, 0)), "up must be non-zero"),
    (lambda: T.look_at((0, NAN, 0), (0, 0, -1), (0, 1, 0)), "eye"),
    (lambda: T.perspective(1.0, 1.0, 0.0, 10.0), "near must be > 0"),
    (lambda: T.perspective(1.0, 1.0, -1.0, 10.0), "near must be > 0"),
    (lambda: T.perspective(1.0, 1.0, 1.0, 1.0), "far must be > near"),
    (lambda: T.perspective(1.0, 1.0, 2.0, 1.0), "far must be > near"),
    (lambda: T.perspective(1.0, 1.0, 1.0, INF), "far must be finite"),
    (lambda: T.perspective(0.0, 1.0, 1.0, 10.0), r"fovy must be in \(0, pi\)"),
    (lambda: T.perspective(PI, 1.0, 1.0, 10.0), r"fovy must be in \(0, pi\)"),
    (lambda: T.perspective(60.0, 1.0, 1.0, 10.0), r"fovy must be in \(0, pi\)"),  # degrees
    (lambda: T.perspective(1.0, 0.0, 1.0, 10.0), "aspect must be > 0"),
    (lambda: T.perspective(1.0, -1.5, 1.0, 10.0), "aspect must be > 0"),
    (lambda: T.orthographic(1, 1, 0, 1, 0, 1), "left and right must differ"),
    (lambda: T.orthographic(0, 1, 2, 2, 0, 1), "bottom and top must differ"),
    (lambda: T.orthographic(0, 1, 0, 1, 3, 3), "near and far must differ"),
    (lambda: T.orthographic(0, 1, 0, NAN, 0, 1), "top"),
    (lambda: T.viewport(0, 480), "width must be > 0"),
    (lambda: T.viewport(640, -1), "height must be > 0"),
    (lambda: T.apply(T.scale(2), np.zeros((5, 2))),
     r"apply: points must have shape \(\.\.\., 3\) for a 4x4 matrix, got \(5, 2\)"),
    (lambda: T.apply(T.scale2d(2), np.zeros((5, 4))),
     r"points must have shape \(\.\.\., 2\) for a 3x3 matrix, got \(5, 4\)"),
    (lambda: T.apply(T.scale(2), 1.0), "points must have shape"),
    (lambda: T.apply(np.eye(2), [1, 2]), "M must be 3x3 or 4x4"),
    (lambda: T.apply(np.ones((4, 3)), [1, 2, 3]), "M must be"),
    (lambda: T.apply(T.scale(2), [[0, 0, 0], [0, NAN, 0]]), r"points must be finite.*\(1, 1\)"),
    (lambda: T.apply(T.perspective(1, 1, 1, 10), [0, 0, 0]), "w = 0"),
    (lambda: T.normal_matrix(T.scale(1, 0, 1)), "singular"),
    (lambda: T.normal_matrix(np.full((4, 4), NAN)), "finite"),
    (lambda: T.normal_matrix(np.eye(5)), "M must be"),
    (lambda: T.inverse(np.zeros((4, 4))), "singular"),
    (lambda: T.inverse([[1, 2, 3], [2, 4, 6], [0, 0, 1]]), "singular"),
    (lambda: T.compose(), "at least one"),
    (lambda: T.compose(np.eye(4), np.eye(3)), r"Ms\[1\]"),
    (lambda: T.MatrixStack().load(np.eye(3)), "M must be 4x4"),
    (lambda: T.MatrixStack().mult(np.full((4, 4), INF)), "finite"),
    (lambda: T.MatrixStack().rotate(1.0, (0, 0, 0)), "axis"),
]


@pytest.mark.parametrize("call, match", BAD)
def test_bad_input_raises_one_line_luxel_error(call, match):
    with pytest.raises(LuxelError, match=match) as e:
        call()
    msg = str(e.value)
    assert "\n" not in msg and msg.strip() == msg and msg


def test_luxel_error_is_value_error():
    with pytest.raises(ValueError):
        T.rotate(1.0, (0, 0, 0))


def test_degenerate_but_valid_inputs_accepted():
    # zero and negative scale factors are valid (projection, mirror); only inversion fails
    assert T.scale(0)[0, 0] == 0
    np.testing.assert_allclose(T.apply(T.scale(-1, 1, 1), [1, 2, 3]), [-1, 2, 3])
    # orthographic near/far may be negative or reversed, as in glOrtho
    T.orthographic(-1, 1, -1, 1, -1, 1)
    # numpy scalars are fine
    T.rotate(np.float32(0.5), np.array([0, 0, 1], dtype=np.int64))
