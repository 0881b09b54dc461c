"""Trajectories (chapter 5 of the book): polynomial joint-space segments and Cartesian paths.

Chapter 5's library: continuous-path motion through via points (5.3,
`via_point_trajectory`), pick-and-place points and speed variation (5.2,
`pick_and_place_points`, `pick_and_place_trajectory`), straight-line motion
within a tolerance (5.4, `straight_line`), and any of them as relative moves
on the Mark III (`schedule`, `run_schedule`). Chapter 7's torque project
tracks its quintic; chapter 6's RATE follows its lines and circles. Pure
library code (docs/trajectory.md).
"""
from rhino_gym.trajectory.paths import CirclePath, LinePath, Path, parse_path
from rhino_gym.trajectory.pick_place import (
    CLEARANCE,
    PickAndPlacePoints,
    pick_and_place_point,
    pick_and_place_points,
    pick_and_place_trajectory,
)
from rhino_gym.trajectory.piecewise import (
    JointTrajectory,
    Trajectory,
    TrajectorySequence,
    motor_angle_limits,
    motor_speed_limits,
)
from rhino_gym.trajectory.polynomial import Polynomial, cubic, quintic
from rhino_gym.trajectory.schedule import (
    RunReport,
    Schedule,
    run_schedule,
    schedule,
    travel_per_period,
)
from rhino_gym.trajectory.straight import (
    PATH_SHARE,
    REPEATABILITY,
    SINGULARITY_THRESHOLD,
    StraightLine,
    approach_angles,
    plan_straight_lines,
    straight_line,
    tool_configuration_from,
)
from rhino_gym.trajectory.via import via_accelerations, via_point_trajectory, via_velocities

__all__ = [
    "Polynomial", "cubic", "quintic", "LinePath", "CirclePath", "Path", "parse_path",
    "JointTrajectory", "Trajectory", "TrajectorySequence", "motor_speed_limits",
    "motor_angle_limits", "via_point_trajectory", "via_velocities", "via_accelerations",
    "CLEARANCE", "PickAndPlacePoints", "pick_and_place_point", "pick_and_place_points",
    "pick_and_place_trajectory", "PATH_SHARE", "REPEATABILITY", "SINGULARITY_THRESHOLD",
    "StraightLine", "approach_angles", "plan_straight_lines", "straight_line",
    "tool_configuration_from", "Schedule", "RunReport", "schedule", "run_schedule",
    "travel_per_period",
]
