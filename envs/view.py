"""An agent's view of a lab project: the numbers it is shown and the reward it is paid.

A judge (rhino_gym.envs.judge) says what the project asks and whether it was
done; the serial line and the grader need nothing more. A learning agent
needs more: the project's features in the state observation, their space and
scale, which of them do not depend on the goal, the goal's points for
`obs_mode="goal"`, and a reward. An AgentView answers those from its judge and
the judge's Rig; it changes nothing the judge decides.
"""
from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from rhino_gym.envs.goal import goal_reward, length_scale
from rhino_gym.envs.judge import Judge


class AgentView:
    """No features, no goal, a reward of 0 every step. Projects subclass it.

    A view with a goal (for `obs_mode="goal"`) sets `goal_points` (how many 3-D
    points its goal has) and answers `achieved_goal` and `desired_goal`; the
    judge's `goal_threshold` says when a point is at its place. Its one reward,
    in every mode, is `compute_reward` of those points; a view without a goal
    pays `reward` instead. `options` are the env keywords the view takes
    (RhinoEnv hands it those and the judge the rest).
    """

    goal_points = 0
    reward_types: tuple[str, ...] = ("dense",)
    options: tuple[str, ...] = ("reward_type",)

    def __init__(self, judge: Judge, reward_type: str = "dense") -> None:
        if reward_type not in self.reward_types:
            raise ValueError(f"reward_type must be one of {', '.join(map(repr, self.reward_types))}, "
                             f"got {reward_type!r}")
        self.judge, self.rig, self.reward_type = judge, judge.rig, reward_type

    def on_reset(self) -> None:
        """Forget the last episode (called after the judge's on_reset): a reward paid for
        progress keeps where the last step left off."""

    def feature_space(self) -> spaces.Box:
        return spaces.Box(-1.0, 1.0, (0,), np.float32)

    def features(self) -> np.ndarray:
        """The project's own numbers in the state observation."""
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

    def compute_reward(self, achieved_goal: np.ndarray, desired_goal: np.ndarray) -> np.ndarray:
        """A view with a goal: the reward for any achieved and desired goals (cm), batched over
        leading dimensions, with no bonus (rhino_gym.envs.goal.goal_reward): "dense" minus the
        summed distance over 10 cm, "sparse" 0 with every point within the judge's
        `goal_threshold`, else -1. Every mode's step reward and goal mode's compute_reward."""
        return goal_reward(achieved_goal, desired_goal, 1.0, self.judge.goal_threshold,
                           self.reward_type)

    def reward(self, success: bool) -> float:
        """A view without a goal: this step's reward; `success` is this step's is_success(),
        computed once."""
        return 0.0


def closing_turn(wanted: float, closing: np.ndarray, size) -> np.ndarray:
    """(cos k d, sin k d): d the turn (rad) from the fingers' closing line (`closing`, the
    tool's y axis in the world) to the yaw `wanted`, k a block of `size`'s symmetry order in
    the table's plane (4 square, else 2), so every yaw that grips it the same way reads the
    same and no turn reads (1, 0)."""
    order = 4 if abs(size[0] - size[1]) < 1e-6 else 2
    turn = order * (wanted - math.atan2(closing[1], closing[0]))
    return np.array([math.cos(turn), math.sin(turn)])
