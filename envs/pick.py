"""Pick (chapter 5.1, 5.2): take blocks from a gravity feeder and place them on targets.

## Description
The pick workcell (`rhino_gym/workcells/pick.toml`) has a gravity part
feeder: an inclined chute pointing at the robot's base, its floor sloping
down at 20 degrees to a stop, four 2.5 cm cubes queued in it. The front block
rests against the stop, tilted by the slope, its centre over the pick point;
lift it away and the next slides down by gravity to the same place. Three
targets on the table are to get a block each: a row of three, or a stack of
three (`arrangement`, or per seed), filled in the listed order. A block
counts as placed when it rests within 0.75 cm of its target centre, its top
within 5 degrees of vertical and its yaw within 10 degrees of the target's
(modulo 90 for a square block), no finger touching it. The targets are in
`info["targets"]` (x, y, z of the block's centre in cm, yaw in degrees), the
feeder's front block centre in `info["pick_centre"]`.

The task watches what a grader watches (rhino_gym.projects.pick): blocks
dropped while carried (released, or slipping, and then falling more than
0.5 cm), and collisions (the arm touching the chute or the table, an arm link
other than the fingers touching a block, the fingers touching a block still
queued behind the front one, a placed block knocked off its spot), in
`info["drops"]` and `info["collisions"]`.

## Action Space
As every RhinoEnv: `Text(512)` of controller commands, `action_mode="counts"`
a `Box(-1, 1, (6,))` for channels F, E, D, C, B, A, or `action_mode="tool"`
a tool-tip velocity (docs/envs.md).

## Observation Space
`obs_mode="state"`: the RhinoEnv Dict, whose `task` entry is
`Box(-200, 200, (22,))`: the pick centre (3, cm), each target's centre and
yaw (3 x 4: cm and rad), whether each target is filled (3), the tool tip (3,
cm) and whether a block is held between both fingers (1).

`obs_mode="goal"`: `observation` (the normalized state in one vector, less
the features that depend on the desired goal),
`achieved_goal` (the centres of the first three blocks in the feeder's queue; desired: the three targets' centres, in order; points over the arm's reach) and
`desired_goal`; `compute_reward` is the step reward, sparse by default, with a
threshold of 0.75 cm each (docs/envs.md). `normalize=True` scales the state Dict to
[-1, 1].

## Rewards
One function of the achieved goal (the first three queued blocks' centres)
and the desired goal (the three targets' centres, in order), the same in
every mode and goal mode's `compute_reward`: `reward_type="dense"` (the
default but in goal mode): minus the summed distance of each block from its
target in cm / 10, with no bonus on success; `"sparse"` (goal mode's
default): 0 with every block within 0.75 cm of its target, -1 otherwise. A
step's reward takes the blocks after the step against the targets of the
observation the action was taken from. Drops and collisions are in `info`,
not in the reward.

## Starting State
The arm at hard home, gripper open; the feeder full (its queue settles by
less than 0.03 cm in the first steps); the targets drawn from the seed inside
the arm's reach on the side of the table away from the chute.

## Episode End
Terminated on success: every target has its block placed and the arm is
clear (tool tip at least 2 cm above the top of the highest target, the gripper
open to within 0.3 cm, no finger touching a block). Terminated as a failure
when a block falls off the table. Truncated after 2400 steps (120 s).

## Arguments
`arrangement` ("row", "stack", or None for either by seed), `reward_type`; and
RhinoEnv's arguments, with `workcell="pick"` as the default. The workcell
must have a feeder pointing along the radial line from the base (within 1
degree): a five-axis arm can point its tool along the chute floor's normal
only there. On the shipped "default" workcell, which has no feeder, the task
loads "pick" (so the serial line and the grader, which make the default
workcell, get the feeder too).

## Version History
* v0: initial release; `obs_mode="goal"` and `normalize=True` added, and counts
  and tool actions bounded by the error counters, before the first published
  release (0.1.0).
* v0 (unreleased): one reward in every mode, goal mode's: the state-mode dense
  reward (+1 a target filled, -1 a drop, +10 on success, -0.001 a step) is now
  minus the blocks' summed distance from their targets / 10, as goal mode's.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pybullet as p
from gymnasium import spaces

from rhino_gym.envs.base import RhinoEnv
from rhino_gym.envs.goal import length_scale
from rhino_gym.envs.goal import REWARD_TYPES
from rhino_gym.envs.judge import Judge
from rhino_gym.envs.view import AgentView
from rhino_gym.kinematics import Status, inverse_kinematics_batch
from rhino_gym.sim import Layout, Rig
from rhino_gym.workcells import Feeder, load_workcell

WORKCELL = "pick"
ARRANGEMENTS = ("row", "stack")
POSITION_TOL = 0.75  # cm from the target centre
TILT_TOL = 5.0  # degrees of the block's top from vertical
YAW_TOL = 10.0  # degrees from the target's yaw (modulo the block's symmetry)
REST_SPEED = 0.5  # cm/s: slower than this, a block is at rest
CLEAR_ABOVE = 2.0  # cm of the tool tip above the top of the highest target
OPEN_CLOSURE = 0.3  # cm: the gripper counts as open within this of fully open
LIFTED = 1.0  # cm a held block must rise before letting go of it can be a drop
DROP_FALL = 0.5  # cm a released block may fall before it comes to rest
RELEASE_OBSERVATIONS = 2  # looks in a row with no finger on a carried block: let go
KNOCK = 0.3  # cm a placed block may be moved (by anything but the fingers holding it)
TOUCHING = 5e-4  # m: contact points closer than this touch
APART = 0.25  # s a contact pair must be apart before touching again is another collision
RADIAL_TOL = 1.0  # degrees between the feeder's heading and the radial line
TARGET_RADIUS = (22.0, 32.0)  # cm from the base axis of a row's or a stack's centre
TARGET_ANGLE = (5.0, 45.0)  # degrees round the base, on the side away from the chute
ROW_SPACING = (4.5, 6.0)  # cm between the centres of neighbours in a row
REACH_MARGIN = np.radians(4.0)  # motor angles this far inside their limits at each target
APPROACH = 5.0  # cm above a place point: the set-down point the reachability check tries


def feeder_of(workcell) -> Feeder:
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


def yaw_error(yaw: float, target: float, symmetry: float) -> float:
    """|yaw - target| in degrees, modulo the block's symmetry (90 or 180 degrees)."""
    off = (yaw - target) % symmetry
    return min(off, symmetry - off)


