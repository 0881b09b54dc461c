"""Moments of regions (section 8.2): area, centroid, principal angle, for one region or all at once.

Coordinates, as in the book: pixel coordinates (u, v) with u the column index
(to the right) and v the row index (down), the origin at the centre of the
top-left pixel, each pixel a unit mass at its centre. So (u, v) = (x, y) =
(column, row); `centroid_rc` gives the same point as (row, column) for indexing
arrays. The moments of a region R are

    m_pq = sum over (u, v) in R of u^p v^q          (m00 is the area in pixels)
    mu_pq = sum over R of (u - uc)^p (v - vc)^q     (central, about the centroid)

computed about the centroid directly (two passes), not from m_pq by expansion,
so small regions far from the origin keep their digits.

Principal angle: phi = 0.5 atan2(2 mu11, mu20 - mu02), in (-pi/2, pi/2], the
angle of the axis of least second moment (the long axis) from the +u axis
towards the +v axis. With v pointing down the screen, a positive phi turns
clockwise as the image is viewed. A region whose second moments are the same in
every direction (a square, a disc) has no axis and gets phi = 0.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np


@dataclass(frozen=True)
class Moments:
    """Moments of one region (float fields) or of regions 1..count (array fields, index i = label i + 1)."""

    m00: float | np.ndarray
    m10: float | np.ndarray
    m01: float | np.ndarray
    m20: float | np.ndarray
    m11: float | np.ndarray
    m02: float | np.ndarray
    m30: float | np.ndarray
    m21: float | np.ndarray
    m12: float | np.ndarray
    m03: float | np.ndarray
    mu20: float | np.ndarray
    mu11: float | np.ndarray
    mu02: float | np.ndarray
    mu30: float | np.ndarray
    mu21: float | np.ndarray
    mu12: float | np.ndarray
    mu03: float | np.ndarray

    @property
    def area(self) -> float | np.ndarray:
        """m00: the number of pixels."""
        return self.m00

    @property
    def centroid_uv(self) -> np.ndarray:
        """(u, v) = (x, y) = (column, row) of the centroid, shape (2,) or (count, 2)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.stack([np.divide(self.m10, self.m00), np.divide(self.m01, self.m00)], axis=-1)

    @property
    def centroid_rc(self) -> np.ndarray:
        """(row, column) = (v, u) of the centroid, for indexing arrays (skimage's order)."""
        return self.centroid_uv[..., ::-1]

    @property
    def angle(self) -> float | np.ndarray:
        """Principal angle phi (radians) of the long axis from +u towards +v; see the module docstring."""
        return 0.5 * np.arctan2(2.0 * np.asarray(self.mu11), np.asarray(self.mu20) - np.asarray(self.mu02))

    @property
    def principal_variances(self) -> np.ndarray:
        """Second moments per pixel along the long and the short axis (the covariance eigenvalues)."""
        mean = (np.asarray(self.mu20) + self.mu02) / 2.0
        spread = np.hypot((np.asarray(self.mu20) - self.mu02) / 2.0, self.mu11)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.stack([(mean + spread) / self.m00, (mean - spread) / self.m00], axis=-1)

    @property
    def major_axis(self) -> float | np.ndarray:
        """Length of the long axis of the ellipse with the same second moments (4 sigma)."""
        return 4.0 * np.sqrt(np.maximum(self.principal_variances[..., 0], 0.0))

    @property
    def minor_axis(self) -> float | np.ndarray:
        """Length of the short axis of the ellipse with the same second moments (4 sigma)."""
        return 4.0 * np.sqrt(np.maximum(self.principal_variances[..., 1], 0.0))

    def region(self, label: int) -> "Moments":
        """The moments of region `label` (1..count) out of a `region_properties` table."""
        if np.ndim(self.m00) == 0:
            raise ValueError("these are the moments of one region already")
        return Moments(**{f.name: float(getattr(self, f.name)[label - 1]) for f in fields(self)})

    def __len__(self) -> int:
        return int(np.size(self.m00)) if np.ndim(self.m00) else 1


