"""VPickJudge: the seed's episode laid out (blocks, target, knocked camera), the pick watched,
and whether the named block was put on the target with the others left alone (no gymnasium)."""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from rhino_gym.envs.judge import Judge
from rhino_gym.envs.vpick.episode import draw_episode
from rhino_gym.envs.vpick.watch import InAirDropWatch
from rhino_gym.envs.vpick.workcell import DESCRIPTIONS, PICKABLE, vpick_workcell
from rhino_gym.sim import Layout, Rig

PLACE_TOLERANCE = 1.0  # cm (x, y) of the named block's centre from the target
UPRIGHT = 10.0  # degrees of tilt
RESTING = 0.3  # cm: the block's bottom this near the table
DISTURBED = 1.0  # cm another block or a mark may move
CLEAR = 2.0  # cm of the tool tip above the named block's top


def block_yaw(quaternion) -> float:
    """rad: a block's x axis in the table's plane (quaternion x, y, z, w)."""
    x, y, z, w = quaternion
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def tilt_degrees(quaternion: np.ndarray, size: tuple[float, float, float]) -> float:
    """How far a block is from lying as it was laid: the angle from the vertical of the nearest
    of its axes that has the same face across it as its own z axis (any axis of a cube, so a
    cube that rolled onto another face still lies flat; the bar on its side does not)."""
    x, y, z, w = quaternion
    up = (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y))  # R's third row
    bottom = sorted(size[:2])
    angles = [math.degrees(math.acos(min(1.0, abs(up[k])))) for k in range(3)
              if np.allclose(sorted(size[j] for j in range(3) if j != k), bottom)]
    return min(angles)


class VPickJudge(Judge):
    """Pick the named block and put it on the target, the others left alone."""

    goal_threshold = PLACE_TOLERANCE

    def __init__(self, rig: Rig, block: str | None = None, camera_jitter: bool = True) -> None:
        if block is not None and block not in PICKABLE:
            raise ValueError(f"block must be one of {', '.join(PICKABLE)} or None, got {block!r}")
        super().__init__(rig)
        names = {b.name for b in rig.workcell.blocks}
        spec = vpick_workcell(rig.workcell if set(PICKABLE) <= names else "vision")
        if spec is not rig.workcell:
            rig.use_workcell(spec)
        self.workcell = spec
        self.block_choice, self.camera_jitter = block, bool(camera_jitter)
        self.episode = draw_episode(np.random.default_rng(0), spec, rig.robot, block, False)
        self.on_reset()

    # -- the episode ---------------------------------------------------------------------------
    def layout(self, rng: np.random.Generator) -> Layout:
        self.episode = draw_episode(rng, self.workcell, self.rig.robot, self.block_choice,
                                    self.camera_jitter)
        self.rig.world.set_camera(self.episode.camera)
        return Layout(self.rig.robot.q_home.copy(), 0.0, self.episode.blocks)

    def on_reset(self) -> None:
        """The blocks' start (for "undisturbed") and the pick's bookkeeping a checker reads:
        whether the named block was lifted in the fingers, and whether it was dropped."""
        self.start = {b.name: np.array((*b.position, b.size[2] / 2)) for b in self.episode.blocks}
        self.pick = InAirDropWatch()

    @property
    def block(self) -> str:
        return self.episode.block

    @property
    def lifted(self) -> bool:
        """Whether the named block was lifted in the fingers (watch.LIFTED cm up)."""
        return self.pick.lifted

    @property
    def max_lift(self) -> float:
        """cm of the named block's bottom above the table at its highest while held."""
        return self.pick.max_lift

    @property
    def dropped_at(self) -> tuple[float, float] | None:
        """(sim s, cm up) of the named block's first drop, or None."""
        return self.pick.dropped_at

    @property
    def goal(self) -> np.ndarray:
        """Where the named block's centre should end: over the target at its resting height."""
        return np.array((*self.episode.target, self.episode.size(self.block)[2] / 2))

    def named_state(self):
        """The named block's BlockState now."""
        return next(b for b in self.rig.world.block_states() if b.name == self.block)

    def tip(self) -> np.ndarray:
        return self.rig.world.tool_pose()[:3, 3]

    # -- watching ------------------------------------------------------------------------------
    def observe(self, events) -> None:
        state = self.named_state()
        bottom = float(state.position[2] - state.size[2] / 2)
        self.pick.look(self.rig.time, bottom, *self.rig.world.fingers_touching(self.block))

    # -- judging -------------------------------------------------------------------------------
    def placement(self) -> tuple[float, float, float]:
        """The named block now: (x, y) distance from the target, tilt (degrees), bottom above
        the table (cm)."""
        state = self.named_state()
        miss = float(np.hypot(*(state.position[:2] - self.goal[:2])))
        tilt = tilt_degrees(state.orientation, state.size)
        return miss, tilt, float(state.position[2] - state.size[2] / 2)

    def placed(self) -> bool:
        miss, tilt, bottom = self.placement()
        return miss <= PLACE_TOLERANCE and tilt <= UPRIGHT and bottom <= RESTING

    def moved(self) -> dict[str, float]:
        """How far (cm) each block but the named one has moved from its start."""
        return {b.name: float(np.linalg.norm(b.position - self.start[b.name]))
                for b in self.rig.world.block_states() if b.name != self.block}

    def disturbed(self) -> dict[str, float]:
        return {name: d for name, d in self.moved().items() if d >= DISTURBED}

    def touching(self) -> list[str]:
        """The blocks a finger touches now."""
        world = self.rig.world
        return [name for name in world.blocks if any(world.fingers_touching(name))]

    def clear(self) -> bool:
        """Gripper off every block and the tool tip CLEAR cm over the named block's top."""
        state = self.named_state()
        top = float(state.position[2] + state.size[2] / 2)
        return not self.touching() and self.tip()[2] >= top + CLEAR

    def is_success(self) -> bool:
        return self.placed() and not self.disturbed() and self.clear()

    def failure(self) -> str | None:
        for state in self.rig.world.block_states():
            if state.position[2] < -1.0:
                return f"the {state.name} fell off the table"
        disturbed = self.disturbed()
        if disturbed:
            name, distance = max(disturbed.items(), key=lambda item: item[1])
            return f"the {name} was moved {distance:.1f} cm from where it lay"
        return None

    def info(self) -> dict[str, Any]:
        x, y = self.episode.target
        miss, tilt, bottom = self.placement()
        return {"block": self.block, "block_index": PICKABLE.index(self.block),
                "instruction": f"put {DESCRIPTIONS[self.block]} ({self.block}) on the table at "
                               f"x = {x:.2f} cm, y = {y:.2f} cm",
                "target": (x, y), "placement_error": miss, "block_tilt": tilt,
                "lifted": self.lifted, "dropped": self.dropped_at is not None,
                "disturbed": max(self.moved().values(), default=0.0)}
