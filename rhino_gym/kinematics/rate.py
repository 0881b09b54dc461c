"""Resolved-motion rate control (6.3): tool rates in, motor counts per servo period out.

What is controlled. A five-axis arm holds five rates: the tool tip's velocity
v (cm/s, base coordinates) and two components of the tool's angular velocity
omega, the pitch rate z1 . omega (rad/s about z1, the shoulder's axis, which
is perpendicular to the arm's vertical plane: d/dt of q2 + q3 + q4, the tool's
angle in that plane) and the roll rate r3 . omega (rad/s about the approach
vector: the tool's spin about its own axis, whatever the base does). These are
the rows of rhino_gym.kinematics.differential.task_jacobian. With both
approach rates zero the tool keeps its pitch and its spin while the tip moves.

The solution, every servo period:

1. Joint rates by damped least squares on the task Jacobian J with its two
   angular rows (and rates) times the characteristic length l (16.857 cm), so
   that every row is in cm/rad:  q' = J^T (J J^T + lambda^2 I)^-1 x'.
   The damping varies with the smallest singular value sigma of J (Nakamura
   and Hanafusa 1986; Chiaverini 1991):
   lambda^2 = (1 - (sigma / eps)^2) lambda_max^2 for sigma < eps, else 0,
   with eps = DAMPING_THRESHOLD = 1 cm/rad and lambda_max = MAX_DAMPING =
   1 cm/rad. Away from singularities the solution is exact; near one, the
   singular direction's part of the command is scaled by sigma^2 / eps^2
   instead of being divided by sigma. With lambda_max = eps the gain from x'
   to q' is at most 1 / eps everywhere: |q'| <= |l-scaled x'| / eps, so no
   blow-up, even exactly at a singularity.
2. Motor rates phi' = C q'.
3. If any motor would exceed its max_speed, the whole vector is scaled down
   by one factor: the tool moves slower, in the commanded direction.
4. Counts per servo period, phi' T / rad_per_count, rounded, with the
   fractional remainder carried to the next period (RateController), so over
   many periods the counts sent add up to the commanded travel to within half
   a count.

Units: cm, rad, s; counts at the controller. The pure functions are batched
over leading axes; RateController is one arm's state.
"""
from __future__ import annotations

import numpy as np

from rhino_gym.kinematics.differential import characteristic_length, task_jacobian
from rhino_gym.robots import RobotSpec

DAMPING_THRESHOLD = 1.0  # cm/rad: below this smallest singular value the damping starts
MAX_DAMPING = 1.0  # cm/rad: lambda at the singularity itself


def damping(sigma: np.ndarray, threshold: float = DAMPING_THRESHOLD,
            max_damping: float = MAX_DAMPING) -> np.ndarray:
    """lambda (cm/rad) for the smallest singular value sigma: 0 above threshold, rising
    smoothly (in lambda^2) to max_damping at sigma = 0."""
    sigma = np.asarray(sigma, dtype=float)
    ratio = np.clip(sigma / threshold, 0.0, 1.0)
    return max_damping * np.sqrt(1.0 - ratio**2)


