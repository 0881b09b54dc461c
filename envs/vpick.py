"""VPick (chapter 8): find the named block in the overhead picture, pick it up, put it on a target.

## Description
The vision workcell (`rhino_gym/workcells/vision.toml`): four dark blocks on a
light table, told apart by shape and size: the bar (8 x 2.5 x 2 cm), the
cube (3 cm), the small cube (2 cm) and the plate (6 x 4 x 1 cm, wider than
the open gripper's 4 cm, so it cannot be picked). The task adds four black
calibration marks (3 x 3 x 0.2 cm, `MARKS`) at known places near the corners
of the picture. Each seed lays the blocks out at random, names one of the
three pickable ones (`info["block"]`: "bar", "cube" or "small";
`info["instruction"]` in words: "the long bar", "the largest block the
gripper can hold", "the smallest block") and a target (x, y) on the table
(`info["target"]`). Each seed also moves the camera a little from where the
workcell file puts it (2.5 to 3.5 cm sideways, up to 3 cm up or down, a
degree of tilt, up to 2 degrees of turn about its axis), as a knocked camera
stand would: a program that trusts the file's camera misses by 1.5 cm or
more where the named block lies, and must calibrate (the marks are there for
that). The env draws the picture with the fast renderer; the serial line's
`~PICTURE` with TinyRenderer (the same picture but for pixels on edges).

## Action Space
As every RhinoEnv: `Text(512)` of controller commands, `action_mode="counts"`
a `Box(-1, 1, (6,))` for channels F, E, D, C, B, A, or `action_mode="tool"`
a tool-tip velocity (docs/envs.md).

## Observation Space
`obs_mode="pixels"` (this env's default): the RhinoEnv state Dict plus
`image`, the overhead picture as `Box(0, 255, (240, 320, 1), uint8)`.
`obs_mode="state"`: the Dict without the picture; `"controller"`: the reply
bytes. The Dict's `task` entry is `Box(-200, 200, (8,))`: which block is
named (one-hot: bar, cube, small), the target (x, y) and the tool tip
(x, y, z), cm; with `block_positions=True` it is `(14,)`, adding the named
block's centre minus the tool tip and the goal point minus the block's
centre (ground truth a vision program does without).

`obs_mode="goal"`: `observation` (the normalized state in one vector, less
the features that depend on the desired goal),
`achieved_goal` (the named block's true centre; desired: the goal point; points over the arm's reach) and
`desired_goal`; `compute_reward` is the step reward, sparse by default, with a
threshold of 1 cm (docs/envs.md). `normalize=True` scales the state Dict to
[-1, 1].

## Rewards
One function of the achieved goal (the named block's centre) and the desired
goal (the goal point: the target at the block's resting height), the same in
every mode and goal mode's `compute_reward`: `reward_type="dense"` (the
default but in goal mode): minus the distance in cm / 10, with no bonus on
success; `"sparse"` (goal mode's default): 0 with the block's centre within
1 cm of the goal point, -1 otherwise. A step's reward takes the block after
the step against the goal point of the observation the action was taken from.
A failure (another block or a mark moved) is in `info` and ends the episode
outside goal mode; it costs nothing in the reward.

## Starting State
The arm at hard home (where its picture hides none of the blocks), the
gripper open. Each block's centre is 20 to 38 cm from the base axis, within
60 degrees of the +x axis, out of the strip the arm covers in the picture at
home, at a yaw drawn from the seed, its bounding circle 3.5 cm clear of
every other block's; the target is as far from the others and out of that
strip, 8 cm or more from the named block's start, and the tool can reach
every block and the target pointing straight down.

## Episode End
Terminated on success: the named block's centre within 1 cm (x, y) of the
target, flat as it was laid (tilted under 10 degrees; a cube on any face) and
resting on the table; every other block and mark moved less than 1 cm;
neither finger touching a block and the tool tip 2 cm or more above the
named block's top. Terminated as a failure when another block or mark has
moved 1 cm or more, or a block has left the table. Truncated after 1200
steps (60 s).

## Arguments
`reward_type` ("dense" or "sparse"), `block` ("bar", "cube", "small", or
None to draw it from the seed), `camera_jitter` (True: move the camera per
seed; False: the workcell file's camera), `block_positions` (False); and
RhinoEnv's `obs_mode`, `action_mode`, `render_mode`, `control_period`,
`robot`, `workcell` (default "vision": any workcell with blocks named bar,
cube and small; the marks are added to it).

## Version History
* v0: initial release; `obs_mode="goal"` and `normalize=True` added, and counts
  and tool actions bounded by the error counters, before the first published
  release (0.1.0).
* v0 (unreleased): one reward in every mode, goal mode's: the state-mode dense
  reward (tip to block + block to goal, +10 on success, -10 on a failure) is
  now minus the block's distance from the goal point / 10, as goal mode's.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from rhino_gym.envs.base import RhinoEnv
from rhino_gym.envs.goal import REWARD_TYPES, length_scale
from rhino_gym.envs.judge import Judge
from rhino_gym.envs.view import AgentView
from rhino_gym.kinematics import reachable
from rhino_gym.robots import RobotSpec
from rhino_gym.sim import Layout, Rig
from rhino_gym.vision import PinholeCamera
from rhino_gym.workcells import Block, Camera, WorkcellSpec, load_workcell

PICKABLE = ("bar", "cube", "small")  # the blocks a task may name, in the one-hot's order
DESCRIPTIONS = {"bar": "the long bar", "cube": "the largest block the gripper can hold",
                "small": "the smallest block"}
MARK_SIZE = (3.0, 3.0, 0.2)  # cm: flat black squares
MARKS = ((2.0, 38.0), (2.0, -38.0), (56.0, 38.0), (56.0, -38.0))  # centres (x, y), cm
MARK_COLOUR = (0.1, 0.1, 0.1)
MARK_MASS = 0.05  # kg

RADIUS = (20.0, 38.0)  # cm of a block's centre (and the target) from the base axis
ANGLE = math.radians(60.0)  # ... and at most this far round from +x
CLEARANCE = 3.5  # cm between bounding circles: room for a finger beside a block
ARM_STRIP = (26.0, 6.0)  # the arm at home hides the table where x < 26 and |y| < 6 (cm)
TARGET_MOVE = 8.0  # cm: the target at least this far from the named block's start
REACH_HEIGHTS = (0.3, 15.0)  # cm: tool-tip heights the arm must reach, tool down, at each place

SHIFT = (2.5, 3.5)  # cm the camera (and its aim) moves sideways
LIFT = 3.0  # cm the camera moves up or down, at most
TILT = 1.5  # cm its aim point moves beyond that, at most (about a degree of tilt)
TURN = math.radians(2.0)  # its turn about the line of sight, at most
MISS = 1.5  # cm: the file's camera misses at least this much at the named block

PLACE_TOLERANCE = 1.0  # cm (x, y) of the named block's centre from the target
UPRIGHT = 10.0  # degrees of tilt
RESTING = 0.3  # cm: the block's bottom this near the table
DISTURBED = 1.0  # cm another block or a mark may move
CLEAR = 2.0  # cm of the tool tip above the named block's top
LIFTED = 1.0  # cm of the block's bottom above the table, held: it was picked up
DROP_PERIODS = 2  # observations running with the block free and in the air: a drop


def vpick_workcell(base: str | WorkcellSpec = "vision") -> WorkcellSpec:
    """The workcell with the calibration marks added (as blocks, so every renderer draws them
    and `block_states` sees them pushed); a workcell that has them already is kept."""
    spec = base if isinstance(base, WorkcellSpec) else load_workcell(base)
    names = {b.name for b in spec.blocks}
    missing = [n for n in PICKABLE if n not in names]
    if missing:
        raise ValueError(f"VPick needs a workcell with blocks named {', '.join(PICKABLE)}; "
                         f"{spec.name} has no {', '.join(missing)}")
    marks = tuple(Block(f"mark{k + 1}", MARK_SIZE, xy, 0.0, MARK_MASS, MARK_COLOUR)
                  for k, xy in enumerate(MARKS) if f"mark{k + 1}" not in names)
    return dataclasses.replace(spec, blocks=spec.blocks + marks) if marks else spec


def is_mark(name: str) -> bool:
    return name.startswith("mark")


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


def _reachable_down(points: list[tuple[float, float]], robot: RobotSpec) -> bool:
    """Whether the tool can point straight down over every point, low and high."""
    roll = math.exp(robot.q_home[4] / math.pi)
    w = np.array([[x, y, z, 0.0, 0.0, -roll] for x, y in points for z in REACH_HEIGHTS])
    return bool(reachable(w, robot).all())


def _place(rng: np.random.Generator) -> tuple[float, float]:
    """A point of the region blocks and targets are drawn from, uniform over its area."""
    radius = math.sqrt(rng.uniform(RADIUS[0] ** 2, RADIUS[1] ** 2))
    angle = rng.uniform(-ANGLE, ANGLE)
    return radius * math.cos(angle), radius * math.sin(angle)


def _jittered(camera: Camera, rng: np.random.Generator) -> Camera:
    """The camera as a knock leaves it: moved sideways with its aim, a little up or down,
    leaning a little and turned a little about its line of sight."""
    heading = rng.uniform(0.0, 2 * math.pi)
    shift = rng.uniform(*SHIFT)
    dx, dy = shift * math.cos(heading), shift * math.sin(heading)
    lean, lean_heading = TILT * math.sqrt(rng.uniform()), rng.uniform(0.0, 2 * math.pi)
    tilt = (lean * math.cos(lean_heading), lean * math.sin(lean_heading))
    turn = rng.uniform(-TURN, TURN)
    up = np.array(camera.up, float)
    c, s = math.cos(turn), math.sin(turn)
    up = (c * up[0] - s * up[1], s * up[0] + c * up[1], up[2])
    position = (camera.position[0] + dx, camera.position[1] + dy,
                camera.position[2] + rng.uniform(-LIFT, LIFT))
    target = (camera.target[0] + dx + tilt[0], camera.target[1] + dy + tilt[1], camera.target[2])
    return dataclasses.replace(camera, position=position, target=target,
                               up=tuple(float(v) for v in up))


def nominal_miss(nominal: Camera, actual: Camera, point: tuple[float, float, float]) -> float:
    """How far (cm) the file's camera puts a point that the actual camera sees: the pixel it
    shows at, carried back to the point's height through the nominal camera."""
    seen = PinholeCamera.from_spec(actual).project(np.array(point, float))
    guess = PinholeCamera.from_spec(nominal).pixel_to_plane(seen, point[2])
    return float(np.hypot(*(guess - np.array(point[:2]))))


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
        if _reachable_down([b.position for b in placed] + [(tx, ty)], robot):
            break
    camera = workcell.camera
    if camera_jitter:
        centre = (*start.position, start.size[2] / 2)
        for _ in range(100):
            camera = _jittered(workcell.camera, rng)
            if nominal_miss(workcell.camera, camera, centre) >= MISS:
                break
    marks = tuple(b for b in workcell.blocks if is_mark(b.name))
    return Episode(tuple(placed) + marks, named, (float(tx), float(ty)), camera)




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
        self.lifted = False
        self.max_lift = 0.0  # cm of the block's bottom above the table while held
        self.dropped_at: tuple[float, float] | None = None  # (sim s, cm up) of the first drop
        self._held = False
        self._free_in_air = 0

    @property
    def block(self) -> str:
        return self.episode.block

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
        left, right = self.rig.world.fingers_touching(self.block)
        if left and right:
            self._held, self._free_in_air = True, 0
            if bottom > LIFTED:
                self.lifted = True
                self.max_lift = max(self.max_lift, bottom)
        elif self._held and not (left or right) and bottom > LIFTED:
            self._free_in_air += 1
            if self._free_in_air >= DROP_PERIODS and self.dropped_at is None:
                self.dropped_at = (self.rig.time, bottom)
        else:
            self._free_in_air = 0
            if not (left or right):
                self._held = False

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


