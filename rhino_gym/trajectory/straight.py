"""Straight-line motion (5.4): the tool tip along a line within a tolerance, by joint-space knots.

The tip's position moves along the segment from w_start's to w_end's, and
the tool's approach turns from one end's to the other's. A five-axis arm can
only point its tool within its own vertical plane (the plane through the base
axis and the tip), so the approach is not interpolated as a vector (a slerp
of r3 between the ends leaves that plane whenever the base turns): it is
described by two angles and those are interpolated linearly,

* the pitch beta, the approach's angle in the arm's plane, measured from
  straight down towards the outward radial e_r of the tip (beta = q2 + q3 + q4
  on the Rhino; 0 is the tool pointing down, pi/2 pointing straight out),
  r3 = -(sin beta e_r + cos beta z0), so every intermediate approach is one
  the arm can take; and
* the roll q5 that w carries in its length, |r| = exp(q5 / pi).

The plan, for a batch of lines at once (plan_straight_lines; straight_line
is one of them):

1. A screen of each line every SCREEN_SPACING cm through the closed-form
   inverse kinematics refuses it (Unreachable, with the status, the place
   and the reason) where it leaves the envelope or a motor's range, where it
   comes near a singularity (the smallest singular value of the task
   Jacobian below `singularity_threshold`, by default the rate controller's
   damping threshold, 1 cm/rad: the tip within 1 to 1.4 cm of the base
   axis, or the elbow within 6 to 9 deg of straight or folded), or where the
   solution changes branch (the base would turn to face the other way, or a
   joint jumps).
2. Knots, starting with the two ends, are added by bisection: between two
   knots the arm moves linearly in joint (and so motor) space; the tip's
   deviation from the line is measured by forward kinematics at SAMPLES
   points inside every interval of every line at once, and every interval
   over the budget is split at its midpoint (its inverse kinematics solved,
   again in one batch), until none is.
3. The clock: the fraction u of the way runs 0 -> 1 as a rest-to-rest quintic,
   as fast as the most demanding interval lets every motor go.

The budget. `tolerance` (default 0.1 cm, the Rhino's repeatability) bounds
the tip as it really moves, count by count on the controller. The joint path
gets PATH_SHARE of it (0.05 cm); the rest is for the counts: rounding each
motor to a whole count moves the tip by up to half a count of the base
motor, 0.2269 deg, which is 0.1 cm at 50 cm from the base axis, and the
schedule's rounding (rhino_gym.trajectory.schedule) picks the counts nearest
the line to keep that within the rest. `count_resolution` reports, per line,
how far half a count of the worst single motor moves the tip across it.
Inner loops use the Rhino's closed forms (rhino_gym.trajectory.closed_form)
where the DH table allows. Units: cm, rad, s.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rhino_gym.kinematics.differential import (
    characteristic_length, smallest_singular_value, task_jacobian,
)
from rhino_gym.kinematics.forward import link_frames, tool_pose
from rhino_gym.kinematics.inverse import (
    ORIENTATION_TOL, Status, Unreachable, inverse_kinematics, inverse_kinematics_batch,
)
from rhino_gym.kinematics.rate import DAMPING_THRESHOLD
from rhino_gym.kinematics.speed import motor_jacobian
from rhino_gym.robots import RobotSpec
from rhino_gym.trajectory.closed_form import RhinoChain
from rhino_gym.trajectory.paths import LinePath
from rhino_gym.trajectory.piecewise import motor_speed_limits
from rhino_gym.trajectory.polynomial import Polynomial

SINGULARITY_THRESHOLD = DAMPING_THRESHOLD  # cm/rad: a line whose sigma_min dips below is refused
REPEATABILITY = 0.1  # cm: the Rhino's repeatability, the default tolerance
PATH_SHARE = 0.5  # of the tolerance, for the joint path; the rest is for rounding to counts
SCREEN_SPACING = 1.0  # cm between the screen's points along the line
SCREEN_MIN = 17  # points on the screen of even a short line
SAMPLES = 16  # sample points inside each interval between knots
APPROACH_SAMPLES = 4  # of each final interval, for the approach's deviation (a report only)
PLAN_MARGIN = 0.99  # intervals are split above this fraction of the budget: sampling slack
MAX_KNOTS = 4096
MIN_INTERVAL = 1e-6  # cm: an interval this short still deviating means the path is torn
JUMP = np.pi / 2  # rad: a joint moving more than this between screen points has changed branch
# (where sigma_min >= 1 cm/rad a 1 cm step needs at most 1 rad; a wrap or a flip is ~pi or more)
QUINTIC_PEAK_RATE = 15.0 / 8.0  # peak u' of a rest-to-rest quintic from 0 to 1 in T = 1, 1/s
MIN_DURATION = 1e-3  # s: the clock of a line with nothing to move


def tool_configuration_from(position, approach, roll: float = 0.0) -> np.ndarray:
    """w = [p ; exp(roll / pi) r3] from a tip position (cm), an approach direction (any
    length, normalised here) and a roll angle q5 (rad): shapes (..., 3), (..., 3), (...)."""
    position = np.asarray(position, dtype=float)
    approach = np.asarray(approach, dtype=float)
    norm = np.linalg.norm(approach, axis=-1, keepdims=True)
    if np.any(norm < 1e-12):
        raise ValueError("an approach direction must be a nonzero vector")
    scale = np.exp(np.asarray(roll, dtype=float) / np.pi)[..., None]
    return np.concatenate(np.broadcast_arrays(position, scale * approach / norm), axis=-1)


def approach_angles(w) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(pitch beta, roll q5, off-plane component) of tool configurations w (..., 6).

    beta is measured in the plane through the base axis and the tip, from
    straight down towards the outward radial; the off-plane component is the
    approach's (unit) component across that plane, which a five-axis arm must
    keep at zero. NaN pitch where the tip is on the base axis.
    """
    w = np.asarray(w, dtype=float)
    norm = np.linalg.norm(w[..., 3:], axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        a = w[..., 3:] / norm[..., None]
        radius = np.hypot(w[..., 0], w[..., 1])
        er = np.stack([w[..., 0] / radius, w[..., 1] / radius], axis=-1)
        radial = a[..., 0] * er[..., 0] + a[..., 1] * er[..., 1]
        across = -a[..., 0] * er[..., 1] + a[..., 1] * er[..., 0]
        pitch = np.arctan2(-radial, -a[..., 2])
        roll = np.pi * np.log(norm)
    return pitch, roll, across


@dataclass(frozen=True, eq=False)
class StraightLine:
    """A planned straight line: knots, the joint path through them, and its clock.

    Between knots the joint path is linear in q (so in motor angles too);
    along it the fraction u of the way goes from 0 to 1 as a rest-to-rest
    quintic in time, as fast as the most demanding interval lets the motors go. It
    is a trajectory (position, velocity, acceleration at times t, s), with
    velocity and acceleration those of the path's pieces (a knot is a corner
    of the joint path; the acceleration there is left out).
    """

    line: LinePath  # the tip's segment, cm
    u: np.ndarray  # (m,) the knots' fractions of the way along the line, from 0 to 1
    q: np.ndarray  # (m, n) the knots' joint angles, rad
    w: np.ndarray  # (m, 6) the knots' tool configurations (cm, and the scaled approach)
    deviation: float  # cm: the joint path's worst deviation from the line (over the samples)
    approach_deviation: float  # rad: the worst angle between the path's approach and the plan's
    tolerance: float  # cm: the bound on the tip as executed, counts and all
    path_tolerance: float  # cm: the bound the joint path was planned to (its share of tolerance)
    elbow: str  # "up" or "down": the inverse-kinematics branch
    sigma_min: float  # cm/rad: the smallest singular value of the task Jacobian on the screen
    count_resolution: float  # cm: the most half a count of one motor moves the tip across the line
    time_law: Polynomial = field(repr=False)  # u(t)
    robot: RobotSpec = field(repr=False, compare=False)

    @property
    def knots(self) -> int:
        return len(self.u)

    @property
    def duration(self) -> float:
        return float(self.time_law.duration)

    def joint_path(self, u) -> np.ndarray:
        """q (..., n) at fractions u of the way along the line: linear between knots."""
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        flat = u.reshape(-1)
        j = np.clip(np.searchsorted(self.u, flat, side="right") - 1, 0, len(self.u) - 2)
        s = (flat - self.u[j]) / (self.u[j + 1] - self.u[j])
        q = self.q[j] + s[:, None] * (self.q[j + 1] - self.q[j])
        return q.reshape(u.shape + (self.q.shape[1],))

    def _slope(self, u: np.ndarray) -> np.ndarray:
        j = np.clip(np.searchsorted(self.u, u, side="right") - 1, 0, len(self.u) - 2)
        return (self.q[j + 1] - self.q[j]) / (self.u[j + 1] - self.u[j])[:, None]

    def position(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return self.joint_path(self.time_law.position(t)[..., 0])

    def velocity(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        flat = t.reshape(-1)
        u = self.time_law.position(flat)[:, 0]
        out = self._slope(u) * self.time_law.velocity(flat)
        return out.reshape(t.shape + (self.q.shape[1],))

    def acceleration(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        flat = t.reshape(-1)
        u = self.time_law.position(flat)[:, 0]
        out = self._slope(u) * self.time_law.acceleration(flat)
        return out.reshape(t.shape + (self.q.shape[1],))

    def tip(self, t) -> np.ndarray:
        """Where forward kinematics puts the tip (cm, (..., 3)) at times t along the plan."""
        return tool_pose(self.position(t), self.robot)[..., :3, 3]


@dataclass(frozen=True, eq=False)
class _Ends:
    """Per line (L of them): the tip's ends (cm) and the approach angles' ends (rad)."""

    p0: np.ndarray  # (L, 3)
    p1: np.ndarray  # (L, 3)
    pitch0: np.ndarray  # (L,)
    pitch1: np.ndarray
    roll0: np.ndarray
    roll1: np.ndarray

    def configurations(self, line: np.ndarray, u: np.ndarray) -> np.ndarray:
        """w (m, 6) at fractions u (m,) along lines `line` (m,): every part linear in u."""
        out = np.empty((len(u), 6))
        p = out[:, :3]
        np.multiply(u[:, None], self.p1[line] - self.p0[line], out=p)
        p += self.p0[line]
        beta = self.pitch0[line] + u * (self.pitch1[line] - self.pitch0[line])
        scale = np.exp((self.roll0[line] + u * (self.roll1[line] - self.roll0[line])) / np.pi)
        radius = np.hypot(p[:, 0], p[:, 1])
        on_axis = radius == 0
        sideways = -np.sin(beta) * scale / np.where(on_axis, 1.0, radius)
        out[:, 3] = np.where(on_axis, -np.sin(beta) * scale, sideways * p[:, 0])
        out[:, 4] = np.where(on_axis, 0.0, sideways * p[:, 1])
        out[:, 5] = -np.cos(beta) * scale
        return out


def distance_to_segments(points: np.ndarray, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """Distance (cm) of points (..., 3) from the segments p0-p1 (broadcast, (..., 3))."""
    direction = p1 - p0
    length2 = np.einsum("...k,...k->...", direction, direction)
    offset = points - p0
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.clip(np.einsum("...k,...k->...", offset, direction) / length2, 0.0, 1.0)
    s = np.where(length2 > 1e-18, s, 0.0)
    return np.linalg.norm(offset - s[..., None] * direction, axis=-1)


def _refuse(status: int, w: np.ndarray, u: float, robot: RobotSpec, elbow: str,
            why: str | None = None) -> Unreachable:
    """The refusal at the first bad point, with where it is and why."""
    where = f"at ({w[0]:.2f}, {w[1]:.2f}, {w[2]:.2f}) cm, {100 * u:.1f}% of the way along the line"
    if why is None:
        try:
            inverse_kinematics(w, robot, elbow)
        except Unreachable as exc:
            return Unreachable(exc.status, f"straight line refused {where}: {exc}", exc.limit)
        why = Status(status).name.lower()  # pragma: no cover - the batch and the scalar agree
    return Unreachable(Status(status), f"straight line refused {where}: {why}")


def _singularity_name(q: np.ndarray, robot: RobotSpec) -> str:
    """Which singularity q is near, from the task-space direction the arm can hardly move in:
    across the arm's plane is the tip near the base axis; within it, the elbow near straight
    or folded (the two kinds that make the task Jacobian lose rank)."""
    u, _, _ = np.linalg.svd(task_jacobian(q, robot, characteristic_length(robot)))
    weak = u[:, -1]
    frames = link_frames(q, robot)
    across = frames[0, :3, 2]  # z1, the shoulder's axis: normal to the arm's plane
    tip = frames[-1, :3, 3]
    if abs(weak[:3] @ across) > 0.5:
        return f"the tip is {np.hypot(tip[0], tip[1]):.2f} cm from the base axis (base_axis)"
    bend = float(np.degrees(abs(np.angle(np.exp(1j * q[2])))))
    if bend < 90:
        return f"the elbow is {bend:.1f} deg from straight (elbow_stretched)"
    return f"the elbow is {180 - bend:.1f} deg from folded (elbow_folded)"


def _tip_and_approach(q: np.ndarray, robot: RobotSpec,
                      chain: RhinoChain | None) -> tuple[np.ndarray, np.ndarray]:
    """Tip (cm) and approach (unit) of q (..., n): the closed form where the chain allows."""
    if chain is not None:
        return chain.tip_and_approach(q)
    pose = tool_pose(q, robot)
    return pose[..., :3, 3], pose[..., :3, 2]


def _sigma(q: np.ndarray, robot: RobotSpec, chain: RhinoChain | None) -> np.ndarray:
    """smallest_singular_value of the task Jacobian (cm/rad), in closed form where it can be."""
    return smallest_singular_value(q, robot) if chain is None else chain.smallest_singular_value(q)


def _first(mask: np.ndarray) -> np.ndarray:
    """Per row, the first True column, or the row length where there is none."""
    return np.where(mask.any(axis=1), mask.argmax(axis=1), mask.shape[1])


def _screen(ends: _Ends, lines: np.ndarray, robot: RobotSpec, elbow: str, u: np.ndarray,
            threshold: float,
            chain: RhinoChain | None) -> tuple[dict[int, Unreachable], np.ndarray]:
    """Screen lines at fractions u: ({line: refusal} for the refused, sigma_min per line)."""
    count, n = len(lines), len(u)
    if not count:
        return {}, np.zeros(0)
    w = ends.configurations(np.repeat(lines, n), np.tile(u, count))
    q, status = inverse_kinematics_batch(w, robot, elbow)
    ok = (status == Status.OK).reshape(count, n)
    q = np.where(ok.reshape(-1, 1), q, robot.q_home)
    sigma = np.where(ok, _sigma(q, robot, chain).reshape(count, n), np.inf)
    q = q.reshape(count, n, -1)
    w = w.reshape(count, n, 6)
    azimuth = np.arctan2(w[..., 1], w[..., 0])
    facing = np.abs(np.angle(np.exp(1j * (q[..., 0] - azimuth)))) < np.pi / 2
    both = ok[:, 1:] & ok[:, :-1]
    flip = np.zeros_like(ok)
    flip[:, 1:] = both & (facing[:, 1:] != facing[:, :-1])
    jump = np.zeros_like(ok)
    jump[:, 1:] = both & (np.abs(np.diff(q, axis=1)).max(axis=2) > JUMP)
    firsts = np.stack([_first(~ok), _first(sigma < threshold), _first(flip), _first(jump)])
    refusals: dict[int, Unreachable] = {}
    for row in np.flatnonzero(firsts.min(axis=0) < n):
        kind = int(np.argmin(firsts[:, row]))
        index = int(firsts[kind, row])
        at, where = w[row, index], float(u[index])
        if kind == 0:
            refusal = _refuse(int(status.reshape(count, n)[row, index]), at, where, robot, elbow)
        elif kind == 1:
            refusal = _refuse(Status.SINGULAR, at, where, robot, elbow,
                              f"it comes within {threshold:g} cm/rad of a singularity (smallest "
                              f"singular value of the task Jacobian {sigma[row, index]:.3f} "
                              f"cm/rad): {_singularity_name(q[row, index], robot)}")
        elif kind == 2:
            refusal = _refuse(Status.SINGULAR, at, where, robot, elbow,
                              "the base would have to turn half a turn: the tip passes over "
                              "the base axis (base_axis)")
        else:
            refusal = _refuse(Status.SINGULAR, at, where, robot, elbow,
                              "the inverse-kinematics branch flips between neighbouring points "
                              f"(a joint jumps "
                              f"{np.abs(q[row, index] - q[row, index - 1]).max():.2f} rad)")
        refusals[int(lines[row])] = refusal
    return refusals, sigma.min(axis=1)


def _interval_samples(qa: np.ndarray, qb: np.ndarray, samples: int) -> np.ndarray:
    """Joint-linear points inside each interval, (intervals, samples, n)."""
    s = np.arange(1, samples + 1) / (samples + 1)
    return qa[:, None, :] + s[None, :, None] * (qb - qa)[:, None, :]


def _deviation(line: np.ndarray, qa: np.ndarray, qb: np.ndarray, ends: _Ends, robot: RobotSpec,
               samples: int, chain: RhinoChain | None) -> np.ndarray:
    """Per interval, the worst sampled distance (cm) of the joint-linear path's tip from its
    line."""
    q = _interval_samples(qa, qb, samples)
    tip = chain.tip(q) if chain is not None else tool_pose(q, robot)[..., :3, 3]
    return distance_to_segments(tip, ends.p0[line][:, None, :],
                                 ends.p1[line][:, None, :]).max(axis=1)


def _approach_deviation(line: np.ndarray, qa: np.ndarray, qb: np.ndarray, ua: np.ndarray,
                        ub: np.ndarray, ends: _Ends, robot: RobotSpec, samples: int,
                        chain: RhinoChain | None) -> np.ndarray:
    """Per interval, the worst angle (rad) between the path's approach and the planned one."""
    q = _interval_samples(qa, qb, samples)
    _, approach = _tip_and_approach(q, robot, chain)
    s = np.arange(1, samples + 1) / (samples + 1)
    u = (ua[:, None] + s[None, :] * (ub - ua)[:, None]).reshape(-1)
    planned = ends.configurations(np.repeat(line, samples), u)[:, 3:].reshape(q.shape[:2] + (3,))
    planned /= np.linalg.norm(planned, axis=-1, keepdims=True)
    cosine = np.clip(np.einsum("...k,...k->...", approach, planned), -1.0, 1.0)
    return np.arccos(cosine).max(axis=1)


def _count_resolution(q: np.ndarray, direction: np.ndarray, robot: RobotSpec) -> np.ndarray:
    """How far (cm) half a count of the worst single motor moves the tip across the line, at
    each q (m, n), the line's unit direction (m, 3) beside it: (m,)."""
    if not robot.motors:
        return np.zeros(len(q))
    per_count = np.array([m.rad_per_count for m in robot.motors])
    move = motor_jacobian(q, robot) * (per_count / 2)  # (m, 3, n): cm per half count
    along = np.einsum("mk,mkn->mn", direction, move)
    across = move - direction[:, :, None] * along[:, None, :]
    return np.linalg.norm(across, axis=1).max(axis=1)


def plan_straight_lines(w_start, w_end, robot: RobotSpec, tolerance: float = REPEATABILITY, *,
                        path_tolerance: float | None = None, elbow: str | None = None,
                        speed: float = 1.0, tool_speed: float | None = None,
                        singularity_threshold: float = SINGULARITY_THRESHOLD,
                        samples: int = SAMPLES,
                        max_knots: int = MAX_KNOTS) -> list[StraightLine | Exception]:
    """straight_line for many lines at once, w_start and w_end (L, 6): one plan or one refusal
    (the exception straight_line would raise) per line. Every step is one batch over all the
    lines still in play: that is what makes planning fast."""
    w0 = np.atleast_2d(np.asarray(w_start, dtype=float))
    w1 = np.atleast_2d(np.asarray(w_end, dtype=float))
    if w0.shape != w1.shape or w0.ndim != 2 or w0.shape[1] != 6:
        raise ValueError(f"w_start and w_end must be (L, 6) tool configurations, "
                         f"got {w0.shape} and {w1.shape}")
    if not np.all(np.isfinite(w0)) or not np.all(np.isfinite(w1)):
        raise ValueError("w_start and w_end must be finite")
    if not tolerance > 0:
        raise ValueError(f"tolerance must be positive (cm), got {tolerance}")
    path_tolerance = PATH_SHARE * tolerance if path_tolerance is None else float(path_tolerance)
    if not 0 < path_tolerance <= tolerance:
        raise ValueError(f"path_tolerance must be in (0, tolerance], got {path_tolerance}")
    if elbow not in (None, "up", "down"):
        raise ValueError(f"elbow must be 'up', 'down' or None, got {elbow!r}")
    chain = RhinoChain.of(robot)
    count = len(w0)
    out: list = [None] * count
    dead = np.zeros(count, dtype=bool)

    def refuse(line: int, refusal: Exception) -> None:
        if not dead[line]:
            out[line], dead[line] = refusal, True

    pitch, roll, across = approach_angles(np.stack([w0, w1], axis=1))  # (L, 2)
    undefined = ~np.isfinite(pitch) | ~np.isfinite(roll) | ~(np.abs(across) <= ORIENTATION_TOL)
    for line in np.flatnonzero(undefined.any(axis=1)):
        end = 0 if undefined[line, 0] else 1
        w = (w0, w1)[end][line]
        _, status = inverse_kinematics_batch(w, robot, elbow or "up")
        if np.isfinite(pitch[line, end]) and np.isfinite(roll[line, end]):
            status = Status.ORIENTATION  # the approach leaves the arm's plane
        refuse(line, _refuse(int(status) or Status.SINGULAR, w, float(end), robot, elbow or "up",
                             None if int(status) else "the tip is on the base axis (base_axis)"))
    pitch, roll = np.nan_to_num(pitch), np.nan_to_num(roll)
    ends = _Ends(w0[:, :3], w1[:, :3], pitch[:, 0],
                 pitch[:, 0] + np.angle(np.exp(1j * (pitch[:, 1] - pitch[:, 0]))),  # short way
                 roll[:, 0], roll[:, 1])
    length = np.linalg.norm(ends.p1 - ends.p0, axis=1)

    # 1. the screen, on the elbow-up branch, then elbow down for the lines up refused
    live = np.flatnonzero(~dead)
    u_screen = np.linspace(0.0, 1.0, max(SCREEN_MIN, int(np.ceil(
        length[live].max(initial=0.0) / SCREEN_SPACING)) + 1))
    branch = np.full(count, elbow or "up", dtype=object)
    sigma_min = np.zeros(count)
    refused, sigma = _screen(ends, live, robot, elbow or "up", u_screen, singularity_threshold,
                             chain)
    sigma_min[live] = sigma
    if elbow is None and refused:
        retry = np.array(sorted(refused), dtype=np.int64)
        again, sigma = _screen(ends, retry, robot, "down", u_screen, singularity_threshold, chain)
        rescued = np.array([line not in again for line in retry], dtype=bool)
        branch[retry[rescued]] = "down"
        sigma_min[retry[rescued]] = sigma[rescued]
        for line in retry[rescued]:
            del refused[int(line)]
    for line, refusal in refused.items():
        refuse(line, refusal)
    live = np.flatnonzero(~dead)

    # 2. knots by bisection, every interval of every line in one batch per round
    n = len(robot.dh)
    q_start, q_end = np.zeros((count, n)), np.zeros((count, n))
    for name in ("up", "down"):
        group = live[branch[live] == name]
        if len(group):
            both = ends.configurations(np.repeat(group, 2), np.tile([0.0, 1.0], len(group)))
            q, _ = inverse_kinematics_batch(both, robot, name)
            q_start[group], q_end[group] = q[0::2], q[1::2]
    knots_line, knots_u, knots_q = [live, live], [np.zeros(len(live)), np.ones(len(live))], \
        [q_start[live], q_end[live]]
    worst, worst_angle = np.zeros(count), np.zeros(count)
    knot_count = np.full(count, 2)
    line, ua, ub = live, np.zeros(len(live)), np.ones(len(live))
    qa, qb = q_start[live], q_end[live]
    budget = PLAN_MARGIN * path_tolerance
    while len(line):
        deviation = _deviation(line, qa, qb, ends, robot, samples, chain)
        bad = deviation > budget
        np.maximum.at(worst, line[~bad], deviation[~bad])
        if not bad.any():
            break
        for j in np.flatnonzero(bad & ((ub - ua) * np.maximum(length[line], 1.0) < MIN_INTERVAL)):
            w = ends.configurations(line[j:j + 1], ua[j:j + 1])[0]
            refuse(line[j], _refuse(Status.SINGULAR, w, float(ua[j]), robot, branch[line[j]],
                                    f"the joint path tears here (knots {MIN_INTERVAL:g} cm "
                                    f"apart still deviate {deviation[j]:.3f} cm)"))
        np.add.at(knot_count, line[bad], 1)
        for k in np.unique(line[bad & (knot_count[line] > max_knots)]):
            refuse(k, ValueError(f"the line needs more than {max_knots} knots to stay within "
                                 f"{path_tolerance} cm"))
        bad &= ~dead[line]
        line, ua, ub, qa, qb = line[bad], ua[bad], ub[bad], qa[bad], qb[bad]
        mid = 0.5 * (ua + ub)
        w_mid = ends.configurations(line, mid)
        q_mid = np.zeros((len(line), n))
        status = np.zeros(len(line), dtype=np.int64)
        for name in ("up", "down"):
            pick = branch[line] == name
            if pick.any():
                q_mid[pick], status[pick] = inverse_kinematics_batch(w_mid[pick], robot, name)
        for j in np.flatnonzero(status != Status.OK):
            refuse(line[j], _refuse(int(status[j]), w_mid[j], float(mid[j]), robot,
                                    branch[line[j]]))
        keep = ~dead[line]
        line, ua, ub, qa, qb = line[keep], ua[keep], ub[keep], qa[keep], qb[keep]
        mid, q_mid = mid[keep], q_mid[keep]
        knots_line.append(line)
        knots_u.append(mid)
        knots_q.append(q_mid)
        line = np.concatenate([line, line])
        ua, ub = np.concatenate([ua, mid]), np.concatenate([mid, ub])
        qa, qb = np.concatenate([qa, q_mid]), np.concatenate([q_mid, qb])

    # 3. each line's knots in order, and its clock (all lines' knots in one sorted array)
    all_line = np.concatenate(knots_line)
    all_u = np.concatenate(knots_u)
    all_q = np.concatenate(knots_q)
    order = np.lexsort((all_u, all_line))
    all_line, all_u, all_q = all_line[order], all_u[order], all_q[order]
    all_w = ends.configurations(all_line, all_u)
    same = all_line[1:] == all_line[:-1]
    first, second = np.flatnonzero(same), np.flatnonzero(same) + 1
    angle = _approach_deviation(all_line[first], all_q[first], all_q[second], all_u[first],
                                all_u[second], ends, robot, APPROACH_SAMPLES, chain)
    np.maximum.at(worst_angle, all_line[first], angle)
    direction = (ends.p1 - ends.p0) / np.maximum(length, 1e-300)[:, None]
    resolution = _count_resolution(all_q, direction[all_line], robot)
    slopes = (np.abs(np.diff(all_q, axis=0) @ robot.coupling.T) / np.maximum(
        np.diff(all_u), 1e-300)[:, None]) / (speed * motor_speed_limits(robot))
    demand = np.where(same, slopes.max(axis=1), 0.0)  # 1/s per unit u'
    starts = np.searchsorted(all_line, np.arange(count + 1))
    for k in np.flatnonzero(~dead):
        a, b = starts[k], starts[k + 1]
        need = float(demand[a:b - 1].max(initial=0.0))  # the least T per unit of peak u'
        if tool_speed is not None:
            need = max(need, length[k] / tool_speed)
        duration = max(QUINTIC_PEAK_RATE * need, MIN_DURATION)
        out[k] = StraightLine(LinePath(tuple(ends.p0[k]), tuple(ends.p1[k])), all_u[a:b],
                              all_q[a:b], all_w[a:b], float(worst[k]), float(worst_angle[k]),
                              float(tolerance), path_tolerance, str(branch[k]),
                              float(sigma_min[k]), float(resolution[a:b].max()),
                              _time_law(duration), robot)
    return out


def _time_law(duration: float) -> Polynomial:
    """u(t): the rest-to-rest quintic from 0 to 1 in `duration` s (coefficients written out,
    as quintic(0, 1, T) gives them: 10 t^3/T^3 - 15 t^4/T^4 + 6 t^5/T^5)."""
    T = duration
    return Polynomial(np.array([[0.0], [0.0], [0.0], [10 / T**3], [-15 / T**4], [6 / T**5]]), T)


def straight_line(w_start, w_end, robot: RobotSpec, tolerance: float = REPEATABILITY, *,
                  path_tolerance: float | None = None, elbow: str | None = None,
                  speed: float = 1.0, tool_speed: float | None = None,
                  singularity_threshold: float = SINGULARITY_THRESHOLD,
                  samples: int = SAMPLES, max_knots: int = MAX_KNOTS) -> StraightLine:
    """Plan the tip along the straight segment from w_start to w_end (tool configurations, (6,)).

    tolerance (cm, default the Rhino's repeatability): what the tip, executed
    count by count (rhino_gym.trajectory.schedule), may deviate from the
    segment. The joint path gets path_tolerance of it (default half): its
    tip stays that close to the segment between knots; the rest is for the
    counts, whose rounding moves the tip by up to half a count of the base
    motor, 0.1 cm at 50 cm from the base axis (count_resolution says how much
    on this line).
    elbow: "up" / "down", or None for elbow up unless only elbow down makes
    the whole line. speed: the fraction of each motor's max_speed the most
    demanding interval may use; tool_speed (cm/s) caps u' times the length
    as well. Raises Unreachable (its status and message say why and where)
    for a line that leaves the envelope or a motor's range (OUT_OF_REACH,
    JOINT_LIMIT), that a five-axis arm cannot point along (ORIENTATION,
    BAD_ROLL), or that comes near a singularity or changes branch (SINGULAR).
    """
    w0 = np.asarray(w_start, dtype=float)
    w1 = np.asarray(w_end, dtype=float)
    if w0.shape != (6,) or w1.shape != (6,):
        raise ValueError("w_start and w_end must be tool-configuration 6-vectors")
    plan = plan_straight_lines(w0[None], w1[None], robot, tolerance,
                               path_tolerance=path_tolerance, elbow=elbow, speed=speed,
                               tool_speed=tool_speed, singularity_threshold=singularity_threshold,
                               samples=samples, max_knots=max_knots)[0]
    if isinstance(plan, Exception):
        raise plan
    return plan
