"""Pick's expert: chapter 5.1's four points for every block, through the tool action.

For each target in order: to the lift-off point (4 cm out of the chute along
the floor's normal, the tool along that normal reversed, the fingers closing
across the chute), in to the pick point, close until both fingers touch and
the closure stops changing, back out, up, around the base on arcs
(rhino_gym.experts.vpick.arc_step) to over the target, down until the block's
centre is at the target's (the grip's offset carried), open, up. The feeder,
the queue and the targets are the judge's; the motion is
rhino_gym.experts.motion's proportional steps.
"""
from __future__ import annotations

import math

import gymnasium
import numpy as np

from rhino_gym.experts.base import Expert
from rhino_gym.experts.motion import closing_yaw, pitch_for, tool_down_action, wrap
from rhino_gym.experts.vpick import NEAR, arc_step

GRIP_DEPTH = 0.65  # cm: the tool tip below the block's centre when gripping
NU = 4.0  # cm from the pick point back along the approach: the lift-off point
SAFE_ABOVE = 4.0  # cm over the top of the highest target while crossing
PLACE_LIFT = 0.2  # cm: the block's centre over its target's when let go
OPEN_STEPS = 6
NEAR_YAW = math.radians(2.0)  # the closing line at its yaw
STEADY = 2  # steps the closure must stay put (within CLOSURE_STILL) for a grip
CLOSURE_STILL = 0.01  # cm
EASE_EVERY = 8  # control periods between one-count easings of the grip while carrying: a
#                move on A clears its stall, so the motor never reaches its thermal limit
LOWER_STEPS = 12  # control periods of lowering at most: a block on the table goes no lower
UP = np.array([0.0, 0.0, 1.0])


class PickExpert(Expert):
    """A phase machine over the four points, block after block."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.k, self.phase, self.count, self.last_closure, self.lowering = 0, "out", 0, None, 0

    def act(self, env: gymnasium.Env) -> np.ndarray:
        unwrapped = env.unwrapped
        judge, world = unwrapped.judge, unwrapped.rig.world
        f = judge.feeder
        normal, across = np.array(f.normal), np.array(f.across)
        pick_point = np.array(f.pick_centre) - GRIP_DEPTH * normal
        lift_off = pick_point + NU * normal
        pick_pitch = pitch_for(pick_point, -normal)
        pick_yaw = math.atan2(across[1], across[0])
        square = abs(f.block_size[0] - f.block_size[1]) < 1e-6
        symmetry = math.pi / 2 if square else math.pi
        tip = world.tool_pose()[:3, 3]
        if self.k >= len(judge.targets):
            top = max(t[2] for t in judge.targets) + f.block_size[2] / 2
            return tool_down_action(env, np.array([*tip[:2], top + 3.0]), None)
        name = judge.blocks[self.k]
        x, y, z, yaw = judge.targets[self.k]
        safe_z = max(t[2] for t in judge.targets) + f.block_size[2] / 2 + SAFE_ABOVE + 3.0
        held = judge.fingers_on(name) == 2
        centre = judge.centre(name)
        place_tip = np.array([x, y, z + PLACE_LIFT]) + (tip - centre if held else -GRIP_DEPTH * UP)
        place_yaw = math.radians(yaw) + math.pi / 2  # the grip runs along the block's y axis
        gripper, pitch, want_yaw = 0.0, pick_pitch, pick_yaw
        phase = self.phase
        if phase == "out":  # to the lift-off point
            target = lift_off
            if np.linalg.norm(target - tip) <= NEAR and abs(wrap(pick_yaw - closing_yaw(env), math.pi)) <= NEAR_YAW:
                self.phase = "in"
        elif phase == "in":
            target = pick_point
            if np.linalg.norm(target - tip) <= NEAR:
                self.phase = "close"
        elif phase == "close":
            target, gripper = pick_point, 1.0
            closure = world.finger_closure()
            steady = self.last_closure is not None and abs(closure - self.last_closure) <= CLOSURE_STILL
            self.count = self.count + 1 if steady and held else 0
            self.last_closure = closure
            if self.count >= STEADY:
                self.phase, self.count, gripper = "back", 0, 0.0
        elif phase == "back":
            target = lift_off
            if np.linalg.norm(target - tip) <= NEAR:
                self.phase = "rise"
        elif phase == "rise":
            target = np.array([*tip[:2], safe_z])
            pitch, want_yaw = 0.0, None
            if tip[2] >= safe_z - NEAR:
                self.phase = "across"
        elif phase == "across":
            target = np.array([*arc_step(tip, place_tip[:2]), safe_z])
            pitch, want_yaw = 0.0, place_yaw
            if (math.hypot(*(place_tip[:2] - tip[:2])) <= NEAR
                    and abs(wrap(place_yaw - closing_yaw(env), symmetry)) <= NEAR_YAW):
                self.phase, self.lowering = "lower", 0
        elif phase == "lower":
            target, pitch, want_yaw = place_tip, 0.0, place_yaw
            self.lowering += 1
            if np.linalg.norm(target - tip) <= NEAR or self.lowering > LOWER_STEPS:
                self.phase, self.count = "open", 0
        elif phase == "open":
            target, pitch, want_yaw, gripper = tip.copy(), 0.0, None, -1.0
            self.count += 1
            if self.count > OPEN_STEPS:
                self.phase, gripper = "leave", 0.0
        else:  # "leave": straight up, then the next block
            target, pitch, want_yaw = np.array([*tip[:2], safe_z]), 0.0, None
            if tip[2] >= safe_z - NEAR:
                self.k, self.phase, self.count, self.last_closure = self.k + 1, "out", 0, None
        if phase in ("back", "rise", "across", "lower"):
            self.count += 1
            if self.count % EASE_EVERY == 0:
                gripper = -1.0 / unwrapped._tool.gripper_counts  # one count: clears A's stall
        # At the chute the fingers must close across it (never along it, onto the stop and the
        # next block): the closing line is kept modulo pi there, modulo the block's symmetry after.
        turn = math.pi if phase in ("out", "in", "close", "back") else symmetry
        return tool_down_action(env, target, want_yaw, gripper, turn, pitch)
