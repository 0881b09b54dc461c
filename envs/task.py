"""A task: what one lab project asks of the arm, read off a Rig.

The Rig is the robot (world, controller, servo); a task adds the project: the
layout drawn from the seed, the features an agent sees, the reward, and the
success and failure tests. RhinoEnv joins a Rig and a task into a Gymnasium
env; the serial device and the grader use the same task's success test on
the same Rig, so all three judge alike.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from rhino_gym.controller import Event
from rhino_gym.envs.goal import length_scale
from rhino_gym.sim import Layout, Rig


class Task:
    """The free workcell: the arm at hard home, no goal. Projects subclass it.

    A task with a goal (for `obs_mode="goal"`) sets `goal_points` (how many 3-D
    points its goal has) and `goal_threshold` (cm: each point this near its
    place reaches the goal) and answers `achieved_goal` and `desired_goal`.
    """

    goal_points = 0
    goal_threshold = 0.0  # cm
    reward_type = "dense"

    def __init__(self, rig: Rig) -> None:
        self.rig = rig

    def layout(self, rng: np.random.Generator) -> Layout:
        """The world at reset, drawn from the seeded generator."""
        return Layout(self.rig.robot.q_home.copy())

    def on_reset(self) -> None:
        """Forget the last episode's bookkeeping (called after the Rig is reset)."""

    def observe(self, events: list[Event]) -> None:
        """Watch the controller's events as they happen (stalls, faults)."""

    def feature_space(self) -> spaces.Box:
        return spaces.Box(-1.0, 1.0, (0,), np.float32)

    def features(self) -> np.ndarray:
        """The task's own numbers in the state observation."""
        return np.zeros(0, np.float32)

    def feature_scale(self) -> np.ndarray | float:
        """What each feature is divided by for `normalize=True` (one number or one each):
        by default the arm's reach, for features that are lengths in cm."""
        return length_scale(self.rig.robot)

    def goal_free_features(self) -> list[int]:
        """Which features stay in goal mode's `observation`: those that do not depend on the
        desired goal. HER puts other goals in `desired_goal`; a feature computed from the
        episode's own goal would tell the network a different one."""
        return []

    def achieved_goal(self) -> np.ndarray:
        """cm: where the goal's points are now (goal_points x 3, flat)."""
        raise NotImplementedError(f"{type(self).__name__} has no goal")

    def desired_goal(self) -> np.ndarray:
        """cm: where the goal's points should be (goal_points x 3, flat)."""
        raise NotImplementedError(f"{type(self).__name__} has no goal")

    def reward(self, success: bool) -> float:
        """This step's reward; `success` is this step's is_success(), computed once."""
        return 0.0

    def is_success(self) -> bool:
        return False

    def failure(self) -> str | None:
        """A reason the episode cannot succeed any more, or None."""
        return None

    def info(self) -> dict[str, Any]:
        """Task entries added to the env's info dict."""
        return {}
