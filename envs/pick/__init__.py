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
cm) and whether a block is held between both fingers (1). With
`block_guidance=True` (the learning setup's), 9 more, `Box(-200, 200, (31,))`:
the block the work is on as a one-hot of 4 (the one held, else the feeder's
front one; the last: none left to place), its centre minus the tool tip (3,
cm) and (cos k d, sin k d), d the turn from the fingers' closing line to the
one its target wants, k the block's symmetry order (4 for a cube).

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
`arrangement` ("row", "stack", or None for either by seed), `reward_type`,
`block_guidance` (False; the features above, all of them in goal mode's
`observation`: none depends on the goal's points, the target's yaw being no
part of them); and
RhinoEnv's arguments, with `workcell="pick"` as the default. The workcell
must have a feeder pointing along the radial line from the base (within 1
degree): a five-axis arm can point its tool along the chute floor's normal
only there. On the shipped "default" workcell, which has no feeder, the task
loads "pick" (so the serial line and the grader, which make the default
workcell, get the feeder too).

## Layout of this package
`scene` (the workcell, its feeder checked, the targets drawn), `watch` (the
drop and collision watches), `judge` (PickJudge: what the serial line and the
grader see), `view` (PickView: features and goal points), `env` (PickEnv).

## Version History
* v0: initial release; `obs_mode="goal"` and `normalize=True` added, and counts
  and tool actions bounded by the error counters, before the first published
  release (0.1.0).
* v0 (unreleased): one reward in every mode, goal mode's: the state-mode dense
  reward (+1 a target filled, -1 a drop, +10 on success, -0.001 a step) is now
  minus the blocks' summed distance from their targets / 10, as goal mode's.
  The module became a package; every name it exported is still here.
  Its learning setup, `RhinoGym/PickGoal-v0` (goal mode, six tool axes, 0.2 s
  steps), has 600 steps (120 s, this env's own time), not the baseline's 300:
  the expert (rhino_gym.experts.pick) needs 75-100 steps a block, and in 300
  steps left some seeds' third block unplaced.
* v0 (unreleased): the goal learning setup (`RhinoGym/PickGoal-v0`) shows its goal points in
  decimetres (`goal_unit=10.0`) instead of over the arm's reach; rewards and
  success unchanged.
* v0 (unreleased): `block_guidance` added, and on in `RhinoGym/PickGoal-v0`: goal mode's
  observation held neither the targets' yaws nor which block was in hand, and
  a clone of the expert placed no block (0 of 20 seeds). Rewards and success
  unchanged; the option's default leaves Pick-v0 as it was.
"""
from __future__ import annotations

from rhino_gym.envs.pick.env import PickEnv
from rhino_gym.envs.pick.judge import (CLEAR_ABOVE, KNOCK, OPEN_CLOSURE, POSITION_TOL, TILT_TOL,
                                       TOUCHING, YAW_TOL, PickJudge, yaw_error)
from rhino_gym.envs.pick.scene import (APPROACH, ARRANGEMENTS, RADIAL_TOL, REACH_MARGIN,
                                       ROW_SPACING, TARGET_ANGLE, TARGET_RADIUS, WORKCELL,
                                       check_radial, feeder_of, pick_feeder, random_targets,
                                       reachable_with_motor_margin)
from rhino_gym.envs.pick.view import PickView
from rhino_gym.envs.pick.watch import (APART, DROP_FALL, LIFTED, RELEASE_OBSERVATIONS, REST_SPEED,
                                       ReleaseWatch, Watch)

__all__ = ["PickEnv", "PickJudge", "PickView", "ReleaseWatch", "Watch", "WORKCELL", "ARRANGEMENTS",
           "POSITION_TOL", "TILT_TOL", "YAW_TOL", "REST_SPEED", "CLEAR_ABOVE", "OPEN_CLOSURE",
           "LIFTED", "DROP_FALL", "RELEASE_OBSERVATIONS", "KNOCK", "TOUCHING", "APART",
           "RADIAL_TOL", "TARGET_RADIUS", "TARGET_ANGLE", "ROW_SPACING", "REACH_MARGIN", "APPROACH",
           "feeder_of", "check_radial", "pick_feeder", "yaw_error", "random_targets",
           "reachable_with_motor_margin"]
