"""VPick's expert: a function of what the goal observation holds, so a clone can copy it.

It reads the named block's true pose and the target from the judge (what
`VPickGoal-v0`'s observation shows: the block's centre, its misalignment with
the fingers (`grip_yaw`), the gripper's closure and channel A's stall flag)
and acts through the tool action: rhino_gym.experts.motion's proportional
steps, the tool pointing down, the fingers closing across the block's narrow
side. It keeps no memory: what to do next follows from where the block and
the fingers are now (DAgger's labeller must answer in any state the learner
reaches, and a phase kept in the expert would answer for a state it is not in):

* the block on the target and resting: open the fingers, then rise clear;
* the block between the fingers with the closure at its width (held): up,
  around the base on arcs to over the target, down, the block's centre
  carried there; a stall on A (the fingers squeezing) is eased by one count,
  so the motor never reaches its thermal limit;
* otherwise: over the block, the closing line turned across it, the fingers
  open; down to it; close.

Version 0 of this expert was a phase machine with counters (50 of 50 seeds
too); its clones failed every seed, its phase being nowhere in the observation.
"""
from __future__ import annotations

import math

import gymnasium
import numpy as np

from rhino_gym.controller import CHANNELS
from rhino_gym.envs.vpick import block_yaw
from rhino_gym.experts.base import Expert
from rhino_gym.experts.motion import closing_yaw, tool_down_action, wrap

SAFE_Z = 8.0  # cm of the tip over the table while moving across (over every block)
GRASP_Z = 0.5  # cm: the finger tips over the table when closing
PLACE_LIFT = 0.3  # cm: the block's bottom over the table when let go
NEAR = 0.25  # cm: a waypoint reached
OVER = 0.4  # cm of the tip from over the block's centre: close enough to go down
AROUND = 0.6  # cm of the tip from over the block's centre, low: the fingers either side
LOW = 0.6  # cm over the grasp height: low enough to close (the target is the grasp height,
#           so a clone that stops short of it still closes, the fingers around the block)
ALIGNED = math.radians(3.0)  # of the closing line from across the block: close enough
OPEN = 0.05  # cm of closure: the fingers open
HELD_BAND = (-0.02, 0.2)  # cm of closure about the block's width: the fingers on it
RELEASE_LOW = 0.6  # cm of the block's bottom over the table: low enough to let go
PLACED = 0.5  # cm of the block's centre from the target: there
FUNNEL = 4.0  # cm of height over the grasp (or place) height a cm of miss asks for
TURN_CM = 20.0  # cm of miss a radian of the closing line's misalignment counts as
TURN_STEP = 0.1  # rad of base turn a waypoint ahead while crossing (arcs, not chords)
MIN_RADIUS = 18.0  # cm from the base axis while crossing: a chord passes near the base
A = CHANNELS.index("A")


def arc_step(tip: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """The next point of the way from `tip` to `goal` (x, y) around the base: the base turn
    TURN_STEP at most, the radius toward the goal's by 3 cm a waypoint but never under
    MIN_RADIUS (a waypoint's radius, not the tip's, so the chords do not drift outward)."""
    radius, angle = math.hypot(*tip[:2]), math.atan2(tip[1], tip[0])
    goal_radius, goal_angle = math.hypot(*goal[:2]), math.atan2(goal[1], goal[0])
    turn = wrap(goal_angle - angle, 2 * math.pi)
    if abs(turn) <= TURN_STEP:
        return np.asarray(goal[:2], float)
    angle += math.copysign(TURN_STEP, turn)
    radius = max(MIN_RADIUS, min(goal_radius, radius + 3.0), goal_radius - 3.0)
    return np.array([radius * math.cos(angle), radius * math.sin(angle)])


class VPickExpert(Expert):
    """Markov in what the observation holds: no phase, no counters."""

    def act(self, env: gymnasium.Env) -> np.ndarray:
        unwrapped = env.unwrapped
        judge, world = unwrapped.judge, unwrapped.rig.world
        state = judge.named_state()
        tip = world.tool_pose()[:3, 3]
        width, height = state.size[1], state.size[2]  # the fingers close across y
        symmetry = math.pi / 2 if abs(state.size[0] - width) < 1e-6 else math.pi
        yaw = block_yaw(state.orientation) + math.pi / 2  # the closing line it wants
        centre, goal = np.asarray(state.position, float), judge.goal
        closure, grip = world.finger_closure(), unwrapped.robot.gripper.open_half_gap - width / 2
        between = (math.hypot(*(centre[:2] - tip[:2])) <= 1.0
                   and 0.0 < centre[2] - tip[2] < height)
        held = between and grip + HELD_BAND[0] <= closure <= grip + HELD_BAND[1]
        to_goal = math.hypot(*(centre[:2] - goal[:2]))
        gripper, want_yaw = 0.0, yaw
        if to_goal <= PLACED and centre[2] - height / 2 <= RELEASE_LOW:  # there: let go, rise
            if closure > OPEN and between:
                target, gripper, want_yaw = tip.copy(), -1.0, None
            else:
                target, want_yaw = np.array([*tip[:2], height + 3.0]), None
        elif held:  # carry the block's centre to the target: up, across, down as it nears
            place = goal[:2] + tip[:2] - centre[:2]
            low = GRASP_Z + PLACE_LIFT
            z = low + min(SAFE_Z - low, FUNNEL * max(0.0, to_goal - NEAR))
            # across only as high as it has risen (nothing dragged over the table)
            share = min(1.0, max(0.0, (tip[2] - low) / (SAFE_Z - low - 1.0)))
            across = place if to_goal <= 3.0 else arc_step(tip, place)
            target = np.array([*(tip[:2] + share * (across - tip[:2])), z])
            if unwrapped.rig.controller.stalled()[A]:
                gripper = -1.0 / unwrapped._tool.gripper_counts  # one count: clears A's stall
        else:  # to the block: down a funnel over it as the tip nears and the line turns across
            off = math.hypot(*(centre[:2] - tip[:2]))
            turn = abs(wrap(yaw - closing_yaw(env), symmetry))
            miss = max(0.0, off - OVER) + max(0.0, turn - ALIGNED) * TURN_CM
            z = GRASP_Z + min(SAFE_Z - GRASP_Z, FUNNEL * miss)
            target = np.array([*centre[:2], z])
            around = off <= AROUND and tip[2] <= GRASP_Z + LOW  # the fingers either side of it
            if closure > grip + HELD_BAND[1] or (closure > OPEN and not around):
                gripper = -1.0  # open: closed on nothing, or partly closed away from it
            elif around and miss == 0.0:
                gripper = 1.0  # down and over it, turned across it: close
        return tool_down_action(env, target, want_yaw, gripper, symmetry)
