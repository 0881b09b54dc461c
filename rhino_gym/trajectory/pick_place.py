"""Pick-and-place motion (5.2): the four points, and a trajectory slow near the part, fast between.

A part is picked up at `pick` and put down at `place`, each a tool
configuration w = [p ; exp(q5/pi) r3] (or built from a position, an approach
and a roll by pick_and_place_point). Near the part the tool must move along
its own approach axis, so that the fingers slide straight off and straight
onto it; in between it may go as it likes. So the motion has two more points:

* lift-off: `clearance` cm back up the pick's approach vector from the pick
  (p - clearance r3, the same approach and roll), and
* set-down: the same distance back up the place's approach from the place,

and runs pick -> lift-off -> set-down -> place. Speed variation: the two
segments near the part run at `slow` times the motors' speeds, the one in
between at `fast` (fractions of each motor's max_speed).

Two ways to get there. near_part="joint" (the default): one continuous-path
trajectory through the four points (rhino_gym.trajectory.via: velocity
continuous through lift-off and set-down, each segment time-scaled to its
own speed fraction); over a few cm the joint-space segment stays close to
the approach axis. near_part="straight": the two segments near the part are
straight lines along the approach axis (rhino_gym.trajectory.straight), the
middle one joint-interpolated, each starting and stopping at rest. Units: cm,
rad, s.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from rhino_gym.kinematics.inverse import Status, Unreachable, inverse_kinematics
from rhino_gym.robots import RobotSpec
from rhino_gym.trajectory.piecewise import JointTrajectory, TrajectorySequence
from rhino_gym.trajectory.straight import REPEATABILITY, straight_line, tool_configuration_from
from rhino_gym.trajectory.via import via_point_trajectory

CLEARANCE = 5.0  # cm: the default distance from the part to lift-off and set-down
NEAR_PART = ("joint", "straight")


class PickAndPlacePoints(NamedTuple):
    """The four points, each a tool configuration w (6,), and their joint angles (4, n)."""

    pick: np.ndarray
    lift_off: np.ndarray
    set_down: np.ndarray
    place: np.ndarray
    q: np.ndarray  # (4, n): pick, lift-off, set-down, place

    @property
    def w(self) -> np.ndarray:
        """(4, 6): the points in order."""
        return np.stack([self.pick, self.lift_off, self.set_down, self.place])


def pick_and_place_point(position, approach=(0.0, 0.0, -1.0), roll: float = 0.0) -> np.ndarray:
    """A pick or place tool configuration from a tip position (cm), an approach direction
    (default straight down) and a roll q5 (rad)."""
    return tool_configuration_from(position, approach, roll)


def _backed_off(w: np.ndarray, clearance: float) -> np.ndarray:
    """w moved `clearance` cm back up its own approach vector."""
    approach = w[3:] / np.linalg.norm(w[3:])
    return np.concatenate([w[:3] - clearance * approach, w[3:]])


def pick_and_place_points(pick_pose, place_pose, clearance: float = CLEARANCE,
                          robot: RobotSpec | None = None, elbow: str = "up") -> PickAndPlacePoints:
    """Pick, lift-off, set-down and place for tool configurations pick_pose and place_pose.

    With a robot, each point is solved (inverse kinematics on `elbow`) and an
    unreachable one raises Unreachable naming which point and why; without
    one, q is left empty (0, 0).
    """
    pick = np.asarray(pick_pose, dtype=float)
    place = np.asarray(place_pose, dtype=float)
    if pick.shape != (6,) or place.shape != (6,):
        raise ValueError("pick_pose and place_pose must be tool-configuration 6-vectors "
                         "(use pick_and_place_point to build one)")
    if not clearance >= 0:
        raise ValueError(f"clearance must be a distance >= 0 (cm), got {clearance}")
    for name, w in (("pick", pick), ("place", place)):
        if np.linalg.norm(w[3:]) == 0:
            raise Unreachable(Status.BAD_ROLL, f"the {name} pose has no approach vector")
    points = (pick, _backed_off(pick, clearance), _backed_off(place, clearance), place)
    q = np.zeros((0, 0))
    if robot is not None:
        solved = []
        for name, w in zip(("pick", "lift-off", "set-down", "place"), points):
            try:
                solved.append(inverse_kinematics(w, robot, elbow))
            except Unreachable as exc:
                raise Unreachable(exc.status, f"the {name} point ({w[0]:.2f}, {w[1]:.2f}, "
                                  f"{w[2]:.2f}) cm: {exc}", exc.limit) from None
        q = np.stack(solved)
    return PickAndPlacePoints(*points, q)


def pick_and_place_trajectory(pick_pose, place_pose, clearance: float = CLEARANCE,
                              robot: RobotSpec | None = None, *, slow: float = 0.2,
                              fast: float = 1.0, kind: str = "cubic", near_part: str = "joint",
                              elbow: str = "up", tolerance: float = REPEATABILITY,
                              ) -> JointTrajectory | TrajectorySequence:
    """pick -> lift-off -> set-down -> place, slow (a fraction of motor speed) near the part and
    fast between. Returns a trajectory the schedule can run (rhino_gym.trajectory.schedule).

    near_part="joint": one via-point trajectory of `kind` (cubic or quintic)
    through the four points. near_part="straight": straight lines (within
    `tolerance` cm) for the two segments near the part, a `kind` segment
    between, run one after the other.
    """
    if robot is None:
        raise ValueError("a pick-and-place trajectory is time-scaled by the robot's motor speeds")
    if near_part not in NEAR_PART:
        raise ValueError(f"near_part must be one of {NEAR_PART}, got {near_part!r}")
    for name, value in (("slow", slow), ("fast", fast)):
        if not 0 < value <= 1:
            raise ValueError(f"{name} must be a fraction of motor speed in (0, 1], got {value}")
    points = pick_and_place_points(pick_pose, place_pose, clearance, robot, elbow)
    if near_part == "joint":
        return via_point_trajectory(points.q, None, kind, robot, speed=[slow, fast, slow])
    up = straight_line(points.pick, points.lift_off, robot, tolerance, elbow=elbow, speed=slow)
    across = via_point_trajectory(points.q[1:3], None, kind, robot, speed=fast)
    down = straight_line(points.set_down, points.place, robot, tolerance, elbow=elbow, speed=slow)
    return TrajectorySequence((up, across, down))
