"""Pick's scene: the workcell with its gravity feeder, and the three targets a seed draws.

The feeder's chute and its queue of blocks are built by the World from the
workcell file (`rhino_gym/workcells/pick.toml`); this module picks that cell,
checks the feeder is one a five-axis arm can serve, and draws the targets.
The grader's job text (projects/pick/checker.py) draws the same targets from
the same seed.
"""
from __future__ import annotations

import math

import numpy as np

from rhino_gym.kinematics import Status, inverse_kinematics_batch
from rhino_gym.robots import RobotSpec
from rhino_gym.sim import Rig
from rhino_gym.workcells import Feeder, WorkcellSpec, load_workcell

WORKCELL = "pick"
ARRANGEMENTS = ("row", "stack")
RADIAL_TOL = 1.0  # degrees between the feeder's heading and the radial line
TARGET_RADIUS = (22.0, 32.0)  # cm from the base axis of a row's or a stack's centre
TARGET_ANGLE = (5.0, 45.0)  # degrees round the base, on the side away from the chute
ROW_SPACING = (4.5, 6.0)  # cm between the centres of neighbours in a row
REACH_MARGIN = np.radians(4.0)  # motor angles this far inside their limits at each target
APPROACH = 5.0  # cm above a place point: the set-down point the reachability check tries

Target = tuple[float, float, float, float]  # x, y, z of the block's centre (cm), yaw (degrees)


def feeder_of(workcell: WorkcellSpec) -> Feeder:
    """The workcell's first feeder, or a clear error."""
    if not workcell.feeders:
        raise ValueError(f"Pick-v0 needs a workcell with a [[feeders]] entry; {workcell.path} "
                         "has none (the shipped one is workcell=\"pick\")")
    return workcell.feeders[0]


def check_radial(feeder: Feeder) -> None:
    """A five-axis arm can approach along the chute floor's normal only if the chute lies in a
    vertical plane through the base axis: the heading must be radial."""
    x, y = feeder.pick_point
    radial = math.degrees(math.atan2(y, x))
    off = (math.degrees(feeder.heading) - radial) % 180.0
    off = min(off, 180.0 - off)
    if off > RADIAL_TOL:
        raise ValueError(f"feeder {feeder.name!r}: its heading is {off:.2f} degrees off the radial "
                         f"line through its pick point ({radial:.2f} or {radial + 180:.2f} "
                         "degrees): a five-axis arm could not point its tool along the chute "
                         "floor's normal")


def pick_feeder(rig: Rig) -> Feeder:
    """The Rig's feeder, checked. On the shipped "default" workcell, which has none, the Rig
    is moved to the pick workcell first (the serial line and the grader make the default)."""
    if not rig.workcell.feeders and rig.workcell.name == "default":
        rig.use_workcell(load_workcell(WORKCELL))
    feeder = feeder_of(rig.workcell)
    check_radial(feeder)
    return feeder


def reachable_with_motor_margin(points: np.ndarray, robot: RobotSpec,
                                margin: float = REACH_MARGIN) -> bool:
    """Every tool-tip point (N x 3, cm) reachable with the tool straight down, roll at home,
    elbow up, every motor `margin` rad inside its limits."""
    roll = math.exp(robot.q_home[4] / math.pi)
    w = np.concatenate([points, np.tile([0.0, 0.0, -roll], (len(points), 1))], axis=1)
    q, status = inverse_kinematics_batch(w, robot, "up")
    phi = q @ robot.coupling.T
    low = np.array([m.limits[0] for m in robot.motors]) + margin
    high = np.array([m.limits[1] for m in robot.motors]) - margin
    return bool((status == Status.OK).all() and ((phi >= low) & (phi <= high)).all())


def random_targets(rng: np.random.Generator, robot: RobotSpec, block: tuple[float, float, float],
                   arrangement: str | None = None) -> tuple[str, list[Target]]:
    """(arrangement, three targets (x, y, z, yaw degrees)) drawn from the seeded generator:
    inside the reach with the tool down at the place and set-down points, on the table's side
    away from the chute, in the order they are to be filled."""
    chosen = arrangement or ARRANGEMENTS[int(rng.integers(2))]
    sx, sy, sz = block
    while True:
        radius, angle = rng.uniform(*TARGET_RADIUS), math.radians(rng.uniform(*TARGET_ANGLE))
        centre = np.array([radius * math.cos(angle), radius * math.sin(angle)])
        if chosen == "row":
            direction = rng.uniform(0.0, math.pi)
            spacing = rng.uniform(*ROW_SPACING)
            step = spacing * np.array([math.cos(direction), math.sin(direction)])
            spots = [centre + k * step for k in (-1, 0, 1)]
            heights = [sz / 2] * 3
            yaw = math.degrees(direction)
        else:
            spots = [centre] * 3
            heights = [sz / 2 + k * sz for k in range(3)]
            yaw = rng.uniform(0.0, 180.0)
        yaw = (yaw + 45.0) % 90.0 - 45.0 if sx == sy else (yaw + 90.0) % 180.0 - 90.0
        points = np.array([[*s, h] for s, h in zip(spots, heights)])
        radii = np.hypot(points[:, 0], points[:, 1])
        if radii.min() < TARGET_RADIUS[0] - 3.0 or radii.max() > TARGET_RADIUS[1] + 4.0:
            continue
        tips = np.concatenate([points, points + [0.0, 0.0, APPROACH]])
        if reachable_with_motor_margin(tips, robot):
            return chosen, [(float(x), float(y), float(z), float(yaw)) for x, y, z in points]