def _reachable_down(points: np.ndarray, robot) -> bool:
    """Every point reachable with the tool straight down, motor limits kept clear."""
    roll = math.exp(robot.q_home[4] / math.pi)
    w = np.concatenate([points, np.tile([0.0, 0.0, -roll], (len(points), 1))], axis=1)
    q, status = inverse_kinematics_batch(w, robot, "up")
    phi = q @ robot.coupling.T
    low = np.array([m.limits[0] for m in robot.motors]) + REACH_MARGIN
    high = np.array([m.limits[1] for m in robot.motors]) - REACH_MARGIN
    return bool((status == Status.OK).all() and ((phi >= low) & (phi <= high)).all())


def random_targets(rng: np.random.Generator, robot, block: tuple[float, float, float],
                   arrangement: str | None = None) -> tuple[str, list[tuple[float, ...]]]:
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
        if _reachable_down(tips, robot):
            return chosen, [(float(x), float(y), float(z), float(yaw)) for x, y, z in points]


@dataclass
class BlockWatch:
    """What the task remembers of one block between looks: held, carried, let go, falling."""

    held: bool = False
    carried: bool = False  # held and lifted LIFTED cm since the hold began
    hold_z: float = 0.0  # cm, the block's centre when the hold began
    untouched: int = 0  # looks in a row with no finger on it since it was carried
    falling: bool = False
    release_time: float = 0.0
    release_z: float = 0.0  # cm, its centre at the last look a finger was on it
    touched_z: float = 0.0  # cm, its centre at the latest look with a finger on it
    still: int = 0  # looks in a row at rest while falling
    placed_at: np.ndarray | None = None  # where it rested when it filled a target


@dataclass
class Watch:
    """Drops and collisions so far, as (sim time, description)."""

    drops: list[tuple[float, str]] = field(default_factory=list)
    collisions: list[tuple[float, str]] = field(default_factory=list)
    last_touch: dict = field(default_factory=dict)  # contact pair -> sim time last seen


