"""Cartesian paths of the tool tip: a straight line and a circle, parameterised by arc length.

Chapter 6's RATE follows one at a constant speed; chapter 5's straight-line
motion plans along the same line. Lengths in cm; every query is batched over
arc lengths or points.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _unit(vector) -> np.ndarray:
    vector = np.asarray(vector, dtype=float)
    norm = np.linalg.norm(vector)
    if not np.isfinite(norm) or norm < 1e-12:
        raise ValueError(f"a direction must be a nonzero finite vector, got {vector}")
    return vector / norm


@dataclass(frozen=True)
class LinePath:
    """The segment from `start` to `end` (cm)."""

    start: tuple[float, float, float]
    end: tuple[float, float, float]
    kind = "line"

    @property
    def length(self) -> float:
        return float(np.linalg.norm(np.subtract(self.end, self.start)))

    def point(self, s) -> np.ndarray:
        """The point at arc length s (clipped to the path), shape (..., 3)."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)[..., None]
        return np.asarray(self.start) + s * _unit(np.subtract(self.end, self.start))

    def tangent(self, s) -> np.ndarray:
        """The unit direction of travel at arc length s, shape (..., 3)."""
        s = np.asarray(s, dtype=float)
        return np.broadcast_to(_unit(np.subtract(self.end, self.start)), s.shape + (3,)).copy()

    def closest(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(arc length of the nearest path point, distance to it) of each point (..., 3)."""
        direction = _unit(np.subtract(self.end, self.start))
        offset = np.asarray(points, dtype=float) - np.asarray(self.start)
        s = np.clip(offset @ direction, 0.0, self.length)
        return s, np.linalg.norm(offset - s[..., None] * direction, axis=-1)

    def describe(self) -> str:
        """One line a program in any language can parse: `line x0 y0 z0 x1 y1 z1`."""
        return "line " + " ".join(f"{v:.4f}" for v in (*self.start, *self.end))


@dataclass(frozen=True)
class CirclePath:
    """A full circle about `centre` (cm) in the plane normal to `normal`, from `start_angle`.

    Travel is counter-clockwise seen from the tip of `normal`; angle 0 is along
    u = normalise(normal x z) (or x when the normal is vertical), v = normal x u.
    """

    centre: tuple[float, float, float]
    radius: float
    normal: tuple[float, float, float]
    start_angle: float = 0.0  # rad
    kind = "circle"

    def __post_init__(self) -> None:
        if not np.isfinite(self.radius) or self.radius <= 0:
            raise ValueError(f"a circle's radius must be positive, got {self.radius}")

    def frame(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(u, v, n): the circle's plane axes and its unit normal."""
        n = _unit(self.normal)
        across = np.cross(n, [0.0, 0.0, 1.0])
        u = _unit(across) if np.linalg.norm(across) > 1e-9 else np.array([1.0, 0.0, 0.0])
        return u, np.cross(n, u), n

    @property
    def length(self) -> float:
        return float(2 * np.pi * self.radius)

    def _angle(self, s) -> np.ndarray:
        return self.start_angle + np.clip(np.asarray(s, dtype=float), 0.0, self.length) / self.radius

    def point(self, s) -> np.ndarray:
        u, v, _ = self.frame()
        angle = self._angle(s)[..., None]
        return np.asarray(self.centre) + self.radius * (np.cos(angle) * u + np.sin(angle) * v)

    def tangent(self, s) -> np.ndarray:
        u, v, _ = self.frame()
        angle = self._angle(s)[..., None]
        return -np.sin(angle) * u + np.cos(angle) * v

    def closest(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(arc length from the start, in [0, length), of the nearest point; distance to it)."""
        u, v, n = self.frame()
        offset = np.asarray(points, dtype=float) - np.asarray(self.centre)
        height = offset @ n
        x, y = offset @ u, offset @ v
        radial = np.hypot(x, y)
        angle = np.mod(np.arctan2(y, x) - self.start_angle, 2 * np.pi)
        return angle * self.radius, np.hypot(radial - self.radius, height)

    def describe(self) -> str:
        """`circle cx cy cz radius nx ny nz start_angle_deg`."""
        values = (*self.centre, self.radius, *_unit(self.normal), np.degrees(self.start_angle))
        return "circle " + " ".join(f"{v:.4f}" for v in values)


Path = LinePath | CirclePath


def parse_path(text: str) -> Path:
    """The path a `describe()` line names (what a RATE program reads on stdin)."""
    words = text.split()
    if not words or words[0] not in ("line", "circle"):
        raise ValueError(f"a path line starts with 'line' or 'circle', got {text!r}")
    numbers = [float(w) for w in words[1:]]
    if words[0] == "line":
        if len(numbers) != 6:
            raise ValueError(f"a line has 6 numbers (start, end), got {len(numbers)}")
        return LinePath(tuple(numbers[:3]), tuple(numbers[3:]))
    if len(numbers) != 8:
        raise ValueError(f"a circle has 8 numbers (centre, radius, normal, start angle), got {len(numbers)}")
    return CirclePath(tuple(numbers[:3]), numbers[3], tuple(numbers[4:7]), float(np.radians(numbers[7])))
