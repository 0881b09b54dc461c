"""A trajectory on the Mark III: relative moves, one per period, streamed into any Line.

The Mark III moves a motor by adding counts to its error counter; its servo
then drives the motor onto the new count within a servo period, if the motor
is fast enough. So a trajectory becomes one move per channel per period:
the counts between where the trajectory is at the start and at the end of the
period. Three rules keep it exact and followable:

* Counts are measured from the trajectory's start (the encoder counts there,
  its start pose rounded to the nearest count). The target of every period
  stays within one count of the exact motion, so the fractional remainder is
  carried, never lost, and the moves add up to the whole motion to within a
  count (rounding="nearest": exactly joint_to_counts(q_end) -
  joint_to_counts(q_start)).
* No period's move is larger than the whole counts the motor can travel in a
  period, floor(max_speed T / rad_per_count), so the servo lands every move
  before the next one arrives: nothing piles up in the error counters, which
  stay far inside their 8 bits (and every move inside MAX_MOVE). A
  trajectory too fast for that is slowed down uniformly (`stretch`), which
  keeps its path and its speed variation. With the servo period (the
  default) that is 98% of the base motor's speed (1.02 counts a period),
  73% of the arm motors' (2.72) and 62% of the roll motor's (1.6).
* rounding="path" (the default) chooses, each period, among the counts just
  below and just above the exact motion of every motor that moves the tip
  (2^4 combinations on the Rhino: the roll motor does not move it), the one
  whose tip (forward kinematics) is nearest the planned path: the line
  itself for a straight line (only the deviation across the line counts),
  else the exact tip; greedily, period by period, among the combinations
  that move no motor further than it travels in a period nor against its
  exact motion (so no motor buzzes a count back and forth). A count of the
  base motor is 0.2 cm of tip at 50 cm reach, so this choice decides much
  of what the tip deviates at the servo rate: on the benchmark's 100 random
  lines it brings the worst from 0.111 cm (each motor rounded on its own)
  to 0.083. rounding="nearest" rounds each motor on its own.

Run the schedule at the servo period for paths that must hold a tolerance:
within a longer period the servo moves each motor at its own speed, not in
step. Units: s, counts.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from rhino_gym.controller.line import Line
from rhino_gym.controller.protocol import MAX_MOVE
from rhino_gym.kinematics.forward import tool_pose
from rhino_gym.kinematics.speed import motor_jacobian
from rhino_gym.robots import RobotSpec
from rhino_gym.trajectory.closed_form import RhinoChain
from rhino_gym.trajectory.straight import distance_to_segments

ROUNDINGS = ("path", "nearest")


class Schedule(list):
    """[(time s, {channel: counts})], one entry per period from time 0: the move to send then.

    Channels with no move that period are left out of its dict. Attributes:
    period (s), stretch (>= 1, the factor the trajectory's clock was slowed
    by), start_counts (the trajectory's start in counts from hard home, per
    motor in axis order), total ({channel: counts}: the sum of every move),
    channels (the motors' channels, axis order).
    """

    period: float
    stretch: float
    start_counts: np.ndarray
    channels: tuple[str, ...]

    @property
    def total(self) -> dict[str, int]:
        sums = {c: 0 for c in self.channels}
        for _, moves in self:
            for channel, counts in moves.items():
                sums[channel] += counts
        return sums

    @property
    def duration(self) -> float:
        """s: when the last move has landed."""
        return len(self) * self.period


def _round_half_away(x: np.ndarray) -> np.ndarray:
    return np.sign(x) * np.floor(np.abs(x) + 0.5)


def travel_per_period(robot: RobotSpec, period: float) -> np.ndarray:
    """The whole counts each motor can move in one period at its max_speed, (n,) int."""
    exact = np.array([m.max_speed * period / m.rad_per_count for m in robot.motors])
    return np.minimum(np.floor(exact + 1e-9), MAX_MOVE).astype(np.int64)


def _exact_counts(trajectory, robot: RobotSpec, period: float, stretch: float) -> np.ndarray:
    """Counts from hard home (float) of the trajectory at every period boundary, (N + 1, n)."""
    steps = max(1, math.ceil(trajectory.duration * stretch / period - 1e-9))
    t = np.minimum(np.arange(steps + 1) * period / stretch, trajectory.duration)
    phi = trajectory.position(t) @ robot.coupling.T
    per_count = np.array([m.rad_per_count for m in robot.motors])
    return (phi - robot.phi_home) / per_count


def _tips(q: np.ndarray, robot: RobotSpec, chain: RhinoChain | None) -> np.ndarray:
    return chain.tip(q) if chain is not None else tool_pose(q, robot)[..., :3, 3]


def _path_costs(trajectory, robot: RobotSpec, candidates: np.ndarray,
                exact: np.ndarray) -> np.ndarray:
    """How far (cm) each candidate's tip is from the path: (N + 1, choices)."""
    chain = RhinoChain.of(robot)
    per_count = np.array([m.rad_per_count for m in robot.motors])
    tip = _tips((robot.phi_home + candidates * per_count) @ robot.coupling_inverse.T, robot, chain)
    line = getattr(trajectory, "line", None)
    if line is not None:
        return distance_to_segments(tip, np.asarray(line.start), np.asarray(line.end))
    exact_tip = _tips((robot.phi_home + exact * per_count) @ robot.coupling_inverse.T, robot, chain)
    return np.linalg.norm(tip - exact_tip[:, None, :], axis=-1)


def _choose(exact: np.ndarray, cap: np.ndarray, costs: np.ndarray,
            candidates: np.ndarray) -> np.ndarray:
    """Greedy, period by period: the cheapest candidate that moves no motor further than it
    travels in a period, nor against its exact motion (so the arm never buzzes a count back
    and forth). One always qualifies while |exact step| <= cap: for a motor moving forward
    the ceiling is never behind the last count, and when it is a count too far the floor is
    not."""
    chosen = np.empty_like(exact, dtype=np.int64)
    chosen[0] = _round_half_away(exact[0])
    direction = np.sign(np.diff(exact, axis=0))  # (N, n): -1, 0 or +1
    previous = chosen[0]
    for k in range(1, len(exact)):
        options = candidates[k]
        step = options - previous
        feasible = np.all((np.abs(step) <= cap) & (step * direction[k - 1] >= 0)
                          & ((direction[k - 1] != 0) | (step == 0)), axis=1)
        if not feasible.any():  # pragma: no cover - see above
            raise RuntimeError("no count within the motors' travel: schedule period too short")
        previous = options[int(np.argmin(np.where(feasible, costs[k], np.inf)))]
        chosen[k] = previous
    return chosen


def schedule(trajectory, robot: RobotSpec, period: float | None = None, *,
             rounding: str = "path", stretch: bool = True) -> Schedule:
    """The trajectory as relative moves, one per period (s, default the servo period).

    stretch=False refuses (ValueError) a trajectory too fast to be followed
    count for count, instead of slowing it down.
    """
    if not robot.motors:
        raise ValueError(f"{robot.name} has no Mark III motors to schedule counts for")
    if rounding not in ROUNDINGS:
        raise ValueError(f"rounding must be one of {ROUNDINGS}, got {rounding!r}")
    period = robot.servo.period if period is None else float(period)
    if not period > 0:
        raise ValueError(f"period must be positive, got {period}")
    cap = travel_per_period(robot, period)
    if (cap < 1).any():
        slow = robot.motors[int(np.argmin(cap))].channel
        raise ValueError(f"motor {slow} cannot move a whole count in {period} s: "
                         f"use a longer period")
    factor = 1.0
    for _ in range(20):
        exact = _exact_counts(trajectory, robot, period, factor)
        worst = float((np.abs(np.diff(exact, axis=0)) / cap).max(initial=0.0))
        if worst <= 1.0:
            break
        if not stretch:
            raise ValueError(f"the trajectory needs {worst:.3f} times what the motors travel in a "
                             f"{period} s period: slow it down, or let schedule stretch it")
        factor *= worst * 1.001  # a hair over: the samples move as the clock stretches
    else:  # pragma: no cover - the step shrinks as 1/factor, so this converges at once
        raise RuntimeError("could not slow the trajectory within the motors' travel")

    if rounding == "nearest":
        target = _round_half_away(exact).astype(np.int64)
    else:
        # the motors that move the tip choose among floor and ceil; the others round
        q_all = trajectory.position(np.linspace(0.0, trajectory.duration, 9))
        reach = np.abs(motor_jacobian(q_all, robot)).max(axis=(0, 1)) > 1e-9
        free = np.flatnonzero(reach)
        corners = np.array(list(itertools.product((0, 1), repeat=len(free))), dtype=np.int64)
        base = _round_half_away(exact)
        candidates = np.repeat(base[:, None, :], len(corners), axis=1)
        floor = np.floor(exact[:, free])
        candidates[:, :, free] = floor[:, None, :] + corners[None, :, :]
        candidates[:, :, free] = np.minimum(candidates[:, :, free], np.ceil(exact[:, None, free]))
        costs = _path_costs(trajectory, robot, candidates, exact)
        target = _choose(exact, cap, costs, candidates)
    moves = np.diff(target, axis=0)
    channels = tuple(m.channel for m in robot.motors)
    out = Schedule((k * period, {c: int(n) for c, n in zip(channels, row) if n})
                   for k, row in enumerate(moves))
    out.period, out.stretch, out.start_counts, out.channels = period, factor, target[0], channels
    return out


@dataclass(frozen=True)
class RunReport:
    """What streaming a schedule did: entries sent, and how late the line let them go."""

    sent: int  # entries with moves sent
    late: int  # entries sent more than a tenth of a period after their time
    worst_lateness: float  # s
    stopped: bool  # the line's episode ended before the schedule did


def run_schedule(line: Line, plan: Schedule, settle: bool = True) -> RunReport:
    """Send each period's moves at its time on the line's clock.

    A line with time() (a TimedLine: EnvLine, RigLine, RhinoClient) is waited
    on until each entry's time, measured from the call; a line without one is
    taken to spend no time sending and waits one period after each entry.
    settle waits one more period at the end, for the last move to land.
    """
    clock = getattr(line, "time", None)
    timed = callable(clock)
    start = clock() if timed else 0.0
    sent = late = 0
    worst = 0.0
    stopped = False
    for when, moves in plan:
        if getattr(line, "done", False):
            stopped = True
            break
        if timed:
            lag = start + when - clock()
            if lag > 1e-9:
                line.wait(lag)
            elif -lag > 0.1 * plan.period:
                late += 1
                worst = max(worst, -lag)
        if moves:
            line.send("\r".join(f"{channel}{counts:+d}" for channel, counts in moves.items()))
            sent += 1
        if not timed:
            line.wait(plan.period)
    if settle and not stopped:
        if timed:
            lag = start + plan.duration - clock()
            if lag > 1e-9:
                line.wait(lag)
        else:
            line.wait(plan.period)
    return RunReport(sent, late, worst, stopped)
