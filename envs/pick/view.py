"""Pick's agent view: the feeder, the targets, the tool tip; the goal is the queued blocks' centres."""
from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from rhino_gym.envs.goal import REWARD_TYPES, length_scale
from rhino_gym.envs.pick.judge import PickJudge
from rhino_gym.envs.view import AgentView


class PickView(AgentView):
    """The pick centre, the targets and which are filled, the tip and whether a block is held;
    the goal's points are the first three queued blocks' centres."""

    goal_points = 3  # each target's block centre (Pick has three targets)
    reward_types = REWARD_TYPES
    judge: PickJudge

    def feature_space(self) -> spaces.Box:
        return spaces.Box(-200.0, 200.0, (22,), np.float32)

    def features(self) -> np.ndarray:
        judge = self.judge
        targets = [[x, y, z, math.radians(yaw)] for x, y, z, yaw in judge.targets]
        held = 1.0 if judge.held_block() else 0.0
        return np.concatenate([judge.feeder.pick_centre, np.ravel(targets), judge.filled(),
                               self.rig.world.tool_pose()[:3, 3], [held]]).astype(np.float32)

    def feature_scale(self) -> np.ndarray:
        """cm over the arm's reach; the yaws (rad) over pi; the flags as they are."""
        reach = length_scale(self.rig.robot)
        target = [reach, reach, reach, math.pi]
        return np.array([reach] * 3 + target * self.goal_points + [1.0] * self.goal_points
                        + [reach] * 3 + [1.0])

    def goal_free_features(self) -> list[int]:
        return [0, 1, 2, 18, 19, 20, 21]  # the pick centre, the tool tip, held (not targets, filled)

    def achieved_goal(self) -> np.ndarray:
        """The centres of the first blocks in the queue, one per target: the feeder presents
        them in that order, so the k-th block picked is the k-th in the queue."""
        return np.concatenate([self.judge.centre(name) for name in self.judge.blocks[:self.goal_points]])

    def desired_goal(self) -> np.ndarray:
        return np.ravel([t[:3] for t in self.judge.targets]).astype(float)
