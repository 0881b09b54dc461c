"""Ranging (section 8.5): how far away is it? From a known size, or from two views.

From size: an edge of true length L, parallel to the image plane at depth Z
(along the optical axis), images to l = f L / Z pixels, and a face of true area
A to a = f^2 A / Z^2 pixels; so Z = f L / l = f sqrt(A / a). That holds for a
face parallel to the image plane, such as a block's top seen by the overhead
camera. The face's centre then lies on the ray through its centroid pixel, at
that depth. Pixelisation limits it: the book's blocks are a few pixels across
in a 160 x 120 image, so a pixel more or less of area moves Z by percents.

From two views: the rays through the two pixels where each camera sees the same
point are intersected; they miss each other a little with noisy pixels, so the
answer is the midpoint of their closest approach, with the gap as a check.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from rhino_gym.vision.perspective import PinholeCamera


def range_from_size(apparent: np.ndarray, true: np.ndarray, focal_px: float,
                    kind: str = "area") -> np.ndarray:
    """Depth Z (along the optical axis) of a face parallel to the image plane, from its size.

    kind "length": apparent edge length in pixels vs its true length (cm);
    kind "area": apparent area in pixels vs its true area (cm^2).
    """
    apparent = np.asarray(apparent, dtype=np.float64)
    true = np.asarray(true, dtype=np.float64)
    if np.any(apparent <= 0):
        raise ValueError("apparent sizes must be positive")
    if kind == "length":
        return focal_px * true / apparent
    if kind == "area":
        return focal_px * np.sqrt(true / apparent)
    raise ValueError(f"kind must be 'length' or 'area', got {kind!r}")


def locate_from_size(camera: PinholeCamera, uv: np.ndarray, apparent: np.ndarray,
                     true: np.ndarray, kind: str = "area") -> np.ndarray:
    """World point (..., 3) of a face's centre seen at pixel uv with the given apparent size.

    The focal length used is sqrt(fx fy) (fx for square pixels).
    """
    depth = range_from_size(apparent, true, float(np.sqrt(camera.fx * camera.fy)), kind)
    return camera.point_at_depth(uv, depth)


def height_from_size(camera: PinholeCamera, uv: np.ndarray, apparent: np.ndarray,
                     true: np.ndarray, kind: str = "area") -> np.ndarray:
    """Height z (cm) of a block's top face seen at centroid uv, from its apparent vs true size."""
    return locate_from_size(camera, uv, apparent, true, kind)[..., 2]


def stereo_depth(disparity: np.ndarray, focal_px: float, baseline: float) -> np.ndarray:
    """Depth Z = f b / d for a parallel stereo pair (same camera moved by b along its u axis).

    disparity d = u_left - u_right in pixels, baseline b in cm.
    """
    disparity = np.asarray(disparity, dtype=np.float64)
    with np.errstate(divide="ignore"):
        return np.where(disparity > 0, focal_px * baseline / disparity, np.inf)


class Triangulation(NamedTuple):
    points: np.ndarray  # (..., 3) world, the midpoint of the rays' closest approach
    gap: np.ndarray  # (...,) cm, how far apart the two rays pass there


def triangulate(camera_a: PinholeCamera, uv_a: np.ndarray, camera_b: PinholeCamera,
                uv_b: np.ndarray) -> Triangulation:
    """The world point seen at uv_a by camera_a and at uv_b by camera_b (both (..., 2)).

    Rays a + s d and b + t e: the s, t that minimise their distance solve a 2 x 2
    system; rays that are parallel (no depth from this pair) give NaN.
    """
    origin_a, d = camera_a.pixel_to_ray(uv_a)
    origin_b, e = camera_b.pixel_to_ray(uv_b)
    w = origin_a - origin_b
    de = np.sum(d * e, axis=-1)
    dw = np.sum(d * w, axis=-1)
    ew = np.sum(e * w, axis=-1)
    det = 1.0 - de ** 2  # unit directions: |d|^2 = |e|^2 = 1
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(det > 1e-12, (de * ew - dw) / det, np.nan)
        t = np.where(det > 1e-12, (ew - de * dw) / det, np.nan)
    on_a = origin_a + s[..., None] * d
    on_b = origin_b + t[..., None] * e
    return Triangulation((on_a + on_b) / 2.0, np.linalg.norm(on_a - on_b, axis=-1))
