"""Pick's agent view: the feeder, the targets, the tip; the goal is the queued blocks' centres."""
from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from rhino_gym.envs.goal import REWARD_TYPES, length_scale
from rhino_gym.envs.pick.judge import PickJudge
from rhino_gym.envs.view import AgentView, closing_turn

BASE_FEATURES = 22
GUIDANCE_FEATURES = 4 + 3 + 2  # which block (one-hot, or none), its offset from the tip, the turn


class PickView(AgentView):
    """The pick centre, the targets and which are filled, the tip and whether a block is held;
    the goal's points are the first three queued blocks' centres. With `block_guidance`, the
    block the work is on: which (the one held, else the feeder's front one), its centre
    from the tip, and the turn of the fingers to its target's yaw."""

    goal_points = 3  # each target's block centre (Pick has three targets)
    reward_types = REWARD_TYPES
    options = ("reward_type", "block_guidance")
    judge: PickJudge

    def __init__(self, judge: PickJudge, reward_type: str = "dense",
                 block_guidance: bool = False) -> None:
        super().__init__(judge, reward_type)
        self.block_guidance = bool(block_guidance)

    def _size(self) -> int:
        return BASE_FEATURES + (GUIDANCE_FEATURES if self.block_guidance else 0)

    def feature_space(self) -> spaces.Box:
        return spaces.Box(-200.0, 200.0, (self._size(),), np.float32)

    def features(self) -> np.ndarray:
        judge = self.judge
        targets = [[x, y, z, math.radians(yaw)] for x, y, z, yaw in judge.targets]
        held = 1.0 if judge.held_block() else 0.0
        pose = self.rig.world.tool_pose()
        parts = [judge.feeder.pick_centre, np.ravel(targets), judge.filled(), pose[:3, 3], [held]]
        if self.block_guidance:
            parts += self.guidance(pose)
        return np.clip(np.concatenate(parts), -200.0, 200.0).astype(np.float32)

    def guidance(self, pose: np.ndarray) -> list[np.ndarray]:
        """[one-hot of the block the work is on (the last: none left), its centre minus the
        tip (cm), closing_turn of the fingers to the line its target wants (across the
        block's y axis at the target's yaw)], from the tool pose (4x4, cm)."""
        judge = self.judge
        k = judge.handled()
        which = np.zeros(4)
        which[min(k, 3)] = 1.0
        if k >= min(len(judge.blocks), len(judge.targets)):
            return [which, np.zeros(3), np.array([1.0, 0.0])]
        wanted = math.radians(judge.targets[k][3]) + math.pi / 2
        return [which, judge.centre(judge.blocks[k]) - pose[:3, 3],
                closing_turn(wanted, pose[:3, 1], judge.feeder.block_size)]

    def feature_scale(self) -> np.ndarray:
        """cm over the arm's reach; the yaws (rad) over pi; the flags and the turn as they are."""
        reach = length_scale(self.rig.robot)
        target = [reach, reach, reach, math.pi]
        scale = ([reach] * 3 + target * self.goal_points + [1.0] * self.goal_points
                 + [reach] * 3 + [1.0])
        if self.block_guidance:
            scale += [1.0] * 4 + [reach] * 3 + [1.0] * 2
        return np.array(scale)

    def goal_free_features(self) -> list[int]:
        """The pick centre, the tool tip, held (not targets, filled); with block_guidance all
        of it (which block, its offset from the tip, the turn to its target's yaw: the yaw is
        no part of the goal, whose points are centres)."""
        return [0, 1, 2, 18, 19, 20, 21] + list(range(BASE_FEATURES, self._size()))

    def achieved_goal(self) -> np.ndarray:
        """The centres of the first blocks in the queue, one per target: the feeder presents
        them in that order, so the k-th block picked is the k-th in the queue."""
        return np.concatenate([self.judge.centre(name) for name in self.judge.blocks[:self.goal_points]])

    def desired_goal(self) -> np.ndarray:
        return np.ravel([t[:3] for t in self.judge.targets]).astype(float)