class PickJudge(Judge):
    """Three blocks from the feeder to the targets, in order; drops and collisions watched."""

    goal_threshold = POSITION_TOL

    def __init__(self, rig: Rig, arrangement: str | None = None) -> None:
        if arrangement not in (None, *ARRANGEMENTS):
            raise ValueError(f"arrangement must be 'row', 'stack' or None, got {arrangement!r}")
        if not rig.workcell.feeders and rig.workcell.name == "default":
            rig.use_workcell(load_workcell(WORKCELL))  # the task's own cell
        super().__init__(rig)
        self.feeder = feeder_of(rig.workcell)
        check_radial(self.feeder)
        self.arrangement_option = arrangement
        self.arrangement = arrangement or "row"
        self.targets: list[tuple[float, ...]] = []
        sx, sy, _ = self.feeder.block_size
        self.symmetry = 90.0 if sx == sy else 180.0
        f = self.feeder
        self._chute_frame = np.array([f.downhill, f.across, f.normal])
        self._pick_centre = np.array(f.pick_centre)
        self.on_reset()

    # -- layout ------------------------------------------------------------------------------
    def layout(self, rng: np.random.Generator) -> Layout:
        self.arrangement, self.targets = random_targets(rng, self.rig.robot, self.feeder.block_size,
                                                        self.arrangement_option)
        return Layout(self.rig.robot.q_home.copy())

    def on_reset(self) -> None:
        """Fresh bookkeeping: nothing filled, held, dropped or hit."""
        world = self.rig.world
        self.blocks = list(self.feeder.block_names)
        self.watch = {name: BlockWatch() for name in self.blocks}
        self.events = Watch()
        self.fill_times: list[float | None] = [None] * len(self.targets)
        self.filled_by: list[str | None] = [None] * len(self.targets)
        self._bodies = {world.blocks[name]: name for name in self.blocks}
        self._chutes = set(world.feeders.values())
        self._fingers = set(world.finger_links)
        self._link_names = {index: name for name, index in world.links.items()}
        self._link_names[-1] = "base"
        self._contacts: dict[str, list[int]] = {}
        self._poses: dict[str, tuple[np.ndarray, np.ndarray, float]] = {}
        self._look()

    # -- looking -----------------------------------------------------------------------------
    def _look(self) -> None:
        """Read the world once: each block's pose and speed, and every contact of the arm."""
        world, cid = self.rig.world, self.rig.world.client
        self._poses = {}
        for name in self.blocks:
            body = world.blocks[name]
            position, orientation = p.getBasePositionAndOrientation(body, physicsClientId=cid)
            velocity, _ = p.getBaseVelocity(body, physicsClientId=cid)
            self._poses[name] = (np.array(position) / 0.01, np.array(orientation),
                                 float(np.linalg.norm(velocity)) / 0.01)
        contacts: dict[str, list[int]] = {name: [] for name in self.blocks}
        self._arm_contacts: list[tuple[int, int, int]] = []
        for c in p.getContactPoints(bodyA=world.arm, physicsClientId=cid):
            if c[8] > TOUCHING:
                continue
            body, link = c[2], c[3]
            if body in self._bodies:
                contacts[self._bodies[body]].append(link)
            self._arm_contacts.append((body, link, c[4]))
        self._contacts = contacts
        self._on_target: list[str | None] | None = None  # worked out when first asked

    def fingers_on(self, name: str) -> int:
        """How many fingers touch the block (0, 1 or 2), as of the last look."""
        return len(self._fingers & set(self._contacts[name]))

    def centre(self, name: str) -> np.ndarray:
        """cm: the block's centre, as of the last look."""
        return self._poses[name][0]

    def held_block(self) -> str | None:
        return next((name for name in self.blocks if self.fingers_on(name) == 2), None)

    def _in_chute(self, position: np.ndarray) -> bool:
        """Whether a block centre lies in the chute behind the front block's place."""
        f = self.feeder
        along, across, lift = self._chute_frame @ (position - self._pick_centre)
        return bool(0.6 * f.block_size[0] < -along < f.length and abs(across) < f.block_size[1]
                    and abs(lift) < 0.5 * f.block_size[2])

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
        z = float(position[2])
        fingers = self.fingers_on(name)
        if fingers:
            watch.touched_z = z  # a drop is measured from here, not from a later look
        if fingers == 2:
            if not watch.held:
                watch.held, watch.hold_z = True, z
            watch.carried = watch.carried or z - watch.hold_z >= LIFTED
            watch.untouched, watch.falling = 0, False
            return
        if fingers:
            watch.untouched = 0
            return
        watch.held = False
        if watch.carried:
            watch.untouched += 1
            if watch.untouched >= RELEASE_OBSERVATIONS:
                watch.carried, watch.falling = False, True
                watch.release_time, watch.release_z, watch.still = now, watch.touched_z, 0
        elif watch.falling:
            watch.still = watch.still + 1 if speed < REST_SPEED else 0
            if watch.still >= 3:
                watch.falling = False
                fall = watch.release_z - z
                if fall > DROP_FALL:
                    self.events.drops.append((watch.release_time, (
                        f"{name} was let go at t = {watch.release_time:.2f} s and fell "
                        f"{fall:.1f} cm before it came to rest")))

    def _collide(self, now: float) -> None:
        """New contacts of the arm with the chute, the table or a block it should not touch."""
        world = self.rig.world
        touching = set()
        for body, link, _ in self._arm_contacts:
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
        seen = self.events.last_touch
        for thing, part in sorted(touching):
            if now - seen.get((thing, part), -math.inf) > APART:  # a new contact, not a flicker
                self.events.collisions.append((now, f"the arm's {part} hit {thing} at "
                                                    f"t = {now:.2f} s"))
            seen[(thing, part)] = now
        for name in self.blocks:
            watch, position = self.watch[name], self._poses[name][0]
            if watch.placed_at is not None and not self.fingers_on(name):
                moved = float(np.linalg.norm(position - watch.placed_at))
                if moved > KNOCK:
                    self.events.collisions.append((now, f"{name}, placed on its target, was "
                                                   f"knocked {moved:.1f} cm at t = {now:.2f} s"))
                    watch.placed_at = None

    def placed(self, name: str, target: tuple[float, ...]) -> bool:
        """The block rests on the target: position, tilt, yaw within tolerance, no finger on it."""
        position, orientation, speed = self._poses[name]
        if math.dist(position, target[:3]) > POSITION_TOL or speed > REST_SPEED:
            return False
        if self.fingers_on(name):
            return False
        axes = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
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
                self.watch[name].placed_at = self._poses[name][0].copy()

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


