"""VPickView: what an agent is shown of the VPick episode (the named block, the target, the
tip, and with `block_positions` the truth a vision program does without) and its goal point."""
from __future__ import annotations

import numpy as np
from gymnasium import spaces

from rhino_gym.envs.goal import REWARD_TYPES, length_scale
from rhino_gym.envs.view import AgentView
from rhino_gym.envs.vpick.judge import VPickJudge
from rhino_gym.envs.vpick.workcell import PICKABLE


class VPickView(AgentView):
    """Which block is named, the target and the tip (and, with `block_positions`, the block's
    offsets: ground truth a vision program does without); the goal's point is the block's centre."""

    goal_points = 1  # the named block's centre, wanted over the target at its resting height
    reward_types = REWARD_TYPES
    options = ("reward_type", "block_positions")
    judge: VPickJudge

    def __init__(self, judge: VPickJudge, reward_type: str = "dense",
                 block_positions: bool = False) -> None:
        super().__init__(judge, reward_type)
        self.block_positions = bool(block_positions)

    def feature_space(self) -> spaces.Box:
        return spaces.Box(-200.0, 200.0, (14 if self.block_positions else 8,), np.float32)

    def features(self) -> np.ndarray:
        judge = self.judge
        named = np.zeros(len(PICKABLE))
        named[PICKABLE.index(judge.block)] = 1.0
        tip = judge.tip()
        parts = [named, judge.episode.target, tip]
        if self.block_positions:
            centre = judge.named_state().position
            parts += [centre - tip, judge.goal - centre]
        return np.clip(np.concatenate(parts), -200.0, 200.0).astype(np.float32)

    def feature_scale(self) -> np.ndarray:
        """The one-hot as it is; lengths over the arm's reach."""
        reach = length_scale(self.rig.robot)
        return np.array([1.0] * len(PICKABLE) + [reach] * (self.feature_space().shape[0] - len(PICKABLE)))

    def goal_free_features(self) -> list[int]:
        """The named block and the tool tip (and the block's offset from the tip with
        block_positions); not the target."""
        return [0, 1, 2, 5, 6, 7] + ([8, 9, 10] if self.block_positions else [])

    def achieved_goal(self) -> np.ndarray:
        """The named block's true centre (as panda-gym's pick-and-place gives the object's):
        goal mode is pick-and-place with the truth; the vision task is obs_mode="pixels"."""
        return np.asarray(self.judge.named_state().position, dtype=float)

    def desired_goal(self) -> np.ndarray:
        return self.judge.goal.astype(float)