def damped_least_squares(jacobian: np.ndarray, rates: np.ndarray,
                         threshold: float = DAMPING_THRESHOLD,
                         max_damping: float = MAX_DAMPING) -> np.ndarray:
    """q' = J^T (J J^T + lambda^2 I)^-1 x' with the variable damping, for J (..., m, n).

    Done through the SVD, J = U S V^T: q' = V diag(s / (s^2 + lambda^2)) U^T x',
    which stays finite where J J^T is singular. Works for any J; the units of
    threshold and max_damping are those of J's singular values.
    """
    jacobian = np.asarray(jacobian, dtype=float)
    rates = np.asarray(rates, dtype=float)
    u, s, vt = np.linalg.svd(jacobian, full_matrices=False)
    lam = damping(s[..., -1], threshold, max_damping)[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        gain = np.where(s > 0, s / (s**2 + lam**2), 0.0)
    coefficients = gain * np.einsum("...mk,...m->...k", u, rates)
    return np.einsum("...kn,...k->...n", vt, coefficients)


def task_rates(velocity: np.ndarray, approach_rate: np.ndarray | None = None) -> np.ndarray:
    """x' = [v (cm/s, 3) ; pitch rate, roll rate (rad/s)], shape (..., 5)."""
    velocity = np.asarray(velocity, dtype=float)
    if approach_rate is None:
        approach_rate = np.zeros(velocity.shape[:-1] + (2,))
    approach_rate = np.asarray(approach_rate, dtype=float)
    shape = np.broadcast_shapes(velocity.shape[:-1], approach_rate.shape[:-1])
    return np.concatenate([np.broadcast_to(velocity, shape + (3,)),
                           np.broadcast_to(approach_rate, shape + (2,))], axis=-1)


def joint_rates(q: np.ndarray, velocity: np.ndarray, robot: RobotSpec,
                approach_rate: np.ndarray | None = None,
                threshold: float = DAMPING_THRESHOLD,
                max_damping: float = MAX_DAMPING,
                rows: tuple[int, ...] | None = None) -> np.ndarray:
    """Joint rates q' (rad/s, (..., 5)) for tip velocity v (cm/s, (..., 3)) and
    approach_rate = (pitch rate, roll rate) (rad/s, (..., 2), default zero: hold the tool).

    `rows` keeps only those of the five task rates (0-2 the tip velocity, 3 pitch, 4
    roll): the others are left free, and the least-squares solution moves the joints
    least (rows (0, 1, 2): the tip's position alone, the tool's pitch following the arm).
    """
    length = characteristic_length(robot)
    x = task_rates(velocity, approach_rate)
    x = np.concatenate([x[..., :3], length * x[..., 3:]], axis=-1)
    jacobian = task_jacobian(q, robot, length)
    if rows is not None:
        jacobian, x = jacobian[..., list(rows), :], x[..., list(rows)]
    return damped_least_squares(jacobian, x, threshold, max_damping)


def motor_rates(q_rate: np.ndarray, robot: RobotSpec) -> np.ndarray:
    """phi' = C q' (rad/s of motor angle), shape (..., n)."""
    return np.asarray(q_rate, dtype=float) @ robot.coupling.T


def speed_scale(phi_rate: np.ndarray, robot: RobotSpec) -> np.ndarray:
    """The one factor (<= 1, shape (...)) that brings every motor within its max_speed."""
    limit = np.array([m.max_speed for m in robot.motors])
    worst = np.max(np.abs(np.asarray(phi_rate, dtype=float)) / limit, axis=-1)
    return 1.0 / np.maximum(worst, 1.0)


def limit_motor_speed(phi_rate: np.ndarray, robot: RobotSpec) -> np.ndarray:
    """phi' scaled down uniformly (direction kept) so that no motor exceeds its max_speed."""
    phi_rate = np.asarray(phi_rate, dtype=float)
    return phi_rate * speed_scale(phi_rate, robot)[..., None]


def _round_half_away(x: np.ndarray) -> np.ndarray:
    return np.sign(x) * np.floor(np.abs(x) + 0.5)


def counts_per_period(phi_rate: np.ndarray, robot: RobotSpec,
                      remainder: np.ndarray | None = None,
                      period: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(counts (int64, (..., n)), new remainder (counts, |r| <= 0.5)) for one period
    (seconds, default the servo period; an env's control period is a few of them).

    The exact travel phi' T / rad_per_count plus the carried remainder is
    rounded (ties away from zero, as coupling.motor_to_counts does); what
    rounding left out is carried, so that the sums over periods stay within
    half a count of the exact travel.
    """
    per_count = np.array([m.rad_per_count for m in robot.motors])
    period = robot.servo.period if period is None else period
    exact = np.asarray(phi_rate, dtype=float) * period / per_count
    if remainder is not None:
        exact = exact + remainder
    counts = _round_half_away(exact)
    return counts.astype(np.int64), exact - counts


class RateController:
    """One arm's resolved-motion rate controller: counts per motor for each period (the
    servo period by default, or `period` s: an env's control period).

    Holds the fractional counts not yet sent. After step() the attributes
    joint_rate, motor_rate (both after speed scaling) and scale say what was
    commanded.
    """

    def __init__(self, robot: RobotSpec, threshold: float = DAMPING_THRESHOLD,
                 max_damping: float = MAX_DAMPING, period: float | None = None) -> None:
        if robot.servo is None or not robot.motors:
            raise ValueError(f"{robot.name} has no Mark III motors to count for")
        self.robot = robot
        self.period = robot.servo.period if period is None else float(period)
        self.threshold = threshold
        self.max_damping = max_damping
        n = len(robot.motors)
        self.remainder = np.zeros(n)
        self.joint_rate = np.zeros(n)
        self.motor_rate = np.zeros(n)
        self.scale = 1.0

    def reset(self) -> None:
        """Forget the carried remainder (after a stop or a new move)."""
        self.remainder = np.zeros(len(self.robot.motors))

    def step(self, q: np.ndarray, velocity: np.ndarray,
             approach_rate: np.ndarray | None = None,
             rows: tuple[int, ...] | None = None) -> np.ndarray:
        """Counts (int64, one per motor in axis order) to move in the next period, for
        tip velocity v (cm/s) and (pitch rate, roll rate) (rad/s) at configuration q;
        `rows` as in joint_rates (the task rates controlled; the rest free)."""
        q_rate = joint_rates(q, velocity, self.robot, approach_rate, self.threshold,
                             self.max_damping, rows)
        phi_rate = motor_rates(q_rate, self.robot)
        self.scale = float(speed_scale(phi_rate, self.robot))
        self.joint_rate = q_rate * self.scale
        self.motor_rate = phi_rate * self.scale
        counts, self.remainder = counts_per_period(self.motor_rate, self.robot, self.remainder,
                                                   self.period)
        return counts
