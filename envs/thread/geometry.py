"""The threading board's geometry: the rod's and the frames' sizes, and one opening's pose.

Pure numbers in cm (no physics): the planner, the bodies, the judge and the
checker all read the same sizes from here.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

ROD_LENGTH = 8.0  # cm of rod past the tool tip, along the approach vector
ROD_GRIP = 3.0  # cm of rod behind the tool tip, between the fingers
ROD_RADIUS = 0.4  # cm
HOLE = 2.0  # cm: side of each opening's square hole: 0.6 cm of clearance round the rod
BAR = 1.0  # cm: width of a frame's bars, in its plane
FRAME_DEPTH = 1.0  # cm: thickness of a frame along its axis
STANDOFF = 6.0  # cm before an opening's plane where the rod's tip starts its straight line
DEPTH = 4.0  # cm past the plane the rod's tip goes (the fingers stay 3.5 cm clear)
PASS_DEPTH = 3.0  # cm past the plane the tip must get, in through the hole, for a thread to count
AXIS_TOLERANCE = 15.0  # degrees between the rod and the opening's axis as the tip goes in


def approach_for(points: np.ndarray, pitch: np.ndarray) -> np.ndarray:
    """The approach vectors at tool-tip points (..., 3) for tool pitches q2 + q3 + q4 (rad):
    in each point's vertical plane through the base axis, as a five-axis arm must point."""
    heading = np.arctan2(points[..., 1], points[..., 0])
    pitch = np.asarray(pitch, dtype=float)
    return np.stack([-np.sin(pitch) * np.cos(heading), -np.sin(pitch) * np.sin(heading),
                     -np.cos(pitch) * np.ones_like(heading)], axis=-1)


def pitch_of(point: np.ndarray, approach: np.ndarray) -> float:
    """The tool pitch q2 + q3 + q4 (motor C's angle) that points the tool along `approach` at
    `point` (the approach must lie in the point's vertical plane through the base axis)."""
    heading = math.atan2(point[1], point[0])
    radial = approach[0] * math.cos(heading) + approach[1] * math.sin(heading)
    return math.atan2(-radial, -approach[2])


@dataclass(frozen=True)
class Opening:
    """One square frame: its centre (cm) and the unit axis to thread it along."""

    centre: tuple[float, float, float]
    axis: tuple[float, float, float]

    @property
    def c(self) -> np.ndarray:
        return np.asarray(self.centre)

    @property
    def a(self) -> np.ndarray:
        return np.asarray(self.axis)

    def plane_axes(self) -> tuple[np.ndarray, np.ndarray]:
        """(u, v): u horizontal across the arm's plane, v = axis x u: the hole's sides."""
        heading = math.atan2(self.centre[1], self.centre[0])
        u = np.array([-math.sin(heading), math.cos(heading), 0.0])
        return u, np.cross(self.a, u)

    def standoff(self, rod_length: float = ROD_LENGTH) -> np.ndarray:
        """Where the tool tip is with the rod's tip STANDOFF cm before the plane, on the axis."""
        return self.c - (rod_length + STANDOFF) * self.a

    def deep(self, rod_length: float = ROD_LENGTH) -> np.ndarray:
        """Where the tool tip is with the rod's tip DEPTH cm past the plane, on the axis."""
        return self.c - (rod_length - DEPTH) * self.a

    @property
    def pitch(self) -> float:
        return pitch_of(self.c, self.a)

    def describe(self) -> str:
        return " ".join(f"{v:.4f}" for v in (*self.centre, *self.axis))

    def bars(self) -> np.ndarray:
        """The four bars' centre lines, (4, 2, 3) cm: two along u, two along v."""
        u, v = self.plane_axes()
        c, mid, half = self.c, HOLE / 2 + BAR / 2, HOLE / 2 + BAR
        return np.array([[c + s * mid * v - half * u, c + s * mid * v + half * u] for s in (-1, 1)]
                        + [[c + s * mid * u - HOLE / 2 * v, c + s * mid * u + HOLE / 2 * v]
                           for s in (-1, 1)])
