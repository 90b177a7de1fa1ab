"""Cameras: a view (look-at) and a projection, in OpenGL's conventions (SPEC §1, §2)."""

import math

import numpy as np

from .. import _check
from .. import transforms as T
from ..errors import LuxelError
from .fields import Field, table

#: Where Camera.pack puts what the shading kernels need for V: eye (3), forward (3), and
#: 1.0 for an orthographic camera (whose V is -forward everywhere), else 0.0.
PACKED_EYE, PACKED_FORWARD, PACKED_ORTHOGRAPHIC, PACKED_SIZE = 0, 3, 6, 7


class Camera:
    """A perspective camera: gluLookAt(eye, target, up) and gluPerspective(fovy, aspect, near, far).

    ``fovy`` is the full vertical field of view in radians; the aspect ratio comes
    from the image at render time.
    """

    orthographic = False

    def __init__(self, eye=(0.0, 0.0, 5.0), target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0),
                 fovy=math.radians(45.0), near=0.1, far=100.0):
        name = type(self).__name__
        self.eye = _check.vector(name, "eye", eye)
        self.target = _check.vector(name, "target", target)
        self.up = _check.vector(name, "up", up)
        self.near = _check.number(name, "near", near, **Camera.FIELDS["near"].check())
        self.far = _check.number(name, "far", far)
        if self.far <= self.near:
            raise LuxelError(f"{name}: far ({far!r}) must be greater than near ({near!r})")
        if not self.orthographic:
            self.fovy = _check.number(name, "fovy", fovy, **Camera.FIELDS["fovy_degrees"].check(),
                                      unit=" radians (math.radians(45) for 45 degrees; scene "
                                           "files take fovy_degrees)")
        self.view_matrix()  # validates eye/target/up once, with look_at's message

    FIELDS = table(
        __init__,
        Field("eye", "vector", "where the camera is", required=True),
        Field("target", "vector", "the point it looks at", required=True),
        Field("up", "vector", "the direction that is up in the picture"),
        Field("fovy_degrees", "number", "the full vertical field of view",
              {"gt": 0, "lt": 180}, unit="degrees"),
        Field("near", "number", "the near clipping plane's distance", {"gt": 0}),
        Field("far", "number", "the far clipping plane's distance (> near)"))

    def view_matrix(self):
        """World → eye space, 4x4 (the camera looks down its −z)."""
        return T.look_at(self.eye, self.target, self.up)

    def projection_matrix(self, aspect):
        """Eye → clip space, 4x4, for an image of width/height ``aspect``."""
        return T.perspective(self.fovy, aspect, self.near, self.far)

    @property
    def forward(self):
        """Unit viewing direction in world space."""
        d = self.target - self.eye
        return d / np.linalg.norm(d)

    def pack(self):
        """float64 (PACKED_SIZE,): what the shading kernels need for V, at the PACKED_* offsets."""
        return np.concatenate([self.eye, self.forward, [1.0 if self.orthographic else 0.0]])

    def __repr__(self):
        return (f"Camera(eye={tuple(self.eye)}, target={tuple(self.target)}, up={tuple(self.up)}, "
                f"fovy={self.fovy:g}, near={self.near:g}, far={self.far:g})")


class OrthographicCamera(Camera):
    """A parallel projection: glOrtho over a view volume ``height`` units tall.

    The width is ``height`` times the image's aspect ratio; the viewer direction V
    is the same at every point (−forward).
    """

    orthographic = True

    def __init__(self, eye=(0.0, 0.0, 5.0), target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0),
                 height=2.0, near=0.1, far=100.0):
        self.height = _check.number("OrthographicCamera", "height", height,
                                    **OrthographicCamera.FIELDS["height"].check())
        super().__init__(eye, target, up, near=near, far=far)

    FIELDS = table(
        __init__,
        *(Camera.FIELDS[k] for k in ("eye", "target", "up")),
        Field("height", "number", "the view volume's height (its width: height × the "
              "picture's aspect ratio)", {"gt": 0}),
        *(Camera.FIELDS[k] for k in ("near", "far")))

    def projection_matrix(self, aspect):
        half_h = self.height / 2.0
        half_w = half_h * aspect
        return T.orthographic(-half_w, half_w, -half_h, half_h, self.near, self.far)

    def __repr__(self):
        return (f"OrthographicCamera(eye={tuple(self.eye)}, target={tuple(self.target)}, "
                f"up={tuple(self.up)}, height={self.height:g}, near={self.near:g}, far={self.far:g})")
