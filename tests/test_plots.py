"""Tests for luxel.plots: the step parser (against luxel.transforms) and the figures."""

import math

import numpy as np
import pytest

import luxel as lx
from luxel import transforms as T

pytest.importorskip("matplotlib")
from luxel import plots  # noqa: E402


def test_parse_steps_builds_the_transforms_own_matrices():
    a, b = plots.parse_steps("rotate2d(30deg, about=(1, 1)) @ scale2d(2, 1)")
    np.testing.assert_allclose(a.matrix, T.rotate2d(math.radians(30), about=(1, 1)))
    np.testing.assert_allclose(b.matrix, T.scale2d(2, 1))
    assert a.label == "rotate2d(30deg, about=(1, 1))" and a.dims == 2
    (c,) = plots.parse_steps("rotate(pi/6, (0, 1, 1), about=[1, 2, 3])", dims=3)
    np.testing.assert_allclose(c.matrix, T.rotate(math.pi / 6, (0, 1, 1), about=(1, 2, 3)))
    (d,) = plots.parse_steps("rotate_y(-90°)")
    np.testing.assert_allclose(d.matrix, T.rotate_y(-math.pi / 2), atol=1e-15)
    (e,) = plots.parse_steps("translate(1.5e0, -2, .5)")
    np.testing.assert_allclose(e.matrix, T.translate(1.5, -2, 0.5))
    with pytest.raises(lx.LuxelError, match="unknown step 'rotate_x'"):
        plots.parse_steps("rotate_x(1)", dims=2)


def test_transform2d_draws_each_step_in_the_order_it_acts():
    fig = plots.transform2d(None, "rotate2d(30deg, about=(1, 1))", "scale2d(2, 1)")
    titles = [ax.get_title().replace("\n", " ") for ax in fig.axes]
    assert titles[0].startswith("step 1: scale2d(2, 1)")  # B of A @ B acts first
    assert titles[1].startswith("step 2: rotate2d(30deg")
    assert titles[2].startswith("all at once")
    # The last panel's polygon is the product applied at once: the steps' result.
    M = T.rotate2d(math.radians(30), about=(1, 1)) @ T.scale2d(2, 1)
    after = fig.axes[2].patches[1].get_xy()[:-1]
    np.testing.assert_allclose(after, T.apply(M, plots.F_SHAPE), atol=1e-12)
    assert "0.866" in fig.axes[1].get_xlabel()  # its matrix, cos 30°
    with pytest.raises(lx.LuxelError, match="must be a finite 3x3"):
        plots.transform2d(None, T.translate(1, 2, 3))


def test_transform3d_and_the_rotation_table():
    fig = plots.transform3d(None, "rotate_x(90deg)", T.translate(1, 0, 0))
    titles = [ax.get_title() for ax in fig.axes]
    assert "positive turn: y → z" in titles[1]
    fig = plots.transform3d(lx.primitives.cube(), "rotate_y(90deg)")
    assert "positive turn: z → x" in fig.axes[0].get_title()


def test_camera_frustum():
    fig = plots.camera_frustum(lx.Camera(eye=(0, 1, 5), fovy=math.radians(60), near=1, far=9))
    assert "fovy = 60°" in fig.axes[0].get_title()
    fig = plots.camera_frustum(lx.OrthographicCamera(height=3))
    assert "orthographic" in fig.axes[0].get_title()
    with pytest.raises(lx.LuxelError, match="camera_frustum: camera must be"):
        plots.camera_frustum("camera")
