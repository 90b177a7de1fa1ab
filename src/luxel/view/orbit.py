"""The viewer's camera: ``OrbitCamera`` orbits, pans and zooms around a target as the
page's drags and wheel ask, and a camera travels to the page and back as plain JSON
numbers (``describe_camera`` / ``camera_from``)."""

import math

import numpy as np

import luxel as lx

ORBIT_RADIANS_PER_PIXEL = 0.01   # a 314-pixel drag turns the camera half way round
ZOOM_PER_WHEEL = 0.0015          # a wheel notch (delta 100) brings the camera 14 % closer
PITCH_LIMIT = math.radians(1.0)  # the eye stays this far from the poles of the up axis


def _unit(v):
    return v / np.linalg.norm(v)


def _rotate(v, axis, angle):
    """v rotated by ``angle`` about the unit ``axis`` (Rodrigues)."""
    c, s = math.cos(angle), math.sin(angle)
    return v * c + np.cross(axis, v) * s + axis * np.dot(axis, v) * (1 - c)


class OrbitCamera:
    """A camera that orbits, pans and zooms around a target, starting from ``camera``.

    Orbit turns the eye about the target: left-right about the camera's up axis, up-down
    about its right axis (never over the poles). Pan moves eye and target together in the
    view plane, a pixel of drag per pixel of the picture at the target's distance. Zoom
    moves the eye along the view direction (an orthographic camera shrinks its height).
    ``reframe`` keeps the direction and fits the scene's bounding sphere (centre, radius)
    into the picture. near and far follow the distance, so nothing in the bounds is clipped.
    """

    def __init__(self, camera, centre, radius):
        self.orthographic = camera.orthographic
        self.up = _unit(np.asarray(camera.up, dtype=float))
        self.eye = np.asarray(camera.eye, dtype=float).copy()
        self.target = np.asarray(camera.target, dtype=float).copy()
        self.fovy = None if self.orthographic else camera.fovy
        self.height = camera.height if self.orthographic else None
        self.near0, self.far0 = camera.near, camera.far
        self.distance0 = float(np.linalg.norm(self.eye - self.target))
        self.centre, self.radius = np.asarray(centre, dtype=float), float(radius)

    @property
    def distance(self):
        return float(np.linalg.norm(self.eye - self.target))

    def _basis(self):
        back = _unit(self.eye - self.target)
        right = np.cross(self.up, back)
        if np.linalg.norm(right) < 1e-12:  # looking along up: any right will do
            right = np.cross(self.up, [1.0, 0, 0] if abs(self.up[0]) < 0.9 else [0, 1.0, 0])
        right = _unit(right)
        return right, np.cross(back, right), back

    def orbit(self, dx, dy):
        offset = self.eye - self.target
        offset = _rotate(offset, self.up, -dx * ORBIT_RADIANS_PER_PIXEL)
        right = _unit(np.cross(self.up, offset)) if np.linalg.norm(np.cross(self.up, offset)) > 0 \
            else self._basis()[0]
        polar = math.acos(np.clip(np.dot(_unit(offset), self.up), -1.0, 1.0))
        turn = np.clip(-dy * ORBIT_RADIANS_PER_PIXEL, PITCH_LIMIT - polar,
                       math.pi - PITCH_LIMIT - polar)
        self.eye = self.target + _rotate(offset, right, turn)

    def pan(self, dx, dy, image_height):
        right, up, _ = self._basis()
        if self.orthographic:
            per_pixel = self.height / image_height
        else:
            per_pixel = 2 * self.distance * math.tan(self.fovy / 2) / image_height
        shift = (-dx * right + dy * up) * per_pixel
        self.eye, self.target = self.eye + shift, self.target + shift

    def zoom(self, delta):
        factor = math.exp(delta * ZOOM_PER_WHEEL)
        if self.orthographic:
            self.height = float(np.clip(self.height * factor, 1e-3 * self.radius,
                                        1e3 * self.radius))
            return
        distance = float(np.clip(self.distance * factor, 1e-3 * self.radius, 1e3 * self.radius))
        self.eye = self.target + _unit(self.eye - self.target) * distance

    def reframe(self):
        back = self._basis()[2]
        self.target = self.centre.copy()
        if self.orthographic:
            self.height = 2.2 * self.radius
            distance = max(self.distance, 2 * self.radius)
        else:
            distance = 1.1 * self.radius / math.sin(self.fovy / 2)
        self.eye = self.target + back * distance

    def set(self, eye, target, up):
        lx.Camera(eye=eye, target=target, up=up)  # LuxelError for eye == target, up along view
        self.eye, self.target = np.asarray(eye, float), np.asarray(target, float)
        self.up = _unit(np.asarray(up, float))

    def camera(self):
        """The lx.Camera (or OrthographicCamera) of the current view."""
        scale = self.distance / self.distance0 if self.distance0 > 0 else 1.0
        far = max(self.far0 * max(scale, 1.0), self.distance + 1.01 * self.radius)
        near = min(self.near0 * scale, far * 0.5)
        if self.orthographic:
            return lx.OrthographicCamera(eye=self.eye, target=self.target, up=self.up,
                                         height=self.height, near=near, far=far)
        return lx.Camera(eye=self.eye, target=self.target, up=self.up, fovy=self.fovy,
                         near=near, far=far)


def describe_camera(camera):
    """A camera as plain JSON numbers; ``camera_from`` gives the same camera back."""
    out = {"orthographic": bool(camera.orthographic), "eye": [float(x) for x in camera.eye],
           "target": [float(x) for x in camera.target], "up": [float(x) for x in camera.up],
           "near": float(camera.near), "far": float(camera.far)}
    if camera.orthographic:
        out["height"] = float(camera.height)
    else:
        out["fovy"] = float(camera.fovy)
    return out


def camera_from(described):
    """The lx camera that ``describe_camera`` described."""
    common = {k: described[k] for k in ("eye", "target", "up", "near", "far")}
    if described["orthographic"]:
        return lx.OrthographicCamera(height=described["height"], **common)
    return lx.Camera(fovy=described["fovy"], **common)
