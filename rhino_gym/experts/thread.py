"""Thread's expert: the judge's planned route, leg after leg, each a straight line of the tool tip.

Which leg it is on follows from the state now, not from a memory of the legs
done (so a DAgger labeller may ask it anywhere): with the rod still in the
opening last threaded (`tracker.next`, which the observation's progress shows),
back out along its axis; on the next opening's axis at or past its standoff
point, the tool along the axis, in; anywhere else, the transit from the last
standoff point (or the start) to the next one.

The route is the one every seed's board was drawn to keep comfortable and
1 cm clear of every frame (rhino_gym.envs.thread.route: Board.route): from the
start to the first opening's standoff point (the rod's tip STANDOFF cm before
its plane, the tool along its axis), in along the axis until the rod's tip is
DEPTH cm past the plane, back out the same line, on to the next standoff. On
each leg the tool's pitch (q2 + q3 + q4) goes linearly with the distance, the
roll is held at home, as the planner checked them (chapter 5.4's straight-line
motion, as projects/thread/reference/solution.py moves over the serial line).

Through the tool action (resolved-motion rate control), each step aims at a
carrot on the leg: the tip's projection onto the leg plus one control
period's travel at the leg's speed (no more than the pitch may turn in a
period), and the velocity is deadbeat on it, (carrot - tip) / period, so any
drift off the line is made up within the next step. The pitch and roll rates
are deadbeat on the carrot's pitch and the home roll the same way; the roll
rate also carries the spin about the approach that turning the base gives
the tool (the tool action's roll is that spin, not q5's rate), so the roll
stays where the planner checked the fingers and palm clear.
"""
from __future__ import annotations

from dataclasses import dataclass

import gymnasium
import numpy as np

from rhino_gym.envs.thread.geometry import Opening
from rhino_gym.envs.tool_action import APPROACH_RATE, TOOL_AXES, TOOL_SPEED
from rhino_gym.experts.base import Expert
from rhino_gym.experts.motion import joint_angles

TRANSIT_SPEED = 8.0  # cm/s of the tip between standoff points
THREAD_SPEED = 5.0  # cm/s along an opening's axis, in and out
PITCH_SHARE = 0.8  # of APPROACH_RATE, the most the carrot's pitch asks
NEAR = 0.1  # cm short of a standoff point that counts as at it
# The legs' captures are wide: a leg's carrot corrects the offset from its line, so a tip
# pushed off the line (a clone's error) is brought back to it, not sent on another leg.
ON_AXIS = 2.0  # cm off the next opening's axis, at or past its standoff point: threading in
ON_PITCH = 0.15  # rad of the tool's pitch from the axis's, threading in
BACKED_OUT = 2.0  # cm along the last opening's axis from its standoff: backed out enough
IN_CHANNEL = 2.0  # cm off its axis, past that: still on the way back out


@dataclass(frozen=True)
class Line:
    """A straight leg of the tip, start to end, the pitch from pitch0 to pitch1;
    `opening` is the index it threads (None for a transit or a way back out)."""

    start: np.ndarray
    end: np.ndarray
    pitch0: float
    pitch1: float
    speed: float
    opening: int | None = None

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.end - self.start))

    def at(self, s: float) -> tuple[np.ndarray, float]:
        """The point and pitch `s` cm along the leg."""
        fraction = 0.0 if self.length == 0 else min(1.0, max(0.0, s / self.length))
        return (self.start + fraction * (self.end - self.start),
                self.pitch0 + fraction * (self.pitch1 - self.pitch0))

    def project(self, point: np.ndarray) -> float:
        """cm along the leg of the point's foot on it."""
        if self.length == 0:
            return 0.0
        return float((point - self.start) @ (self.end - self.start)) / self.length


class ThreadExpert(Expert):
    """Follows the leg the state says it is on; once every opening is threaded it holds still."""

    def act(self, env: gymnasium.Env) -> np.ndarray:
        unwrapped = env.unwrapped
        judge, robot, period = unwrapped.judge, unwrapped.robot, unwrapped.control_period
        pose = unwrapped.rig.world.tool_pose()
        tip = pose[:3, 3]
        q = joint_angles(env)
        pitch = float(q[1] + q[2] + q[3])
        line = leg_now(judge, robot, tip, pitch)
        turn = abs(line.pitch1 - line.pitch0)
        step = line.speed * period
        if turn > 0:  # the pitch turns with the distance: no faster than it may turn
            step = min(step, PITCH_SHARE * APPROACH_RATE * period * line.length / turn)
        target, target_pitch = line.at(line.project(tip) + step)
        full = np.zeros(len(TOOL_AXES))
        full[:3] = (target - tip) / period / TOOL_SPEED
        full[3] = (target_pitch - pitch) / period / APPROACH_RATE
        # Turning the base spins the tool about its approach by q1' (z0 . approach): fed
        # forward (q1' from the tip's velocity about the base axis), so the roll stays put.
        x, y = tip[:2]
        base_rate = (x * full[1] - y * full[0]) * TOOL_SPEED / (x * x + y * y)
        full[4] = (base_rate * pose[2, 2] + (robot.q_home[4] - q[4]) / period) / APPROACH_RATE
        full = np.clip(full, -1.0, 1.0)
        return full[[TOOL_AXES.index(a) for a in unwrapped._tool.axes]].astype(np.float32)


def on_axis(opening: Opening, tip: np.ndarray) -> tuple[float, float]:
    """(cm along the opening's axis from its standoff point, cm off the axis) of the tool tip."""
    standoff, axis = opening.standoff(), opening.a
    along = float((tip - standoff) @ axis)
    return along, float(np.linalg.norm(tip - standoff - along * axis))


def leg_now(judge, robot, tip: np.ndarray, pitch: float) -> Line:
    """The leg of Board.route the tool tip is on, from the tip and the progress alone."""
    openings, n = judge.board.openings, judge.tracker.next
    if n > 0:
        last = openings[n - 1]
        along, off = on_axis(last, tip)
        if along > BACKED_OUT and off < IN_CHANNEL:  # the rod still in it: back out
            return Line(last.deep(), last.standoff(), last.pitch, last.pitch, THREAD_SPEED)
    if n >= len(openings):
        return Line(tip, tip, pitch, pitch, THREAD_SPEED)  # done: hold still
    opening = openings[n]
    along, off = on_axis(opening, tip)
    if along >= -NEAR and off <= ON_AXIS and abs(pitch - opening.pitch) <= ON_PITCH:
        return Line(opening.standoff(), opening.deep(), opening.pitch, opening.pitch,
                    THREAD_SPEED, n)
    here, here_pitch = judge.board.transit_start(n, robot)
    return Line(here, opening.standoff(), here_pitch, opening.pitch, TRANSIT_SPEED)
