"""Pick's agent view: the feeder, the targets, the tip; the goal is the queued blocks' centres."""
from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from rhino_gym.envs.goal import REWARD_TYPES, length_scale
from rhino_gym.envs.pick.judge import PickJudge
from rhino_gym.envs.view import AgentView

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
        tip = self.rig.world.tool_pose()[:3, 3]
        parts = [judge.feeder.pick_centre, np.ravel(targets), judge.filled(), tip, [held]]
        if self.block_guidance:
            parts += self.guidance(tip)
        return np.clip(np.concatenate(parts), -200.0, 200.0).astype(np.float32)

    def guidance(self, tip: np.ndarray) -> list[np.ndarray]:
        """[one-hot of the block the work is on (the last: none left), its centre minus the
        tip (cm), (cos k d, sin k d)]: d the turn from the fingers' closing line to the one its
        target wants (across the block's y axis at the target's yaw), k the block's symmetry
        order (4 for a cube), so every grip that places it the same way reads the same."""
        judge = self.judge
        k = judge.handled()
        which = np.zeros(4)
        which[min(k, 3)] = 1.0
        if k >= min(len(judge.blocks), len(judge.targets)):
            return [which, np.zeros(3), np.array([1.0, 0.0])]
        sx, sy, _ = judge.feeder.block_size
        order = 4 if abs(sx - sy) < 1e-6 else 2
        closing = self.rig.world.tool_pose()[:3, 1]
        wanted = math.radians(judge.targets[k][3]) + math.pi / 2
        turn = order * (wanted - math.atan2(closing[1], closing[0]))
        return [which, judge.centre(judge.blocks[k]) - tip, np.array([math.cos(turn), math.sin(turn)])]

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
