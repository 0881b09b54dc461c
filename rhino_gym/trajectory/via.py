"""Continuous-path motion through via points (5.3), time-scaled to the motors' speeds.

The arm passes through each via point without stopping: each piece between
two points is a cubic (or a quintic) whose end velocities (and accelerations)
are shared with its neighbours, so the velocity is continuous at every via
point (and the acceleration too, for the quintic). It starts and ends at rest.

The via velocities follow the usual rule of thumb, applied to each motor's
angle phi = C q (the limits and speeds are on the motors, not the joints):

* where the motor reverses at a via point (the slopes of the two pieces
  either side differ in sign, or one is zero) it stops there: v = 0;
* otherwise it keeps moving, at a mean of the two slopes: the weighted
  harmonic mean (Fritsch and Butland's, the one PCHIP uses),
  v = (w1 + w2) / (w1 / d1 + w2 / d2) with w1 = 2 T2 + T1, w2 = T2 + 2 T1.

That mean is at most three times either slope, so no cubic piece overshoots
its end points (Fritsch and Carlson: a cubic with both end slopes of the
secant's sign and at most three times it is monotone): a motor never leaves
the range of its via points, and via
points within the motor limits make a trajectory within them. The quintic
keeps the same velocities and takes at each via point one acceleration for
both pieces, which makes the acceleration continuous: of the two one-sided
accelerations the cubic would have there, the smaller if they agree in
sign, else zero (a minmod limiter). The plain mean would hand a long, slow
piece the acceleration of a short, fast neighbour, whose velocity excursion
then grows as the slow piece is stretched. The quintic may overshoot a
little, so its motor range is checked against the limits.

Time scaling: every piece is given (nearly) the least duration at which no
motor exceeds `speed` times its max_speed (and, if given, max_acceleration):
each piece starts at the lower bound |delta phi| / speed and, pass by pass,
every piece over the limit is stretched by the ratio of its exact peak motor
speed to the limit, until none is over. Pieces are only ever stretched, so
a neighbour's stretch can leave one a little slack (cubic pieces end within
0.1% of their limit, quintic ones mostly within 2%). The rule is
homogeneous (stretching every piece by s divides every velocity by s and
every acceleration by s^2), so a last uniform stretch makes the bound exact. Units: rad, s; motor speeds in rad/s of motor angle.
"""
from __future__ import annotations

import numpy as np

from rhino_gym.kinematics.inverse import Status, Unreachable
from rhino_gym.robots import RobotSpec
from rhino_gym.trajectory.piecewise import (
    JointTrajectory, _derivative, interval_max_abs, interval_range, motor_angle_limits,
    motor_speed_limits,
)
from rhino_gym.trajectory.polynomial import cubic, quintic

KINDS = ("cubic", "quintic")
MIN_PIECE = 1e-3  # s: the shortest piece (a repeated via point still gets a duration)
ITERATIONS = 60  # stretching passes before the last uniform stretch


def via_velocities(phi: np.ndarray, durations: np.ndarray) -> np.ndarray:
    """Velocities (k, n) at the via points phi (k, n) for pieces of these durations (k - 1,):
    zero at both ends and where a motor reverses, else the weighted harmonic mean of the
    two slopes."""
    phi = np.asarray(phi, dtype=float)
    T = np.asarray(durations, dtype=float)[:, None]
    slopes = np.diff(phi, axis=0) / T  # (k - 1, n)
    v = np.zeros_like(phi)
    if len(phi) > 2:
        d1, d2 = slopes[:-1], slopes[1:]
        t1, t2 = T[:-1], T[1:]
        w1, w2 = 2 * t2 + t1, t2 + 2 * t1
        same = d1 * d2 > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            mean = (w1 + w2) / (w1 / d1 + w2 / d2)
        v[1:-1] = np.where(same, mean, 0.0)
    return v


def via_accelerations(phi: np.ndarray, velocities: np.ndarray, durations: np.ndarray) -> np.ndarray:
    """Accelerations (k, n) for the quintic: zero at the ends, and at each via point the
    cubic's one-sided acceleration of smaller size if the two agree in sign, else zero."""
    phi = np.asarray(phi, dtype=float)
    T = np.asarray(durations, dtype=float)[:, None]
    h = np.diff(phi, axis=0)
    v0, v1 = velocities[:-1], velocities[1:]
    start = 2 * (3 * h - (2 * v0 + v1) * T) / T**2  # the cubic piece's a(0)
    end = (-6 * h + (2 * v0 + 4 * v1) * T) / T**2  # and its a(T)
    a = np.zeros_like(phi)
    left, right = end[:-1], start[1:]
    a[1:-1] = np.where(left * right > 0, np.sign(left) * np.minimum(np.abs(left), np.abs(right)),
                       0.0)
    return a


def _pieces(phi: np.ndarray, durations: np.ndarray, kind: str) -> np.ndarray:
    """Coefficients (k - 1, order + 1, n) of the motor-space pieces."""
    v = via_velocities(phi, durations)
    if kind == "cubic":
        return np.stack([cubic(phi[j], phi[j + 1], durations[j], v[j], v[j + 1]).coefficients
                         for j in range(len(durations))])
    a = via_accelerations(phi, v, durations)
    return np.stack([quintic(phi[j], phi[j + 1], durations[j], v[j], v[j + 1], a[j],
                             a[j + 1]).coefficients for j in range(len(durations))])


