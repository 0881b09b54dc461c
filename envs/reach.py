"""Reach (chapters 3 and 4): bring the tool tip to a goal drawn inside the work envelope.

The arm starts at hard home; the goal tool configuration w comes from the
seed (a configuration within the motor limits, its tool tip at least 3 cm
above the table). Success: the tool tip within 0.5 cm of the goal position.
The goal is in `info["goal_w"]` and, in state mode, in the task features
(goal position, tool-tip position, their difference; cm).

reward_type="dense" (default): minus the distance in cm / 10 each step, +10 on
success. reward_type="sparse": 0 on success, -1 otherwise.

Version History:
* v0: initial release.
"""
from __future__ import annotations

import numpy as np
from gymnasium import spaces

from rhino_gym.envs.base import Layout, RhinoEnv
from rhino_gym.kinematics import random_configurations, tool_configuration, tool_pose

SUCCESS_DISTANCE = 0.5  # cm
MIN_HEIGHT = 3.0  # cm of the goal's tool tip above the table
GOAL_SPREAD = 0.5  # fraction of each motor's range about home the goals are drawn from


class ReachEnv(RhinoEnv):
    """Reach a goal tool position from hard home."""

    def __init__(self, reward_type: str = "dense", **kwargs) -> None:
        if reward_type not in ("dense", "sparse"):
            raise ValueError(f"reward_type must be 'dense' or 'sparse', got {reward_type!r}")
        self.reward_type = reward_type
        self.goal_w = np.zeros(6)
        super().__init__(**kwargs)

    def _layout(self, rng: np.random.Generator) -> Layout:
        robot = self.robot
        while True:
            q = random_configurations(robot, rng, 1, GOAL_SPREAD)[0]
            pose = tool_pose(q, robot)
            if pose[2, 3] >= MIN_HEIGHT and np.hypot(*pose[:2, 3]) >= 10.0:
                self.goal_w = tool_configuration(q, robot)
                return Layout(robot.q_home.copy())

    def _task_space(self) -> spaces.Box:
        return spaces.Box(-200.0, 200.0, (9,), np.float32)

    def _task_features(self) -> np.ndarray:
        tip = self.world.tool_pose()[:3, 3]
        goal = self.goal_w[:3]
        return np.concatenate([goal, tip, goal - tip]).astype(np.float32)

    def distance(self) -> float:
        """Tool tip to goal position, cm."""
        return float(np.linalg.norm(self.world.tool_pose()[:3, 3] - self.goal_w[:3]))

    def _is_success(self) -> bool:
        return self.distance() <= SUCCESS_DISTANCE

    def _reward(self, success: bool) -> float:
        if self.reward_type == "sparse":
            return 0.0 if success else -1.0
        return -self.distance() / 10.0 + (10.0 if success else 0.0)

    def _info(self, success: bool | None = None, failure: str | None = None) -> dict:
        info = super()._info(success, failure)
        info["goal_w"] = self.goal_w.copy()
        return info
