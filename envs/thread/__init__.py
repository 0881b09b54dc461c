"""Thread (chapter 5.4): pass a rod held in the gripper through square openings, in order.

## Description
The gripper holds a rod (a cylinder 0.4 cm in radius, fixed to the tool: it
runs from 3 cm behind the tool tip, between the closed fingers, to 8 cm past
it along the approach vector). Three square frames hang in the work envelope
at poses hidden per seed: each frames a 2 cm square hole (bars 1 cm wide and
1 cm deep) about its centre, its axis a unit vector in the vertical plane
through the base axis and the centre (the only directions a five-axis arm can
point its tool), pointing out from the arm, drawn 10 to 90 degrees below the
horizontal (about 20 to 90 once the reach checks have had their say). The
frames stand at base angles 38 to 55 degrees apart and are to be threaded in
the order given, from one side of the envelope to the other. An opening is
threaded when the rod's tip goes in through the hole along its axis (the rod
within 15 degrees of it) and on to 3 cm past the frame's plane with the rod
still through the hole (a poke that backs out counts nothing); the clearance between the rod and the bars is 0.6 cm, so the rod
has to go in along the axis: a straight line of the tool tip with the
approach held (chapter 5.4's straight-line motion). Each seed's frames are
chosen so that the straight line through each opening, from the rod's tip
`STANDOFF` (6) cm before its plane to `DEPTH` (4) cm past it, and the straight
lines from the start to the first standoff point and between standoff points
(pitch interpolated), are reachable with margin and keep every part of the
arm and rod 1 cm clear of every frame (docs/thread.md).

The frames' poses are not hidden from an agent: `info["openings"]` has one
line per opening (`cx cy cz ax ay az`, cm and a unit vector) and, in state
mode, the task features hold them.

## Action Space
As every RhinoEnv: `Text(512)` of controller commands, `action_mode="counts"`
a `Box(-1, 1, (6,))` for channels F, E, D, C, B, A, or `action_mode="tool"`
a tool-tip velocity (docs/envs.md).

## Observation Space
`obs_mode="state"`: the RhinoEnv Dict, whose `task` entry is
`Box(-200, 200, (6n + 10,))` for n openings: each opening's centre and axis,
the rod's tip, the rod's axis, the rod tip's distance from the next opening's
axis and how far it is short of `DEPTH` cm past that opening's plane (both 0
once all are threaded), the fraction threaded, and 1 once anything touched a
frame; with `route_guidance=True` 14 more: the route's leg ends around the
tool tip (the next opening's standoff point minus the tip, its axis and
pitch; the last threaded opening's, or the start's, the same way), a
function of the frames' poses and the progress.

`obs_mode="goal"`: `observation` (the normalized state in one vector, less
the features that depend on the desired goal),
`achieved_goal` (the rod's tip; desired: `DEPTH` (4 cm) past the next opening's plane on its axis; points over the arm's reach) and
`desired_goal`; `compute_reward` is the step reward, sparse by default, with a
threshold of 1 cm (docs/envs.md). `normalize=True` scales the state Dict to
[-1, 1].

## Rewards
One function of the achieved goal (the rod's tip) and the desired goal
(`DEPTH` cm past the next opening's plane on its axis), the same in every
mode and goal mode's `compute_reward`: `reward_type="dense"` (the default
but in goal mode): minus the distance in cm / 10, with no bonus on success;
`"sparse"` (goal mode's default): 0 with the tip within 1 cm of that point,
-1 otherwise. A step's reward takes the tip after the step against the goal
of the observation the action was taken from (the goal moves on to the next
opening once one is threaded). A touch or a wrong opening is in `info` and
ends the episode outside goal mode; it costs nothing in the reward.

## Starting State
The arm at hard home (tool pointing straight down), the fingers closed on the
rod.

## Episode End
Terminated on success: every opening threaded in order and nothing of the arm
or rod ever touched a frame (a PyBullet contact point within 0.05 cm).
Terminated as a failure on the first touch, on threading an opening out of
order, or on going through one against its axis. Truncated after 1200 steps
(60 s).

## Arguments
`openings` (1 to 4, default 3), `reward_type`, `route_guidance` (False); and
RhinoEnv's arguments.

## Version History
* v0: initial release; `obs_mode="goal"` and `normalize=True` added, and counts
  and tool actions bounded by the error counters, before the first published
  release (0.1.0).
* v0 (unreleased): one reward in every mode, goal mode's: the state-mode dense
  reward (the axis distance, depth shortfall and misalignment, +2 a thread, -5
  on a failure, +10 on success) is now minus the rod tip's distance from the
  goal point / 10, as goal mode's.
* v0 (unreleased): the goal learning setup (`RhinoGym/ThreadGoal-v0`) shows its goal points in
  decimetres (`goal_unit=10.0`) instead of over the arm's reach; rewards and
  success unchanged.
* v0 (unreleased): `route_guidance` added, and `RhinoGym/ThreadGoal-v0` shows it (a
  clone given the frames' poses alone did not learn the route's geometry from 500
  expert episodes: 0 of 20 fresh seeds). Rewards and success unchanged.
"""
from __future__ import annotations

