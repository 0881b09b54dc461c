"""Pick's expert: chapter 5.1's four points for every block, read from the state now.

The points are the book's: the lift-off point (NU cm out of the chute along
the floor's normal, the tool along that normal reversed, the fingers closing
across the chute), the pick point, then over the target and down. Which of
them the tool is going to follows from the state alone, as for VPick's expert
(DAgger's labeller must answer in any state the learner reaches, and a phase
kept in the expert answers for the state its phase machine is in):

* a block held between both fingers at its width: still in the chute's
  corridor, back out along the normal; out of it, carry the block's centre
  to its target (up, around the base on arcs, down as it nears), and let go
  once it is there; a stall on A (the fingers squeezing) is eased a count;
* the fingers low over a placed block: open, then straight up;
* otherwise, the next block (the first target not filled: the front block of
  the queue): on the corridor's line, turned to the pick pitch and the
  chute's closing line, the fingers open, in along the normal; at the pick
  point close; anywhere else, to the lift-off point.

Every leg's target lies on its line (a carrot from the tip's foot on it), so
a tip pushed off the line (a clone's error) is brought back to it.

Version 0 was a phase machine with counters (50 of 50 seeds); its clones
failed every seed, its phase being nowhere in the observation.
"""
from __future__ import annotations

import math

import gymnasium
import numpy as np

from rhino_gym.controller import CHANNELS
from rhino_gym.experts.base import Expert
from rhino_gym.experts.motion import closing_yaw, pitch_for, tool_down_action, tool_pitch, wrap
from rhino_gym.experts.vpick import FUNNEL, arc_step

GRIP_DEPTH = 0.65  # cm: the tool tip below the block's centre when gripping
NU = 4.0  # cm from the pick point back along the approach: the lift-off point
SAFE_ABOVE = 4.0  # cm over the top of the highest target while crossing
PLACE_LIFT = 0.2  # cm: the block's centre over its target's when let go
NEAR = 0.25  # cm: a point reached
CARROT = 1.5  # cm along a corridor leg ahead of the tip's foot on it
ON_LINE = 0.8  # cm off the corridor's line: going in (wider: brought back to the line first)
ON_PITCH = 0.1  # rad of the tool's pitch from the pick pitch, going in
ON_YAW = math.radians(5.0)  # of the closing line from across the chute, going in
CORRIDOR = 1.5  # cm off the line, closer than NU - NEAR to the pick point: still in the chute
OPEN = 0.05  # cm of closure: the fingers open
HELD_LOW = 0.02  # cm of closure short of the block's width that still holds it
MISSED = 0.3  # cm of closure past the block's width: closed on nothing
PLACED = 0.5  # cm of the block's centre from its target's (x, y): over it
RELEASE = 0.15  # cm of the block's centre over PLACE_LIFT: low enough to let go (a fall under 0.5)
LEAVE = 3.0  # cm of the tip from over a placed target: rise before going on
A = CHANNELS.index("A")


