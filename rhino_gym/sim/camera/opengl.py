"""The overhead camera's OpenGL matrices (chapter 8): the one camera model, as TinyRenderer takes it.

There is one camera model, `rhino_gym.vision.perspective.PinholeCamera`; the workcell's camera
is `PinholeCamera.from_spec(workcell.camera)` (pose from position, target and up as gluLookAt
builds it, fx and fy from the lens and the pixel pitch or from the field of view, the principal
point where PyBullet's TinyRenderer draws it, (W / 2, H / 2 - 1)). This module builds from it
the OpenGL view and projection matrices that PyBullet's getCameraImage takes, so that the
reference picture (rhino_gym.sim.camera.tinyrenderer) is drawn by the same numbers that
`project` uses.

numpy only (no PyBullet): the sim layer's by its job, pure by its imports.
"""
from __future__ import annotations

import numpy as np

from rhino_gym.vision.perspective import PinholeCamera

# The OpenGL eye frame looks down its -z with y up; the camera frame here looks down +z with y
# down the image: the same axes turned half a turn about x.
_TO_EYE = np.diag([1.0, -1.0, -1.0])


def gl_view_matrix(camera: PinholeCamera, scale: float = 1.0) -> list[float]:
    """The OpenGL view matrix, column-major, as PyBullet's computeViewMatrix returns it.

    `scale` converts the model's length unit to the renderer's (0.01 for cm to PyBullet's m).
    """
    view = np.eye(4)
    view[:3, :3] = _TO_EYE @ camera.rotation
    view[:3, 3] = -view[:3, :3] @ camera.position * scale
    return view.T.ravel().tolist()


def gl_projection_matrix(camera: PinholeCamera, near: float, far: float,
                         scale: float = 1.0) -> list[float]:
    """The OpenGL projection matrix, column-major, for the camera's intrinsics and clip planes.

    With normalised device coordinates (x, y) TinyRenderer's pixel is u = (x + 1) W / 2,
    v = (1 - y) H / 2 - 1, so this matrix puts every point on the pixel `camera.project` gives.
    With square pixels and TinyRenderer's principal point it equals computeProjectionMatrixFOV;
    it also carries unequal fx and fy, a skew and any principal point, which a field of view
    and an aspect ratio cannot.
    """
    if camera.width is None or camera.height is None:
        raise ValueError("the projection matrix needs the camera's image size")
    near, far = near * scale, far * scale
    w, h = camera.width, camera.height
    m = np.zeros((4, 4))
    m[0, 0] = 2 * camera.fx / w
    m[0, 1] = -2 * camera.skew / w
    m[0, 2] = 1 - 2 * camera.cu / w  # zero when cu = W / 2
    m[1, 1] = 2 * camera.fy / h
    m[1, 2] = 2 * (camera.cv + 1) / h - 1  # zero when cv = H / 2 - 1
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2 * far * near / (near - far)
    m[3, 2] = -1.0
    return m.T.ravel().tolist()


__all__ = ["gl_view_matrix", "gl_projection_matrix"]