from rhino_gym.envs.base import RhinoEnv
from rhino_gym.envs.thread.geometry import (AXIS_TOLERANCE, BAR, DEPTH, FRAME_DEPTH, HOLE, PASS_DEPTH,
                                            ROD_GRIP, ROD_LENGTH, ROD_RADIUS, STANDOFF, Opening,
                                            approach_for, pitch_of)
from rhino_gym.envs.thread.judge import ThreadJudge
from rhino_gym.envs.thread.route import (BAR_RADIUS, CLEARANCE, ELEVATION, FLOOR, LOW_PARTS,
                                         MAX_ATTEMPTS, MAX_JOINT_STEP, MIDDLE, PART_NAMES,
                                         PART_RADII, RING_HEIGHT, RING_RADIUS, SAMPLE, SPACING, Board,
                                         Leg, clearances, leg_configurations, part_capsules,
                                         random_board, route_ok, segment_distance)
from rhino_gym.envs.thread.scene import (FRAME_COLOURS, ROD_COLOUR, ROD_HOLD, ROD_MASS, TOUCH,
                                         attach_rod, build_frame, frame_contacts, rod_tip)
from rhino_gym.envs.thread.tracker import Crossing, ThreadTracker, Touch
from rhino_gym.envs.thread.view import ThreadView
from rhino_gym.sim.world import CM  # cm to PyBullet's metres


class ThreadEnv(RhinoEnv):
    judge_class = ThreadJudge
    view_class = ThreadView


__all__ = ["ThreadEnv", "ThreadJudge", "ThreadView", "ThreadTracker", "Touch", "Crossing",
           "Opening", "Board", "Leg", "approach_for", "pitch_of", "part_capsules",
           "segment_distance", "leg_configurations", "clearances", "route_ok", "random_board",
           "build_frame", "attach_rod", "rod_tip", "frame_contacts", "CM", "ROD_LENGTH",
           "ROD_GRIP", "ROD_RADIUS", "ROD_MASS", "ROD_HOLD", "HOLE", "BAR", "FRAME_DEPTH",
           "STANDOFF", "DEPTH", "PASS_DEPTH", "AXIS_TOLERANCE", "CLEARANCE", "FLOOR", "TOUCH",
           "RING_RADIUS", "RING_HEIGHT", "ELEVATION", "SPACING", "MIDDLE", "SAMPLE",
           "MAX_JOINT_STEP", "FRAME_COLOURS", "ROD_COLOUR", "MAX_ATTEMPTS", "BAR_RADIUS",
           "PART_RADII", "PART_NAMES", "LOW_PARTS"]
