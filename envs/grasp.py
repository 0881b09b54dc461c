"""GRASP (chapter 2): close the gripper on a block, detect the grasp by polling, clear the stall.

At reset a block (the workcell's first) lies between the open fingers, at a
position and yaw drawn from the seed. Closing the gripper (`A` moves) stalls
the motor on the block: `A?` then answers above 32 and stays steady. The
program must notice the stall and clear it with `AX` before the motor
overheats (the robot file's thermal_limit after the stall is declared).

Success: both fingers on the block, a stall on A was declared and then cleared
by `AX`, A's error counter is back below the stall threshold (a finger
springing back a count or two after `AX` is fine), and no thermal fault happened. A thermal
fault ends the episode as a failure.

Reward: +1 on success, -1 on a thermal fault, -0.001 per step otherwise.

Version History:
* v0: initial release.
"""
from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from rhino_gym.kinematics import inverse_kinematics, tool_pose
from rhino_gym.envs.base import Layout, RhinoEnv
from rhino_gym.workcells import Block

GRASP_HEIGHT = 0.6  # cm: tool tip (finger tips) above the table at reset
BLOCK_X = (26.0, 34.0)
BLOCK_Y = (-6.0, 6.0)
ROLL_RANGE = (-30.0, 30.0)  # degrees of tool roll about soft home's


class GraspEnv(RhinoEnv):
    """Close on a block and handle the stall."""

    def _layout(self, rng: np.random.Generator) -> Layout:
        x, y = rng.uniform(*BLOCK_X), rng.uniform(*BLOCK_Y)
        roll = self.robot.q_home[4] + math.radians(rng.uniform(*ROLL_RANGE))
        w = np.array([x, y, GRASP_HEIGHT, 0.0, 0.0, -math.exp(roll / math.pi)])
        q = inverse_kinematics(w, self.robot)
        closing_axis = tool_pose(q, self.robot)[:3, 1]  # the fingers close along tool y
        yaw = math.atan2(closing_axis[1], closing_axis[0])
        first = self.workcell.blocks[0]
        self.target_block = first.name
        block = Block(first.name, first.size, (x, y), yaw, first.mass, first.colour)
        return Layout(q, 0.0, (block,))

    def _on_reset(self) -> None:
        self.stall_seen = False
        self.stall_cleared = False
        self.thermal_seen = False

    def _observe_events(self, events: list) -> None:
        channel = self.robot.gripper.channel
        for event in events:
            if event.channel != channel:
                continue
            if event.kind == "stall":
                self.stall_seen = True
            elif event.kind == "thermal":
                self.thermal_seen = True
            elif event.kind == "stall-cleared" and "by stop" in event.message and self.stall_seen:
                self.stall_cleared = True

    def _task_space(self) -> spaces.Box:
        return spaces.Box(-200.0, 200.0, (4,), np.float32)

    def _task_features(self) -> np.ndarray:
        """Block centre relative to the tool tip (cm) and the gripper's closure (cm)."""
        block = next(b for b in self.world.block_states() if b.name == self.target_block)
        tip = self.world.tool_pose()[:3, 3]
        return np.array([*(block.position - tip), self.world.finger_closure()], np.float32)

    def block_held(self) -> bool:
        return all(self.world.fingers_touching(self.target_block))

    def _is_success(self) -> bool:
        return (self.stall_cleared and not self.thermal_seen and self.block_held()
                and abs(self.controller.error(self.robot.gripper.channel))
                < self.robot.servo.stall_min_error)

    def _failure(self) -> str | None:
        return "thermal fault on the gripper motor" if self.thermal_seen else None

    def _reward(self, success: bool) -> float:
        if success:
            return 1.0
        return -1.0 if self.thermal_seen else -0.001
