"""Joint trajectories made of pieces: piecewise polynomials, and a run of trajectories in turn.

Everything chapter 5 plans is one of these, and the controller schedule
(rhino_gym.trajectory.schedule) only asks a trajectory for its `duration` and
its `position(t)`. Evaluation is batched over any array of times: one
searchsorted and one einsum, no Python loop over samples.

Units: s, rad (cm for a prismatic joint); motor angles phi = C q in rad.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, Sequence

import numpy as np

from rhino_gym.robots import RobotSpec
from rhino_gym.trajectory.polynomial import Polynomial

JOIN_TOL = 1e-9  # rad: how far apart the end of one part and the start of the next may be


class Trajectory(Protocol):
    """What the schedule and the tests need of a joint trajectory (times in s from its start)."""

    @property
    def duration(self) -> float: ...

    def position(self, t) -> np.ndarray: ...

    def velocity(self, t) -> np.ndarray: ...

    def acceleration(self, t) -> np.ndarray: ...


def motor_speed_limits(robot: RobotSpec) -> np.ndarray:
    """Each motor's top speed (rad/s of motor angle phi = C q), shape (n,).

    A Mark III robot's come from its [motors.X] max_speed; a torque or position
    robot's motors are its joints (through its coupling), with the rows'
    max_velocity.
    """
    if robot.motors:
        return np.array([m.max_speed for m in robot.motors])
    limits = [row.max_velocity for row in robot.dh]
    if any(v is None for v in limits):
        raise ValueError(f"{robot.name} gives no speed for every joint: cannot time-scale")
    return np.array(limits, dtype=float)


def motor_angle_limits(robot: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) motor angles (rad), -inf/inf where unlimited."""
    if robot.motors:
        return (np.array([m.limits[0] for m in robot.motors]),
                np.array([m.limits[1] for m in robot.motors]))
    limits = robot.q_limits
    if limits is None:
        n = len(robot.dh)
        return np.full(n, -np.inf), np.full(n, np.inf)
    return limits


def _derivative(coefficients: np.ndarray, order: int) -> np.ndarray:
    """Coefficients (..., K, n) of the order-th derivative, lowest power first."""
    c = coefficients
    for _ in range(order):
        k = np.arange(1, c.shape[-2])
        c = c[..., 1:, :] * k[:, None]
    return c