class PickExpert(Expert):
    """Markov in the state: no phase, no counters."""

    def act(self, env: gymnasium.Env) -> np.ndarray:
        unwrapped = env.unwrapped
        judge, world = unwrapped.judge, unwrapped.rig.world
        f = judge.feeder
        normal = np.array(f.normal)
        pick_point = np.array(f.pick_centre) - GRIP_DEPTH * normal
        pick_pitch = pitch_for(pick_point, -normal)
        pick_yaw = math.atan2(f.across[1], f.across[0])
        square = abs(f.block_size[0] - f.block_size[1]) < 1e-6
        symmetry = math.pi / 2 if square else math.pi
        tip = world.tool_pose()[:3, 3]
        pitch_now = tool_pitch(env)
        closure = world.finger_closure()
        grip = unwrapped.robot.gripper.open_half_gap - f.block_size[1] / 2
        top = max(t[2] for t in judge.targets) + f.block_size[2] / 2
        safe_z = top + SAFE_ABOVE + 3.0
        along = float((tip - pick_point) @ normal)
        off = float(np.linalg.norm(tip - pick_point - along * normal))
        held = judge.held_block()
        if held is not None and closure >= grip - HELD_LOW:
            k = judge.blocks.index(held)
            if k >= len(judge.targets):  # a block no target wants (a learner took it): let go
                return tool_down_action(env, tip.copy(), None, -1.0)
            if along < NU - NEAR and off < CORRIDOR:  # back out of the chute along the normal
                target = pick_point + min(NU, along + CARROT) * normal
                action = tool_down_action(env, target, pick_yaw, 0.0, math.pi, pick_pitch)
            else:
                action = self._carry(env, judge, tip, k, safe_z, symmetry)
            if unwrapped.rig.controller.stalled()[A]:
                action = _with_gripper(env, action, -1.0 / unwrapped._tool.gripper_counts)
            return action
        filled = judge.filled()
        for k, target in enumerate(judge.targets):  # low over a placed block: open, then up
            if (filled[k] or self._released(judge, k)) and tip[2] < safe_z - NEAR \
                    and math.hypot(tip[0] - target[0], tip[1] - target[1]) <= LEAVE:
                if closure > OPEN:
                    return tool_down_action(env, tip.copy(), None, -1.0)
                return tool_down_action(env, np.array([*tip[:2], safe_z]), None)
        if all(filled):  # done: clear of everything
            return tool_down_action(env, np.array([*tip[:2], top + 3.0]), None, -1.0 if closure > OPEN else 0.0)
        at_pick = along <= NEAR and off <= NEAR
        lined_up = (off <= ON_LINE and -NEAR <= along <= NU + 1.0
                    and abs(pitch_now - pick_pitch) <= ON_PITCH
                    and abs(wrap(pick_yaw - closing_yaw(env), math.pi)) <= ON_YAW)
        if at_pick or (lined_up and closure <= OPEN):
            if at_pick and closure < grip + MISSED:  # at the pick point: close on the block
                return tool_down_action(env, pick_point, pick_yaw, 1.0, math.pi, pick_pitch)
            target = pick_point + max(0.0, along - CARROT) * normal  # in along the normal
            gripper = -1.0 if closure > OPEN else 0.0
            return tool_down_action(env, target, pick_yaw, gripper, math.pi, pick_pitch)
        lift_off = pick_point + NU * normal
        gripper = -1.0 if closure > OPEN else 0.0
        if along < NU and off < CORRIDOR:  # in the chute off the line: out along the normal
            target = pick_point + min(NU, along + CARROT) * normal
        else:
            target = lift_off
        return tool_down_action(env, target, pick_yaw, gripper, math.pi, pick_pitch)

    @staticmethod
    def _released(judge, k: int) -> bool:
        """Block k rests over its target, low enough to have been let go (not yet filled
        while a finger still touches it)."""
        centre, target = judge.centre(judge.blocks[k]), judge.targets[k]
        return (math.hypot(centre[0] - target[0], centre[1] - target[1]) <= PLACED
                and centre[2] - target[2] <= RELEASE + PLACE_LIFT)

    def _carry(self, env, judge, tip: np.ndarray, k: int, safe_z: float, symmetry: float):
        """Block k's centre to its target: up, across on arcs, down as it nears; let go there."""
        x, y, z, yaw = judge.targets[k]
        centre = judge.centre(judge.blocks[k])
        place_yaw = math.radians(yaw) + math.pi / 2  # the grip runs along the block's y axis
        to_goal = math.hypot(centre[0] - x, centre[1] - y)
        if to_goal <= PLACED and centre[2] - z <= RELEASE + PLACE_LIFT:  # there: let go
            return tool_down_action(env, tip.copy(), None, -1.0)
        place = np.array([x, y]) + tip[:2] - centre[:2]
        low = z + PLACE_LIFT + tip[2] - centre[2]  # the tip's height with the block let go
        height = low + min(safe_z - low, FUNNEL * max(0.0, to_goal - NEAR))
        share = min(1.0, max(0.0, (tip[2] - (safe_z - 2.0)) / 1.0)) if to_goal > 3.0 else 1.0
        across = place if to_goal <= 3.0 else arc_step(tip, place)
        target = np.array([*(tip[:2] + share * (across - tip[:2])), height])
        return tool_down_action(env, target, place_yaw, 0.0, symmetry)


def _with_gripper(env: gymnasium.Env, action: np.ndarray, gripper: float) -> np.ndarray:
    axes = env.unwrapped._tool.axes
    action = np.array(action, dtype=np.float32)
    action[axes.index("gripper")] = gripper
    return action
