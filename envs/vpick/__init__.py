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
centre (ground truth a vision program does without); `grip_yaw=True` adds
two more, (cos k d, sin k d): d the turn from the fingers' closing line to
across the named block, k its symmetry order (2 for the bar, 4 for a square
block), so (1, 0) is a closing line the block can be gripped along.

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
seed; False: the workcell file's camera), `block_positions` (False),
`grip_yaw` (False); and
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
* v0 (unreleased): the goal learning setup (`RhinoGym/VPickGoal-v0`) shows its goal points in
  decimetres (`goal_unit=10.0`) instead of over the arm's reach; rewards and
  success unchanged.
* v0 (unreleased): `grip_yaw` added; `RhinoGym/VPickGoal-v0` shows `block_positions`
  and `grip_yaw` in its observation (the offset and the misalignment its expert turns
  the tool by: without the block's yaw a clone could not close across it, 0 of 20
  seeds). Rewards and success unchanged.
"""
from __future__ import annotations

from typing import Any

from rhino_gym.envs.base import RhinoEnv
from rhino_gym.envs.vpick.episode import (ANGLE, ARM_STRIP, CLEARANCE, RADIUS, REACH_HEIGHTS,
                                          TARGET_MOVE, Episode, draw_episode)
from rhino_gym.envs.vpick.jitter import LIFT, MISS, SHIFT, TILT, TURN, nominal_miss
from rhino_gym.envs.vpick.judge import (CLEAR, DISTURBED, PLACE_TOLERANCE, RESTING, UPRIGHT,
                                        VPickJudge, block_yaw, tilt_degrees)
from rhino_gym.envs.vpick.view import VPickView
from rhino_gym.envs.vpick.watch import DROP_PERIODS, LIFTED, InAirDropWatch
from rhino_gym.envs.vpick.workcell import (DESCRIPTIONS, MARK_COLOUR, MARK_MASS, MARK_SIZE, MARKS,
                                           PICKABLE, is_mark, vpick_workcell)
from rhino_gym.robots import RobotSpec
from rhino_gym.workcells import WorkcellSpec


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


__all__ = ["VPickEnv", "VPickJudge", "VPickView", "InAirDropWatch", "Episode", "draw_episode", "nominal_miss",
           "tilt_degrees", "block_yaw", "vpick_workcell", "is_mark", "PICKABLE", "DESCRIPTIONS", "MARK_SIZE",
           "MARKS", "MARK_COLOUR", "MARK_MASS", "RADIUS", "ANGLE", "CLEARANCE", "ARM_STRIP",
           "TARGET_MOVE", "REACH_HEIGHTS", "SHIFT", "LIFT", "TILT", "TURN", "MISS",
           "PLACE_TOLERANCE", "UPRIGHT", "RESTING", "DISTURBED", "CLEAR", "LIFTED", "DROP_PERIODS"]
