"""ThreadView: what an agent is shown of the threading board (the frames, the rod, the
guidance toward the next opening, the progress) and its goal point, the rod's tip."""
from __future__ import annotations

import numpy as np
from gymnasium import spaces

from rhino_gym.envs.goal import REWARD_TYPES, length_scale
from rhino_gym.envs.thread.geometry import DEPTH
from rhino_gym.envs.thread.judge import ThreadJudge
from rhino_gym.envs.view import AgentView

GUIDANCE = 14  # route_guidance's features


class ThreadView(AgentView):
    """The frames, the rod, the guidance toward the next opening and the progress."""

    goal_points = 1  # the rod's tip, wanted DEPTH past the next opening's plane on its axis
    reward_types = REWARD_TYPES
    options = ("reward_type", "route_guidance")
    judge: ThreadJudge

    def __init__(self, judge: ThreadJudge, reward_type: str = "dense",
                 route_guidance: bool = False) -> None:
        super().__init__(judge, reward_type)
        self.route_guidance = bool(route_guidance)

    def guidance(self) -> np.ndarray:
        """Board.route's leg ends around the tool tip, cm and rad: the next opening's standoff
        point minus the tip, its axis and pitch; the last threaded opening's standoff minus
        the tip, its axis and pitch (the start's tip, no axis and the start's pitch before
        the first). A function of the frames' poses and the progress, which the observation
        holds anyway: it spares a learner the route's geometry, not a secret."""
        judge = self.judge
        openings, n = judge.board.openings, judge.tracker.next
        tip = self.rig.world.tool_pose()[:3, 3]
        ahead = openings[min(n, judge.count - 1)]
        behind_point, behind_pitch = judge.board.transit_start(min(n, judge.count), self.rig.robot)
        behind_axis = openings[n - 1].a if n else np.zeros(3)
        return np.array([*(ahead.standoff() - tip), *ahead.a, ahead.pitch,
                         *(behind_point - tip), *behind_axis, behind_pitch])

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

    def _size(self) -> int:
        return 6 * self.judge.count + 10 + (GUIDANCE if self.route_guidance else 0)

    def feature_space(self) -> spaces.Box:
        return spaces.Box(-200.0, 200.0, (self._size(),), np.float32)

    def features(self) -> np.ndarray:
        judge = self.judge
        tip, axis = judge.rod_pose()
        lateral, short = self._guidance(tip)
        poses = [value for opening in judge.board.openings for value in (*opening.centre, *opening.axis)]
        values = [*poses, *tip, *axis, lateral, short, judge.tracker.next / judge.count,
                  1.0 if judge.tracker.touches else 0.0]
        if self.route_guidance:
            values += list(self.guidance())
        return np.array(values, dtype=np.float32)

    def feature_scale(self) -> np.ndarray:
        """Centres, tip and guidance lengths over the arm's reach; unit axes and flags as they are."""
        reach = length_scale(self.rig.robot)
        per_opening = [reach] * 3 + [1.0] * 3
        guidance = ([reach] * 3 + [1.0] * 4) * 2 if self.route_guidance else []
        return np.array(per_opening * self.judge.count + [reach] * 3 + [1.0] * 3
                        + [reach, reach, 1.0, 1.0] + guidance)

    def goal_free_features(self) -> list[int]:
        """The frames, the rod and progress (and the route's guidance, a function of them);
        not the guidance toward the next opening's goal point."""
        n = 6 * self.judge.count
        guidance = list(range(n + 10, n + 10 + GUIDANCE)) if self.route_guidance else []
        return [*range(n + 6), n + 8, n + 9] + guidance

    def achieved_goal(self) -> np.ndarray:
        return self.judge.rod_pose()[0].copy()

    def desired_goal(self) -> np.ndarray:
        """DEPTH past the next opening's plane on its axis (the last opening's once all are)."""
        judge = self.judge
        opening = judge.board.openings[min(judge.tracker.next, judge.count - 1)]
        return np.asarray(opening.c + DEPTH * opening.a, dtype=float)