def _candidate_values(coefficients: np.ndarray,
                      duration: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each polynomial's values at both ends and at its stationary points inside (0, T).

    coefficients (S, K, n): S pieces of n polynomials, lowest power first;
    duration (S,). Returns (values, valid), each (S, n, m): the extremes of p
    over [0, T] are among the valid values. The stationary points are the
    eigenvalues of the companion matrix of p' in normalised time, every piece
    in one batched eigvals call; a vanishing leading coefficient is nudged to
    a tiny one, which only adds a root far outside [0, 1].
    """
    coefficients = np.asarray(coefficients, dtype=float)
    duration = np.asarray(duration, dtype=float)
    S, K, n = coefficients.shape
    c = coefficients * (duration[:, None] ** np.arange(K)[None, :])[:, :, None]  # in tau = t / T
    values = [c[:, 0, :], c.sum(axis=1)]  # p(0), p(1)
    valid = [np.ones((S, n), bool)] * 2
    if K >= 3:
        d = np.moveaxis(_derivative(c, 1), 1, -1).reshape(S * n, K - 1)  # degree K - 2
        size = np.abs(d).max(axis=1)
        lead = d[:, -1].copy()
        tiny = np.abs(lead) <= 1e-12 * size
        lead[tiny] = 1e-12 * np.where(size[tiny] > 0, size[tiny], 1.0)
        degree = K - 2
        if degree == 1:
            roots = (-d[:, 0] / lead)[:, None]
        else:
            companion = np.zeros((S * n, degree, degree))
            companion[:, 1:, :-1] = np.eye(degree - 1)
            companion[:, :, -1] = -d[:, :-1] / lead[:, None]
            roots = np.linalg.eigvals(companion)
        tau = np.real(roots)
        inside = ((np.abs(np.imag(roots)) <= 1e-9 * np.maximum(1.0, np.abs(roots)))
                  & (tau > 0) & (tau < 1) & (size > 0)[:, None])
        tau = np.where(inside, tau, 0.0)
        flat = np.moveaxis(c, 1, -1).reshape(S * n, K)
        at = np.polynomial.polynomial.polyval(tau.T, flat.T, tensor=False).T  # (S n, roots)
        values += list(np.moveaxis(at.reshape(S, n, degree), -1, 0))
        valid += list(np.moveaxis(inside.reshape(S, n, degree), -1, 0))
    return np.stack(values, axis=-1), np.stack(valid, axis=-1)


def interval_max_abs(coefficients: np.ndarray, duration: np.ndarray) -> np.ndarray:
    """max |p(t)| over 0 <= t <= T of each polynomial, exactly: (S, n) for (S, K, n), (S,)."""
    values, valid = _candidate_values(coefficients, duration)
    return np.where(valid, np.abs(values), 0.0).max(axis=-1)


def interval_range(coefficients: np.ndarray, duration: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(min, max) of p(t) over 0 <= t <= T of each polynomial, exactly: (S, n) each."""
    values, valid = _candidate_values(coefficients, duration)
    return (np.where(valid, values, np.inf).min(axis=-1),
            np.where(valid, values, -np.inf).max(axis=-1))


@dataclass(frozen=True, eq=False)
class JointTrajectory:
    """A piecewise polynomial q(t) through via points: piece j runs from breaks[j] to breaks[j+1].

    Positions and velocities are continuous at the breaks (accelerations too
    for a quintic one, kind="quintic"). Before 0 and after `duration` the arm
    is held at the first and last point (zero velocity and acceleration).
    """

    breaks: np.ndarray  # (k,) s, from 0
    coefficients: np.ndarray  # (k - 1, order + 1, n): piece j in local time, lowest power first
    kind: str = "cubic"
    speed: np.ndarray | None = None  # (k - 1,) the fraction of motor speed each piece was held to

    @classmethod
    def from_polynomials(cls, pieces: Sequence[Polynomial], kind: str = "cubic",
                         speed: np.ndarray | None = None) -> "JointTrajectory":
        """Join pieces of one order end to end (each in its own local time)."""
        if not pieces:
            raise ValueError("a trajectory needs at least one piece")
        breaks = np.concatenate([[0.0], np.cumsum([p.duration for p in pieces])])
        return cls(breaks, np.stack([p.coefficients for p in pieces]), kind, speed)

    @property
    def duration(self) -> float:
        return float(self.breaks[-1])

    @property
    def points(self) -> np.ndarray:
        """The via points (k, n): the position at every break."""
        return self.position(self.breaks)

    @property
    def durations(self) -> np.ndarray:
        return np.diff(self.breaks)

    @property
    def pieces(self) -> list[Polynomial]:
        """Piece j as a Polynomial in its own local time."""
        return [Polynomial(c, float(T)) for c, T in zip(self.coefficients, self.durations)]

    def _evaluate(self, t, derivative: int) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        flat = t.reshape(-1)
        piece = np.clip(np.searchsorted(self.breaks, flat, side="right") - 1,
                        0, len(self.breaks) - 2)
        local = np.clip(flat - self.breaks[piece], 0.0, self.durations[piece])
        c = _derivative(self.coefficients, derivative)
        powers = local[:, None] ** np.arange(c.shape[1])[None, :]
        out = np.einsum("mk,mkn->mn", powers, c[piece])
        if derivative:
            out[(flat < 0) | (flat > self.duration)] = 0.0
        return out.reshape(t.shape + (c.shape[-1],))

    def position(self, t) -> np.ndarray:
        """q(t), shape t.shape + (n,)."""
        return self._evaluate(t, 0)

    def velocity(self, t) -> np.ndarray:
        """q'(t) (rad/s), shape t.shape + (n,)."""
        return self._evaluate(t, 1)

    def acceleration(self, t) -> np.ndarray:
        """q''(t) (rad/s^2), shape t.shape + (n,)."""
        return self._evaluate(t, 2)

    def motor_coefficients(self, robot: RobotSpec) -> np.ndarray:
        """The same pieces in motor angles phi = C q: (k - 1, order + 1, n)."""
        return self.coefficients @ robot.coupling.T

    def peak_motor_speed(self, robot: RobotSpec) -> np.ndarray:
        """Each piece's largest |phi'| per motor (rad/s), exactly: (k - 1, n)."""
        return interval_max_abs(_derivative(self.motor_coefficients(robot), 1), self.durations)

    def peak_motor_acceleration(self, robot: RobotSpec) -> np.ndarray:
        """Each piece's largest |phi''| per motor (rad/s^2), exactly: (k - 1, n)."""
        return interval_max_abs(_derivative(self.motor_coefficients(robot), 2), self.durations)

    def motor_range(self, robot: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
        """The least and greatest angle (rad) each motor reaches, (n,) each, exactly."""
        low, high = interval_range(self.motor_coefficients(robot), self.durations)
        return low.min(axis=0), high.max(axis=0)


@dataclass(frozen=True, eq=False)
class TrajectorySequence:
    """Trajectories run one after the other (each starting where the last one stopped)."""

    parts: tuple  # of Trajectory

    def __post_init__(self) -> None:
        if not self.parts:
            raise ValueError("a sequence needs at least one trajectory")
        for index, (before, after) in enumerate(zip(self.parts, self.parts[1:])):
            gap = np.abs(before.position(before.duration) - after.position(0.0)).max()
            if gap > JOIN_TOL:
                raise ValueError(f"part {index + 1} starts {gap:.3g} rad from where part "
                                 f"{index} ends: the parts must join")

    @property
    def starts(self) -> np.ndarray:
        """The time (s) each part starts, and the end: (len(parts) + 1,)."""
        return np.concatenate([[0.0], np.cumsum([p.duration for p in self.parts])])

    @property
    def duration(self) -> float:
        return float(self.starts[-1])

    def _evaluate(self, t, name: str) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        flat = t.reshape(-1)
        starts = self.starts
        which = np.clip(np.searchsorted(starts, flat, side="right") - 1, 0, len(self.parts) - 1)
        out = None
        for index, part in enumerate(self.parts):
            mask = which == index
            if not mask.any():
                continue
            values = getattr(part, name)(flat[mask] - starts[index])
            if out is None:
                out = np.zeros((flat.size, values.shape[-1]))
            out[mask] = values
        if name != "position":
            out[(flat < 0) | (flat > self.duration)] = 0.0
        return out.reshape(t.shape + (out.shape[-1],))

    def position(self, t) -> np.ndarray:
        return self._evaluate(t, "position")

    def velocity(self, t) -> np.ndarray:
        return self._evaluate(t, "velocity")

    def acceleration(self, t) -> np.ndarray:
        return self._evaluate(t, "acceleration")