def _over(coefficients: np.ndarray, durations: np.ndarray, speed_limit: np.ndarray,
          acceleration_limit: np.ndarray | None) -> np.ndarray:
    """Per piece, the factor by which it must be stretched to meet the limits (>= 0)."""
    ratio = (interval_max_abs(_derivative(coefficients, 1), durations) / speed_limit).max(axis=1)
    if acceleration_limit is not None:
        peak = interval_max_abs(_derivative(coefficients, 2), durations)
        ratio = np.maximum(ratio, np.sqrt(peak / acceleration_limit).max(axis=1))
    return ratio


def _check_points(phi: np.ndarray, robot: RobotSpec) -> None:
    low, high = motor_angle_limits(robot)
    broken = (phi < low - 1e-12) | (phi > high + 1e-12)
    if broken.any():
        point, motor = map(int, np.argwhere(broken)[0])
        name = robot.motors[motor].channel if robot.motors else robot.dh[motor].joint
        raise Unreachable(Status.JOINT_LIMIT,
                          f"via point {point} puts motor {name} at "
                          f"{np.degrees(phi[point, motor]):.2f} deg, outside its limits "
                          f"[{np.degrees(low[motor]):.2f}, {np.degrees(high[motor]):.2f}] deg",
                          limit=name)


def via_point_trajectory(q_points, times=None, kind: str = "cubic", robot: RobotSpec | None = None,
                         *, speed=1.0, max_acceleration=None) -> JointTrajectory:
    """The trajectory through joint-space via points q_points (k, n), at rest at both ends.

    times: (k,) increasing times (s) of the via points, or None. With a robot,
    every piece is stretched to the least duration at which no motor exceeds
    `speed` (a fraction of each motor's max_speed: one number, or one per
    piece, (k - 1,)) nor, if given, max_acceleration (rad/s^2 of motor angle:
    one number or one per motor); given times are then lower bounds. Without
    a robot, times are required and kept as they are. Raises Unreachable
    (JOINT_LIMIT) when a via point, or a quintic's overshoot, is outside the
    motor limits.
    """
    if kind not in KINDS:
        raise ValueError(f"kind must be 'cubic' or 'quintic', got {kind!r}")
    q = np.asarray(q_points, dtype=float)
    if q.ndim != 2 or len(q) < 2:
        raise ValueError(f"q_points must be (k >= 2, n) joint angles, got shape {q.shape}")
    if not np.all(np.isfinite(q)):
        raise ValueError("q_points must be finite")
    pieces = len(q) - 1
    if times is not None:
        times = np.asarray(times, dtype=float)
        if times.shape != (len(q),) or not np.all(np.diff(times) > 0):
            raise ValueError(f"times must be {len(q)} increasing times (s), got {times}")
        given = np.diff(times)
    elif robot is None:
        raise ValueError("without a robot to time-scale by, the via points need times")
    coupling = np.eye(q.shape[1]) if robot is None else robot.coupling
    phi = q @ coupling.T
    if robot is None:
        coefficients = _pieces(phi, given, kind)
        return JointTrajectory(np.concatenate([[0.0], np.cumsum(given)]),
                               coefficients @ np.linalg.inv(coupling).T, kind)
    _check_points(phi, robot)
    fraction = np.broadcast_to(np.asarray(speed, dtype=float), (pieces,)).copy()
    if not np.all((fraction > 0) & np.isfinite(fraction)):
        raise ValueError(f"speed fractions must be positive, got {speed}")
    limit = fraction[:, None] * motor_speed_limits(robot)[None, :]  # (pieces, n) rad/s
    accel = None
    if max_acceleration is not None:
        accel = np.broadcast_to(np.asarray(max_acceleration, dtype=float), (phi.shape[1],))
        if not np.all(accel > 0):
            raise ValueError(f"max_acceleration must be positive, got {max_acceleration}")
    durations = np.maximum(MIN_PIECE, (np.abs(np.diff(phi, axis=0)) / limit).max(axis=1))
    if times is not None:
        durations = np.maximum(durations, given)
    for _ in range(ITERATIONS):
        ratio = _over(_pieces(phi, durations, kind), durations, limit, accel)
        if ratio.max() <= 1.0 + 1e-9:
            break
        durations = durations * np.maximum(ratio, 1.0)
    ratio = _over(_pieces(phi, durations, kind), durations, limit, accel)
    durations = durations * max(1.0, float(ratio.max()))  # exact: the rule is homogeneous
    coefficients = _pieces(phi, durations, kind)
    if kind == "quintic":
        low, high = interval_range(coefficients, durations)
        lower, upper = motor_angle_limits(robot)
        over = (low.min(axis=0) < lower - 1e-12) | (high.max(axis=0) > upper + 1e-12)
        if over.any():
            motor = int(np.argmax(over))
            name = robot.motors[motor].channel if robot.motors else robot.dh[motor].joint
            raise Unreachable(Status.JOINT_LIMIT,
                              f"the quintic overshoots motor {name}'s limits between via points "
                              f"(reaches {np.degrees(low.min(axis=0)[motor]):.2f}.."
                              f"{np.degrees(high.max(axis=0)[motor]):.2f} deg); a cubic does not",
                              limit=name)
    return JointTrajectory(np.concatenate([[0.0], np.cumsum(durations)]),
                           coefficients @ robot.coupling_inverse.T, kind, fraction)
