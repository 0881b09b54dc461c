"""HOME (chapter 2): from an unknown pose, find each limit switch and stop at hard home.

The arm starts with each of motors F, E, D, C and B a random 30 to 120 counts
(either way) from hard home, drawn from the seed; the encoders read zero at
the start, so the program cannot know where home is and must find it through
the limit switches (`IA`, `JA`). Success: every arm axis within
`HOME_TOLERANCE` counts of hard home, its switch closed and its error counter
drained (at most one count: gravity may nudge a motor across a count boundary,
which the servo then corrects).

Reward: minus the mean distance from home in hundreds of counts each step,
+10 on success.

Version History:
* v0: initial release.
"""
from __future__ import annotations

from functools import cached_property

import numpy as np
from gymnasium import spaces

from rhino_gym.controller import CHANNELS
from rhino_gym.kinematics import counts_to_joint, tool_pose
from rhino_gym.envs.base import Layout, RhinoEnv

HOME_TOLERANCE = 3  # counts
OFFSET_RANGE = (30, 120)  # counts from hard home, each arm motor
MIN_TOOL_HEIGHT = 12.0  # cm: start poses lower than this are drawn again


class HomeEnv(RhinoEnv):
    """Find hard home through the limit switches."""

    def _layout(self, rng: np.random.Generator) -> Layout:
        n = len(self.robot.motors)
        while True:
            offsets = rng.integers(OFFSET_RANGE[0], OFFSET_RANGE[1] + 1, n) * rng.choice([-1, 1], n)
            q = counts_to_joint(offsets, self.robot)
            if tool_pose(q, self.robot)[2, 3] >= MIN_TOOL_HEIGHT:
                return Layout(q)

    def _task_space(self) -> spaces.Box:
        return spaces.Box(0.0, 1e6, (1,), np.float32)

    def _task_features(self) -> np.ndarray:
        return np.array([self.controller.time], np.float32)

    def home_offsets(self) -> list[int]:
        """True counts from hard home of each arm motor (F, E, D, C, B): ground truth."""
        counts = self.servo.counts
        return [counts[index] for index in self._motor_indices]

    @cached_property
    def _motor_indices(self) -> list[int]:
        return [CHANNELS.index(m.channel) for m in self.robot.motors]

    def _reward(self, success: bool) -> float:
        offsets = self.home_offsets()
        distance = sum(abs(o) for o in offsets) / len(offsets) / 100.0
        return -distance + (10.0 if success else 0.0)

    def _is_success(self) -> bool:
        c = self.controller
        for motor, offset in zip(self.robot.motors, self.home_offsets()):
            index = CHANNELS.index(motor.channel)
            if (abs(offset) > HOME_TOLERANCE or not c.switch_closed[index]
                    or abs(c.channels[index].error) > 1):
                return False
        return True