class PickView(AgentView):
    """The pick centre, the targets and which are filled, the tip and whether a block is held;
    the goal's points are the first three queued blocks' centres."""

    goal_points = 3  # each target's block centre (Pick has three targets)
    reward_types = REWARD_TYPES
    judge: PickJudge

    def feature_space(self) -> spaces.Box:
        return spaces.Box(-200.0, 200.0, (22,), np.float32)

    def features(self) -> np.ndarray:
        judge = self.judge
        targets = [[x, y, z, math.radians(yaw)] for x, y, z, yaw in judge.targets]
        held = 1.0 if judge.held_block() else 0.0
        return np.concatenate([judge.feeder.pick_centre, np.ravel(targets), judge.filled(),
                               self.rig.world.tool_pose()[:3, 3], [held]]).astype(np.float32)

    def feature_scale(self) -> np.ndarray:
        """cm over the arm's reach; the yaws (rad) over pi; the flags as they are."""
        reach = length_scale(self.rig.robot)
        target = [reach, reach, reach, math.pi]
        return np.array([reach] * 3 + target * self.goal_points + [1.0] * self.goal_points
                        + [reach] * 3 + [1.0])

    def goal_free_features(self) -> list[int]:
        return [0, 1, 2, 18, 19, 20, 21]  # the pick centre, the tool tip, held (not targets, filled)

    def achieved_goal(self) -> np.ndarray:
        """The centres of the first blocks in the queue, one per target: the feeder presents
        them in that order, so the k-th block picked is the k-th in the queue."""
        return np.concatenate([self.judge.centre(name) for name in self.judge.blocks[:self.goal_points]])

    def desired_goal(self) -> np.ndarray:
        return np.ravel([t[:3] for t in self.judge.targets]).astype(float)


class PickEnv(RhinoEnv):
    """Pick-v0: RhinoEnv on the pick workcell by default."""

    judge_class = PickJudge
    view_class = PickView

    def __init__(self, *args: Any, workcell: Any = WORKCELL, **kwargs: Any) -> None:
        super().__init__(*args, workcell=workcell, **kwargs)