class VPickView(AgentView):
    """Which block is named, the target and the tip (and, with `block_positions`, the block's
    offsets: ground truth a vision program does without); the goal's point is the block's centre."""

    goal_points = 1  # the named block's centre, wanted over the target at its resting height
    reward_types = REWARD_TYPES
    options = ("reward_type", "block_positions")
    judge: VPickJudge

    def __init__(self, judge: VPickJudge, reward_type: str = "dense",
                 block_positions: bool = False) -> None:
        super().__init__(judge, reward_type)
        self.block_positions = bool(block_positions)

    def feature_space(self) -> spaces.Box:
        return spaces.Box(-200.0, 200.0, (14 if self.block_positions else 8,), np.float32)

    def features(self) -> np.ndarray:
        judge = self.judge
        named = np.zeros(len(PICKABLE))
        named[PICKABLE.index(judge.block)] = 1.0
        tip = judge.tip()
        parts = [named, judge.episode.target, tip]
        if self.block_positions:
            centre = judge.named_state().position
            parts += [centre - tip, judge.goal - centre]
        return np.clip(np.concatenate(parts), -200.0, 200.0).astype(np.float32)

    def feature_scale(self) -> np.ndarray:
        """The one-hot as it is; lengths over the arm's reach."""
        reach = length_scale(self.rig.robot)
        return np.array([1.0] * len(PICKABLE) + [reach] * (self.feature_space().shape[0] - len(PICKABLE)))

    def goal_free_features(self) -> list[int]:
        """The named block and the tool tip (and the block's offset from the tip with
        block_positions); not the target."""
        return [0, 1, 2, 5, 6, 7] + ([8, 9, 10] if self.block_positions else [])

    def achieved_goal(self) -> np.ndarray:
        """The named block's true centre (as panda-gym's pick-and-place gives the object's):
        goal mode is pick-and-place with the truth; the vision task is obs_mode="pixels"."""
        return np.asarray(self.judge.named_state().position, dtype=float)

    def desired_goal(self) -> np.ndarray:
        return self.judge.goal.astype(float)


class VPickEnv(RhinoEnv):
    """RhinoEnv on the vision workcell; the picture is in the observation by default."""

    judge_class = VPickJudge
    view_class = VPickView

    def __init__(self, obs_mode: str = "pixels", action_mode: str = "text",
                 render_mode: str | None = None, control_period: float = 0.05,
                 robot: str | RobotSpec = "rhino_xr3", workcell: str | WorkcellSpec = "vision",
                 **options: Any) -> None:
        super().__init__(obs_mode, action_mode, render_mode, control_period, robot, workcell,
                         **options)
