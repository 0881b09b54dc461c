"""ThreadView: what an agent is shown of the threading board (the frames, the rod, the
guidance toward the next opening, the progress) and its goal point, the rod's tip."""
from __future__ import annotations

import numpy as np
from gymnasium import spaces

from rhino_gym.envs.goal import REWARD_TYPES, length_scale
from rhino_gym.envs.thread.geometry import DEPTH
from rhino_gym.envs.thread.judge import ThreadJudge
from rhino_gym.envs.view import AgentView


class ThreadView(AgentView):
    """The frames, the rod, the guidance toward the next opening and the progress."""

    goal_points = 1  # the rod's tip, wanted DEPTH past the next opening's plane on its axis
    reward_types = REWARD_TYPES
    judge: ThreadJudge

    # -- what an agent is told ---------------------------------------------------------------
    def _guidance(self, tip: np.ndarray) -> tuple[float, float]:
        """(distance of the rod's tip from the next axis, shortfall to DEPTH past its plane),
        cm; zeros once all are threaded."""
        judge = self.judge
        if judge.tracker.complete:
            return 0.0, 0.0
        opening = judge.board.openings[judge.tracker.next]
        offset = tip - opening.c
        along = float(offset @ opening.a)
        lateral = float(np.linalg.norm(offset - along * opening.a))
        return lateral, max(0.0, DEPTH - along)

    def feature_space(self) -> spaces.Box:
        return spaces.Box(-200.0, 200.0, (6 * self.judge.count + 10,), np.float32)

    def features(self) -> np.ndarray:
        judge = self.judge
        tip, axis = judge.rod_pose()
        lateral, short = self._guidance(tip)
        poses = [value for opening in judge.board.openings for value in (*opening.centre, *opening.axis)]
        return np.array([*poses, *tip, *axis, lateral, short, judge.tracker.next / judge.count,
                         1.0 if judge.tracker.touches else 0.0], dtype=np.float32)

    def feature_scale(self) -> np.ndarray:
        """Centres, tip and guidance lengths over the arm's reach; unit axes and flags as they are."""
        reach = length_scale(self.rig.robot)
        per_opening = [reach] * 3 + [1.0] * 3
        return np.array(per_opening * self.judge.count + [reach] * 3 + [1.0] * 3
                        + [reach, reach, 1.0, 1.0])

    def goal_free_features(self) -> list[int]:
        """The frames, the rod and progress; not the guidance toward the next opening."""
        n = 6 * self.judge.count
        return [*range(n + 6), n + 8, n + 9]

    def achieved_goal(self) -> np.ndarray:
        return self.judge.rod_pose()[0].copy()

    def desired_goal(self) -> np.ndarray:
        """DEPTH past the next opening's plane on its axis (the last opening's once all are)."""
        judge = self.judge
        opening = judge.board.openings[min(judge.tracker.next, judge.count - 1)]
        return np.asarray(opening.c + DEPTH * opening.a, dtype=float)
