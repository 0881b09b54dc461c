"""One VPick seed's draw: the blocks laid out clear of each other and of the arm's strip in
the picture, the named block, the target, and the camera (the task and the VPICK job share it)."""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from rhino_gym.envs.vpick.jitter import MISS, knocked, nominal_miss
from rhino_gym.envs.vpick.workcell import PICKABLE, is_mark
from rhino_gym.kinematics import reachable
from rhino_gym.robots import RobotSpec
from rhino_gym.workcells import Block, Camera, WorkcellSpec

RADIUS = (20.0, 38.0)  # cm of a block's centre (and the target) from the base axis
ANGLE = math.radians(60.0)  # ... and at most this far round from +x
CLEARANCE = 3.5  # cm between bounding circles: room for a finger beside a block
ARM_STRIP = (26.0, 6.0)  # the arm at home hides the table where x < 26 and |y| < 6 (cm)
TARGET_MOVE = 8.0  # cm: the target at least this far from the named block's start
REACH_HEIGHTS = (0.3, 15.0)  # cm: tool-tip heights the arm must reach, tool down, at each place


@dataclass(frozen=True)
class Episode:
    """What a seed draws: the blocks' poses, the named block, the target, the camera."""

    blocks: tuple[Block, ...]  # every block of the workcell, marks where MARKS put them
    block: str
    target: tuple[float, float]
    camera: Camera  # where the camera really is this episode

    def size(self, name: str) -> tuple[float, float, float]:
        return next(b.size for b in self.blocks if b.name == name)


def _circle(block: Block) -> float:
    return math.hypot(block.size[0], block.size[1]) / 2


def _in_arm_strip(x: float, y: float, radius: float) -> bool:
    """Whether a circle reaches into the strip the arm at home covers in the picture."""
    far, half = ARM_STRIP
    dx, dy = max(0.0, x - far), max(0.0, abs(y) - half)
    return math.hypot(dx, dy) < radius


def reachable_down_low_and_high(points: list[tuple[float, float]], robot: RobotSpec) -> bool:
    """Whether the tool can point straight down over every (x, y) point at each of
    REACH_HEIGHTS, roll at home, elbow up: the inverse kinematics' own reach, no motor margin
    (Pick's targets keep one: rhino_gym.envs.pick.scene.reachable_with_motor_margin)."""
    roll = math.exp(robot.q_home[4] / math.pi)
    w = np.array([[x, y, z, 0.0, 0.0, -roll] for x, y in points for z in REACH_HEIGHTS])
    return bool(reachable(w, robot).all())


def _place(rng: np.random.Generator) -> tuple[float, float]:
    """A point of the region blocks and targets are drawn from, uniform over its area."""
    radius = math.sqrt(rng.uniform(RADIUS[0] ** 2, RADIUS[1] ** 2))
    angle = rng.uniform(-ANGLE, ANGLE)
    return radius * math.cos(angle), radius * math.sin(angle)


def draw_episode(rng: np.random.Generator, workcell: WorkcellSpec, robot: RobotSpec,
                 block: str | None = None, camera_jitter: bool = True) -> Episode:
    """One seed's layout, named block, target and camera (the task and the VPICK job share it)."""
    named = block if block is not None else PICKABLE[int(rng.integers(len(PICKABLE)))]
    movable = [b for b in workcell.blocks if not is_mark(b.name)]
    while True:
        placed: list[Block] = []
        for spec in movable:
            radius = _circle(spec)
            for _ in range(200):
                x, y = _place(rng)
                if _in_arm_strip(x, y, radius + 0.5):
                    continue
                if all(math.hypot(x - o.position[0], y - o.position[1])
                       >= radius + _circle(o) + CLEARANCE for o in placed):
                    break
            else:
                break
            turn = math.pi / 2 if spec.size[0] == spec.size[1] else math.pi
            placed.append(dataclasses.replace(spec, position=(x, y), yaw=float(rng.uniform(0, turn))))
        if len(placed) < len(movable):
            continue
        start = next(b for b in placed if b.name == named)
        radius = _circle(start)
        for _ in range(200):
            tx, ty = _place(rng)
            if math.hypot(tx - start.position[0], ty - start.position[1]) < TARGET_MOVE:
                continue
            if _in_arm_strip(tx, ty, radius + 0.5):  # seen from home once it is there
                continue
            if all(math.hypot(tx - o.position[0], ty - o.position[1]) >= radius + _circle(o) + CLEARANCE
                   for o in placed if o.name != named):
                break
        else:
            continue
        if reachable_down_low_and_high([b.position for b in placed] + [(tx, ty)], robot):
            break
    camera = workcell.camera
    if camera_jitter:
        centre = (*start.position, start.size[2] / 2)
        for _ in range(100):
            camera = knocked(workcell.camera, rng)
            if nominal_miss(workcell.camera, camera, centre) >= MISS:
                break
    marks = tuple(b for b in workcell.blocks if is_mark(b.name))
    return Episode(tuple(placed) + marks, named, (float(tx), float(ty)), camera)
