"""Perspective transformations (section 8.4): the pinhole camera, world <-> pixel.

Frames and units:
  * world: the workcell's frame, cm (z up, the table top at z = 0);
  * camera: origin at the centre of projection, x_c along +u (image right), y_c
    along +v (image down), z_c along the optical axis into the scene (so a
    point in front of the camera has z_c > 0). p_cam = R (p_world - position),
    R = `rotation` (world -> camera, rows are the camera axes in world coordinates);
  * pixels: (u, v) = (column, row) with the centre of the top-left pixel at
    (0, 0), as in the moments; PyBullet's image row 0 is the top of the picture,
    so its row index is v. A W x H image spans u in [-0.5, W - 0.5].

Projection: [u w, v w, w] = K p_cam with K = [[fx, skew, cu], [0, fy, cv], [0, 0, 1]]
(focal lengths and principal point in pixels). `look_at` builds the camera that
PyBullet's computeViewMatrix(eye, target, up) and computeProjectionMatrixFOV(fov,
W / H, near, far) describe: square pixels, fy = (H / 2) / tan(fov / 2). Their
OpenGL arithmetic puts the principal point at the image centre ((W - 1) / 2,
(H - 1) / 2); PyBullet's TinyRenderer, which draws the sim's images, draws
everything half a pixel right and half a pixel up from that, so by default the
principal point is where TinyRenderer has it, (W / 2, H / 2 - 1).

This is the project's one camera model: the vision code, the sim's renderers (in
rhino_gym.sim.camera: TinyRenderer through the OpenGL matrices built from it, and the fast
numpy renderer) and the tests all project with it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


def _unit(vector: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(vector)
    if norm == 0 or not np.isfinite(norm):
        raise ValueError(f"cannot normalise {vector}")
    return vector / norm


def look_at_rotation(position: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    """World -> camera rotation of a camera at `position` looking at `target`, `up` up the image.

    Rows: x_c = forward x up (image right), y_c = forward x x_c (image down), z_c =
    forward; the same axes as gluLookAt / PyBullet's computeViewMatrix, with y and
    z turned to point down and forward.
    """
    forward = _unit(np.asarray(target, float) - np.asarray(position, float))
    right = np.cross(forward, np.asarray(up, float))
    if np.linalg.norm(right) < 1e-12:
        raise ValueError("the up vector is parallel to the line of sight")
    right = _unit(right)
    return np.stack([right, np.cross(forward, right), forward])


@dataclass(frozen=True, eq=False)
class PinholeCamera:
    """A pinhole camera: where it is, which way it looks, and its intrinsics in pixels."""

    position: np.ndarray  # (3,) cm, world: the centre of projection
    rotation: np.ndarray  # (3, 3) world -> camera
    fx: float  # focal length in pixels along u
    fy: float  # focal length in pixels along v
    cu: float  # principal point, pixels
    cv: float
    width: int | None = None  # image size in pixels, when known
    height: int | None = None
    skew: float = 0.0

    def __post_init__(self) -> None:
        position = np.asarray(self.position, dtype=np.float64).reshape(3)
        rotation = np.asarray(self.rotation, dtype=np.float64).reshape(3, 3)
        if not np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-6) or np.linalg.det(rotation) < 0:
            raise ValueError("rotation must be a proper rotation matrix (orthonormal, det +1)")
        if not (self.fx > 0 and self.fy > 0):
            raise ValueError(f"focal lengths must be positive, got fx={self.fx}, fy={self.fy}")
        object.__setattr__(self, "position", position)
        object.__setattr__(self, "rotation", rotation)

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def look_at(cls, position: Any, target: Any, up: Any, fov_deg: float, width: int, height: int,
                principal: str | tuple[float, float] = "tinyrenderer",
                focal_px: tuple[float, float] | None = None) -> "PinholeCamera":
        """The camera of PyBullet's computeViewMatrix + computeProjectionMatrixFOV(fov_deg, W/H).

        fov_deg is the vertical field of view across the image's full height (pixel
        edges), so fx = fy = (H / 2) / tan(fov / 2) unless `focal_px` gives them.
        `principal`: "tinyrenderer" (default) puts the principal point at (W/2, H/2 - 1),
        where PyBullet's TinyRenderer (the sim's headless renderer) draws it: half a
        pixel right of and above the OpenGL ideal; "opengl" gives that ideal,
        ((W - 1) / 2, (H - 1) / 2), the image centre, as a hardware OpenGL window
        draws it; or give (cu, cv).
        """
        if not 0 < fov_deg < 180:
            raise ValueError(f"field of view must be in (0, 180) degrees, got {fov_deg}")
        if focal_px is None:
            focal = (height / 2.0) / np.tan(np.radians(fov_deg) / 2.0)
            focal_px = (focal, focal)
        if principal == "tinyrenderer":
            cu, cv = width / 2.0, height / 2.0 - 1.0
        elif principal == "opengl":
            cu, cv = (width - 1) / 2.0, (height - 1) / 2.0
        elif isinstance(principal, str):
            raise ValueError(f"principal must be 'tinyrenderer', 'opengl' or (cu, cv), got {principal!r}")
        else:
            cu, cv = (float(c) for c in principal)
        return cls(np.asarray(position, float), look_at_rotation(position, target, up),
                   float(focal_px[0]), float(focal_px[1]), cu, cv, int(width), int(height))

    @classmethod
    def from_focal_length(cls, position: Any, rotation: Any, focal_mm: float, pixel_mm: float,
                          width: int, height: int,
                          principal: tuple[float, float] | None = None) -> "PinholeCamera":
        """A camera given as a lens and a sensor: focal length and (square) pixel pitch in mm."""
        focal = focal_mm / pixel_mm
        cu, cv = principal if principal is not None else ((width - 1) / 2.0, (height - 1) / 2.0)
        return cls(np.asarray(position, float), np.asarray(rotation, float), focal, focal, cu, cv,
                   int(width), int(height))

    @classmethod
    def from_spec(cls, spec: Any, principal: str | tuple[float, float] = "tinyrenderer") -> "PinholeCamera":
        """From the workcell file's [camera] (rhino_gym.workcells.Camera, or anything like it).

        Uses position, target, up, fov (vertical, degrees), width and height, and the
        focal length in pixels `focal_pixels` when the spec has it (a lens and a
        sensor pitch rather than a field of view).
        """
        focal = getattr(spec, "focal_pixels", None)
        return cls.look_at(spec.position, spec.target, spec.up, spec.fov, spec.width, spec.height,
                           principal, tuple(focal) if focal is not None else None)

    # -- matrices -----------------------------------------------------------------------------
    @property
    def intrinsics(self) -> np.ndarray:
        """K, 3 x 3: camera coordinates -> homogeneous pixels."""
        return np.array([[self.fx, self.skew, self.cu], [0.0, self.fy, self.cv], [0.0, 0.0, 1.0]])

    @property
    def projection_matrix(self) -> np.ndarray:
        """P = K [R | -R c], 3 x 4: homogeneous world points -> homogeneous pixels."""
        return self.intrinsics @ np.hstack([self.rotation, -(self.rotation @ self.position)[:, None]])

    @property
    def optical_axis(self) -> np.ndarray:
        """Unit vector of the line of sight (z_c) in world coordinates."""
        return self.rotation[2].copy()

    # -- world -> pixels ----------------------------------------------------------------------
    def to_camera(self, points: np.ndarray) -> np.ndarray:
        """World points (..., 3) in camera coordinates (..., 3)."""
        points = np.asarray(points, dtype=np.float64)
        return (points - self.position) @ self.rotation.T

    def depth(self, points: np.ndarray) -> np.ndarray:
        """Distance of world points (..., 3) in front of the camera along its axis (z_c), cm."""
        return (np.asarray(points, dtype=np.float64) - self.position) @ self.rotation[2]

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixels (..., 2) = (u, v) of world points (..., 3); NaN for points not in front (z_c <= 0)."""
        cam = self.to_camera(points)
        z = cam[..., 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            x, y = cam[..., 0] / z, cam[..., 1] / z
        uv = np.stack([self.fx * x + self.skew * y + self.cu, self.fy * y + self.cv], axis=-1)
        uv[z <= 0] = np.nan
        return uv

    def in_image(self, uv: np.ndarray) -> np.ndarray:
        """Whether pixels (..., 2) fall on the sensor (needs width and height)."""
        if self.width is None or self.height is None:
            raise ValueError("this camera's image size is not known")
        uv = np.asarray(uv, dtype=np.float64)
        return ((uv[..., 0] >= -0.5) & (uv[..., 0] < self.width - 0.5)
                & (uv[..., 1] >= -0.5) & (uv[..., 1] < self.height - 0.5))

    # -- pixels -> world ----------------------------------------------------------------------
    def pixel_to_camera_direction(self, uv: np.ndarray) -> np.ndarray:
        """K^-1 [u, v, 1]: the ray's direction in camera coordinates, scaled to z_c = 1."""
        uv = np.asarray(uv, dtype=np.float64)
        y = (uv[..., 1] - self.cv) / self.fy
        x = (uv[..., 0] - self.cu - self.skew * y) / self.fx
        return np.stack([x, y, np.ones_like(x)], axis=-1)

    def pixel_to_ray(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The line of sight through pixels (..., 2): origin (3,) and unit directions (..., 3), world."""
        direction = self.pixel_to_camera_direction(uv) @ self.rotation
        return self.position.copy(), direction / np.linalg.norm(direction, axis=-1, keepdims=True)

    def pixel_to_point(self, uv: np.ndarray, z: float | np.ndarray = 0.0) -> np.ndarray:
        """World points (..., 3) where the rays through pixels (..., 2) meet the plane at height z.

        NaN where the ray is parallel to the plane or meets it behind the camera.
        """
        direction = self.pixel_to_camera_direction(uv) @ self.rotation
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (np.asarray(z, dtype=np.float64) - self.position[2]) / direction[..., 2]
        t = np.where(np.isfinite(t) & (t > 0), t, np.nan)
        return self.position + t[..., None] * direction

    def pixel_to_plane(self, uv: np.ndarray, z: float | np.ndarray = 0.0) -> np.ndarray:
        """World (x, y) (..., 2) seen at pixels (..., 2) on the plane at height z (the table: z = 0)."""
        return self.pixel_to_point(uv, z)[..., :2]

    def point_at_depth(self, uv: np.ndarray, depth: float | np.ndarray) -> np.ndarray:
        """World points (..., 3) on the rays through pixels (..., 2) at z_c = depth in front."""
        direction = self.pixel_to_camera_direction(uv) @ self.rotation
        return self.position + np.asarray(depth, dtype=np.float64)[..., None] * direction

    def plane_angle(self, uv: np.ndarray, angle: float | np.ndarray, z: float = 0.0,
                    step: float = 1.0) -> np.ndarray:
        """World angle (about +z, from +x towards +y) of an image direction seen at pixel uv.

        `angle` is an image angle from +u towards +v (a principal angle, say); both
        ends of a short segment through uv are carried to the plane at height z.
        The result is that of a line, so it is wrapped to (-pi/2, pi/2].
        """
        uv = np.asarray(uv, dtype=np.float64)
        angle = np.asarray(angle, dtype=np.float64)
        offset = step * np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        a = self.pixel_to_plane(uv - offset, z)
        b = self.pixel_to_plane(uv + offset, z)
        world = np.arctan2(b[..., 1] - a[..., 1], b[..., 0] - a[..., 0])
        return np.pi / 2 - np.mod(np.pi / 2 - world, np.pi)

    def plane_homography(self, z: float = 0.0) -> np.ndarray:
        """H, 3 x 3, mapping homogeneous pixels to homogeneous world (x, y) on the plane at height z."""
        p = self.projection_matrix
        to_pixels = np.stack([p[:, 0], p[:, 1], p[:, 2] * z + p[:, 3]], axis=1)
        return np.linalg.inv(to_pixels)

    def cm_per_pixel(self, z: float = 0.0) -> float:
        """Size on the plane at height z of one pixel at the image centre, cm (for tolerances)."""
        centre = np.array([self.cu, self.cv])
        a, b = self.pixel_to_plane(np.stack([centre, centre + [1.0, 0.0]]), z)
        return float(np.linalg.norm(b - a))
