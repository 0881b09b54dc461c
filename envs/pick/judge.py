"""Pick's judge: three blocks from the feeder to the targets, in order; drops and collisions watched.

Each look reads the world once (rhino_gym.sim.bodies: every block's pose and
speed, every contact of the arm); the targets filled, the drops and the
collisions follow from it. The grader (projects/pick/checker.py) reads the
same judge after every servo period.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from rhino_gym.envs.judge import Judge
from rhino_gym.envs.pick.scene import ARRANGEMENTS, Target, pick_feeder, random_targets
from rhino_gym.envs.pick.watch import REST_SPEED, ReleaseWatch, Watch
from rhino_gym.sim import Layout, Rig, bodies

POSITION_TOL = 0.75  # cm from the target centre
TILT_TOL = 5.0  # degrees of the block's top from vertical
YAW_TOL = 10.0  # degrees from the target's yaw (modulo the block's symmetry)
CLEAR_ABOVE = 2.0  # cm of the tool tip above the top of the highest target
OPEN_CLOSURE = 0.3  # cm: the gripper counts as open within this of fully open
KNOCK = 0.3  # cm a placed block may be moved (by anything but the fingers holding it)
TOUCHING = 0.05  # cm: contact points closer than this touch
AT_PICK = 1.0  # cm of a block's centre from the pick centre: at the pick place

BlockPose = tuple[np.ndarray, np.ndarray, float]  # centre (cm), quaternion, speed (cm/s)


def yaw_error(yaw: float, target: float, symmetry: float) -> float:
    """|yaw - target| in degrees, modulo the block's symmetry (90 or 180 degrees)."""
    off = (yaw - target) % symmetry
    return min(off, symmetry - off)