def _moments_of(u: np.ndarray, v: np.ndarray, label: np.ndarray, count: int) -> Moments:
    """Moments of pixels (u, v) with labels 1..count, one bincount per moment."""
    def total(weights: np.ndarray | None = None) -> np.ndarray:
        return np.bincount(label, weights, minlength=count + 1)[1:].astype(np.float64)

    m00 = total()
    m10, m01 = total(u), total(v)
    with np.errstate(divide="ignore", invalid="ignore"):
        uc, vc = m10 / m00, m01 / m00
    du = u - np.concatenate([[0.0], uc])[label]
    dv = v - np.concatenate([[0.0], vc])[label]
    du2, dv2 = du * du, dv * dv
    mu20, mu11, mu02 = total(du2), total(du * dv), total(dv2)
    mu30, mu21, mu12, mu03 = total(du2 * du), total(du2 * dv), total(du * dv2), total(dv2 * dv)
    uc, vc = np.nan_to_num(uc), np.nan_to_num(vc)
    # raw moments from central ones: sums of like-signed terms, no cancellation to speak of
    return Moments(
        m00=m00, m10=m10, m01=m01,
        m20=mu20 + uc * m10, m11=mu11 + uc * m01, m02=mu02 + vc * m01,
        m30=mu30 + 3 * uc * mu20 + uc ** 2 * m10,
        m21=mu21 + 2 * uc * mu11 + vc * mu20 + uc ** 2 * m01,
        m12=mu12 + 2 * vc * mu11 + uc * mu02 + vc ** 2 * m10,
        m03=mu03 + 3 * vc * mu02 + vc ** 2 * m01,
        mu20=mu20, mu11=mu11, mu02=mu02, mu30=mu30, mu21=mu21, mu12=mu12, mu03=mu03,
    )


def _pixels(labels: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    flat = labels.ravel()
    index = np.flatnonzero(flat)
    v, u = np.divmod(index, labels.shape[1])
    return u.astype(np.float64), v.astype(np.float64), flat[index]


def moments(image: np.ndarray, label: int | None = None) -> Moments:
    """Moments of one region: the nonzero pixels of `image`, or its pixels equal to `label`.

    Works on a binary image or a labeled image (from `label_regions`).
    """
    image = np.asarray(image)
    if image.ndim != 2:
        raise ValueError(f"expected a 2D image, got shape {image.shape}")
    mask = image != 0 if label is None else image == label
    if not mask.any():
        raise ValueError("the region has no pixels" if label is None else f"no pixel has label {label}")
    u, v, ones = _pixels(mask.view(np.uint8))
    return _moments_of(u, v, ones.astype(np.intp), 1).region(1)


def region_properties(labels: np.ndarray, count: int | None = None) -> Moments:
    """Moments of every region 1..count of a labeled image at once (array fields, entry i is label i + 1).

    One pass over the object pixels per moment (np.bincount), so the whole table
    costs about as much as a handful of image-sized sums. Labels with no pixel
    get area 0 and NaN centroids.
    """
    labels = np.asarray(labels)
    if labels.ndim != 2 or not np.issubdtype(labels.dtype, np.integer) and labels.dtype != bool:
        raise ValueError("expected a 2D integer label image")
    labels = labels.astype(np.intp, copy=False)
    if labels.size and labels.min() < 0:
        raise ValueError("labels must be >= 0 (0 is background)")
    top = int(labels.max()) if labels.size else 0
    count = top if count is None else int(count)
    if count < top:
        raise ValueError(f"count {count} is below the largest label {top}")
    u, v, lab = _pixels(labels)
    return _moments_of(u, v, lab, count)


def bounding_boxes(labels: np.ndarray, count: int | None = None) -> np.ndarray:
    """(row_min, col_min, row_stop, col_stop) of each region 1..count, stops exclusive (-1s if empty)."""
    labels = np.asarray(labels).astype(np.intp, copy=False)
    count = int(labels.max()) if count is None else int(count)
    flat = labels.ravel()
    index = np.flatnonzero(flat)
    rows, cols = np.divmod(index, labels.shape[1])
    lab = flat[index]
    big = np.iinfo(np.intp).max
    boxes = np.stack([np.full(count + 1, big), np.full(count + 1, big),
                      np.full(count + 1, -1), np.full(count + 1, -1)], axis=1)
    np.minimum.at(boxes[:, 0], lab, rows)
    np.minimum.at(boxes[:, 1], lab, cols)
    np.maximum.at(boxes[:, 2], lab, rows + 1)
    np.maximum.at(boxes[:, 3], lab, cols + 1)
    boxes = boxes[1:]
    boxes[boxes[:, 2] < 0] = -1
    return boxes