class PickJudge(Judge):
    """Three blocks from the feeder to the targets, in order; drops and collisions watched."""

    goal_threshold = POSITION_TOL

    def __init__(self, rig: Rig, arrangement: str | None = None) -> None:
        if arrangement not in (None, *ARRANGEMENTS):
            raise ValueError(f"arrangement must be 'row', 'stack' or None, got {arrangement!r}")
        super().__init__(rig)
        self.feeder = f = self.find_feeder(rig)
        self.arrangement_option = arrangement
        self.arrangement = arrangement or "row"
        self.targets: list[Target] = []
        sx, sy, _ = f.block_size
        self.symmetry = 90.0 if sx == sy else 180.0
        self._chute_frame = np.array([f.downhill, f.across, f.normal])
        self._pick_centre = np.array(f.pick_centre)
        self.on_reset()

    def find_feeder(self, rig: Rig):
        """Where the parts come from (a task with another source overrides it)."""
        return pick_feeder(rig)

    # -- layout ------------------------------------------------------------------------------
    def layout(self, rng: np.random.Generator) -> Layout:
        self.arrangement, self.targets = random_targets(rng, self.rig.robot, self.feeder.block_size,
                                                        self.arrangement_option)
        return Layout(self.rig.robot.q_home.copy())

    def on_reset(self) -> None:
        """Fresh bookkeeping: nothing filled, held, dropped or hit."""
        world = self.rig.world
        self.blocks = list(self.feeder.block_names)
        self.watch = {name: ReleaseWatch() for name in self.blocks}
        self.events = Watch()
        self.fill_times: list[float | None] = [None] * len(self.targets)
        self.filled_by: list[str | None] = [None] * len(self.targets)
        self.placed_at: dict[str, np.ndarray] = {}  # where each filling block rested, till knocked
        self._bodies = {world.blocks[name]: name for name in self.blocks}
        self._chutes = set(world.feeders.values())
        self._fingers = set(world.finger_links)
        self._link_names = {index: name for name, index in world.links.items()}
        self._link_names[-1] = "base"
        self._contacts: dict[str, list[int]] = {}
        self._poses: dict[str, BlockPose] = {}
        self._look()

    # -- looking -----------------------------------------------------------------------------
    def _look(self) -> None:
        """Read the world once: each block's pose and speed, and every contact of the arm."""
        world, client = self.rig.world, self.rig.world.client
        self._poses = {}
        for name in self.blocks:
            body = world.blocks[name]
            self._poses[name] = (*bodies.pose(client, body), bodies.speed(client, body))
        contacts: dict[str, list[int]] = {name: [] for name in self.blocks}
        self._arm_contacts = bodies.contacts(client, world.arm, TOUCHING)
        for contact in self._arm_contacts:
            if contact.other in self._bodies:
                contacts[self._bodies[contact.other]].append(contact.link)
        self._contacts = contacts
        self._on_target: list[str | None] | None = None  # worked out when first asked

    def pose(self, name: str) -> BlockPose:
        """(centre in cm, quaternion, speed in cm/s) of a block, as of the last look."""
        return self._poses[name]

    def centre(self, name: str) -> np.ndarray:
        """cm: the block's centre, as of the last look."""
        return self._poses[name][0]

    def fingers_on(self, name: str) -> int:
        """How many fingers touch the block (0, 1 or 2), as of the last look."""
        return len(self._fingers & set(self._contacts[name]))

    def held_block(self) -> str | None:
        return next((name for name in self.blocks if self.fingers_on(name) == 2), None)

    def _in_chute(self, position: np.ndarray) -> bool:
        """Whether a block centre lies in the chute behind the front block's place."""
        f = self.feeder
        along, across, lift = self._chute_frame @ (position - self._pick_centre)
        return bool(0.6 * f.block_size[0] < -along < f.length and abs(across) < f.block_size[1]
                    and abs(lift) < 0.5 * f.block_size[2])

    def in_feeder(self, name: str) -> bool:
        """Whether a block is still in the feeder: queued in the chute or at the pick place."""
        centre = self._poses[name][0]
        return self._in_chute(centre) or math.dist(centre, self._pick_centre) <= AT_PICK

    def handled(self) -> int:
        """The index of the block the work is on: the one held, else the feeder's front one
        (the first still in it); len(blocks) when none is left."""
        held = self.held_block()
        if held is not None:
            return self.blocks.index(held)
        return next((k for k, name in enumerate(self.blocks) if self.in_feeder(name)), len(self.blocks))

    def observe(self, events: list) -> None:
        self._look()
        now = self.rig.time
        for name in self.blocks:
            self._follow(name, now)
        self._collide(now)
        self._fill(now)

    def _follow(self, name: str, now: float) -> None:
        """The drop watch: a carried block let go must not fall more than DROP_FALL."""
        watch, (position, _, speed) = self.watch[name], self._poses[name]
        fall = watch.look(float(position[2]), self.fingers_on(name), speed, now)
        if fall is not None:
            self.events.drops.append((watch.release_time, (
                f"{name} was let go at t = {watch.release_time:.2f} s and fell "
                f"{fall:.1f} cm before it came to rest")))

    def _collide(self, now: float) -> None:
        """New contacts of the arm with the chute, the table or a block it should not touch,
        and placed blocks knocked off their spots."""
        world = self.rig.world
        touching = set()
        for contact in self._arm_contacts:
            body, link = contact.other, contact.link
            part = self._link_names.get(link, str(link))
            if body in self._chutes:
                touching.add(("chute", part))
            elif body == world.table:
                touching.add(("table", part))
            elif body in self._bodies:
                name = self._bodies[body]
                if link not in self._fingers:
                    touching.add((name, part))
                elif self.fingers_on(name) < 2 and self._in_chute(self._poses[name][0]):
                    touching.add((f"{name} (queued in the chute)", part))
        self.events.touching(now, touching)
        for name in self.blocks:
            placed_at = self.placed_at.get(name)
            if placed_at is not None and not self.fingers_on(name):
                moved = float(np.linalg.norm(self._poses[name][0] - placed_at))
                if moved > KNOCK:
                    self.events.collisions.append((now, f"{name}, placed on its target, was "
                                                   f"knocked {moved:.1f} cm at t = {now:.2f} s"))
                    del self.placed_at[name]

    def placed(self, name: str, target: Target) -> bool:
        """The block rests on the target: position, tilt, yaw within tolerance, no finger on it."""
        position, orientation, speed = self._poses[name]
        if math.dist(position, target[:3]) > POSITION_TOL or speed > REST_SPEED:
            return False
        if self.fingers_on(name):
            return False
        axes = bodies.rotation(orientation)
        tilt = math.degrees(math.acos(min(1.0, abs(float(axes[2, 2])))))
        yaw = math.degrees(math.atan2(axes[1, 0], axes[0, 0]))
        return tilt <= TILT_TOL and yaw_error(yaw, target[3], self.symmetry) <= YAW_TOL

    def on_targets(self) -> list[str | None]:
        """The block placed on each target now, or None (once per look)."""
        if self._on_target is None:
            self._on_target = [next((b for b in self.blocks if self.placed(b, target)), None)
                               for target in self.targets]
        return self._on_target

    def filled(self) -> list[bool]:
        """Which targets have a block placed on them now."""
        return [name is not None for name in self.on_targets()]

    def _fill(self, now: float) -> None:
        for k, name in enumerate(self.on_targets()):
            if name is not None and self.fill_times[k] is None:
                self.fill_times[k], self.filled_by[k] = now, name
                self.placed_at[name] = self._poses[name][0].copy()

    def arm_clear(self) -> bool:
        """Tool tip CLEAR_ABOVE over the highest target's top, gripper open, no block touched."""
        top = max((t[2] for t in self.targets), default=0.0) + self.feeder.block_size[2] / 2
        world = self.rig.world
        return (float(world.tool_pose()[2, 3]) >= top + CLEAR_ABOVE
                and world.finger_closure() <= OPEN_CLOSURE
                and not any(self._contacts[name] for name in self.blocks))

    # -- the judge's answers -----------------------------------------------------------------
    def is_success(self) -> bool:
        return bool(self.targets) and all(self.filled()) and self.arm_clear()

    def failure(self) -> str | None:
        for name in self.blocks:
            if self._poses[name][0][2] < -1.0:
                return f"{name} fell off the table"
        return None

    def info(self) -> dict[str, Any]:
        return {"arrangement": self.arrangement,
                "targets": [list(t) for t in self.targets],
                "pick_centre": list(self.feeder.pick_centre),
                "filled": self.filled(),
                "fill_times": list(self.fill_times),
                "held": self.held_block(),
                "drops": [text for _, text in self.events.drops],
                "collisions": [text for _, text in self.events.collisions]}
