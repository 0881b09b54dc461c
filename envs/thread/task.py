"""ThreadTask: the threading board drawn each seed, its bodies made, and what is judged and shown."""
from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from rhino_gym.envs.goal import length_scale
from rhino_gym.envs.task import Task
from rhino_gym.envs.thread.geometry import DEPTH, HOLE, PASS_DEPTH, ROD_GRIP, ROD_LENGTH, ROD_RADIUS, Opening
from rhino_gym.envs.thread.route import Board, random_board
from rhino_gym.envs.thread.scene import FRAME_COLOURS, attach_rod, build_frame, frame_contacts, rod_tip
from rhino_gym.envs.thread.tracker import ThreadTracker
from rhino_gym.sim import Layout, Rig


class ThreadTask(Task):
    """Thread the held rod through the board's openings in order, touching nothing."""

    goal_points = 1  # the rod's tip, wanted DEPTH past the next opening's plane on its axis
    goal_threshold = DEPTH - PASS_DEPTH  # cm: within it the tip is PASS_DEPTH through

    def __init__(self, rig: Rig, openings: int = 3, reward_type: str = "dense") -> None:
        if not (isinstance(openings, (int, np.integer)) and 1 <= openings <= 4):
            raise ValueError(f"openings must be a whole number from 1 to 4, got {openings!r}")
        if reward_type not in ("dense", "sparse"):
            raise ValueError(f"reward_type must be 'dense' or 'sparse', got {reward_type!r}")
        super().__init__(rig)
        self.count, self.reward_type = int(openings), reward_type
        self.board = Board(tuple(Opening((25.0 + 5 * k, 0.0, 10.0), (0.0, 0.0, -1.0))
                                 for k in range(self.count)), rig.robot.q_home.copy())
        self.tracker = ThreadTracker(self.board.openings)
        self.frames: list[int] = []
        self.rod = -1
        self._parts: dict[int, str] = {}
        self._rewarded = 0

    # -- reset -------------------------------------------------------------------------------
    def layout(self, rng: np.random.Generator) -> Layout:
        self.board = random_board(rng, self.rig.robot, self.count)
        grip = self.rig.robot.gripper
        closure = grip.open_half_gap - ROD_RADIUS if grip is not None else 0.0
        return Layout(self.board.start.copy(), finger=closure)

    def on_reset(self) -> None:
        """The frames and the rod, made again: the world was rebuilt from nothing."""
        world = self.rig.world
        self.frames = [build_frame(world, opening, FRAME_COLOURS[k % len(FRAME_COLOURS)])
                       for k, opening in enumerate(self.board.openings)]
        self.rod = attach_rod(world)
        self._parts = {index: name for name, index in world.links.items()}
        self.tracker = ThreadTracker(self.board.openings)
        self._rewarded = 0
        self.observe([])

    # -- watching ----------------------------------------------------------------------------
    def rod_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return rod_tip(self.rig.world, self.rod)

    def contacts(self) -> set[tuple[int, str]]:
        """(opening, part) of every touch now between the frames and the rod or arm."""
        return frame_contacts(self.rig.world, self.frames, self.rod, self._parts)

    def observe(self, events) -> None:
        tip, axis = self.rod_pose()
        self.tracker.update(self.rig.time, tip, self.contacts(), axis)

    # -- what an agent is told ---------------------------------------------------------------
    def _guidance(self) -> tuple[float, float, float]:
        """(distance of the rod's tip from the next axis, shortfall to DEPTH past its plane,
        rod length x sine of the rod's angle from the axis), cm; zeros once all are threaded."""
        if self.tracker.complete:
            return 0.0, 0.0, 0.0
        opening = self.board.openings[self.tracker.next]
        tip, axis = self.rod_pose()
        offset = tip - opening.c
        along = float(offset @ opening.a)
        lateral = float(np.linalg.norm(offset - along * opening.a))
        misalign = ROD_LENGTH * float(np.linalg.norm(np.cross(axis, opening.a)))
        return lateral, max(0.0, DEPTH - along), misalign

    def feature_space(self) -> spaces.Box:
        return spaces.Box(-200.0, 200.0, (6 * self.count + 10,), np.float32)

    def features(self) -> np.ndarray:
        tip, axis = self.rod_pose()
        lateral, short, _ = self._guidance()
        poses = [value for opening in self.board.openings for value in (*opening.centre, *opening.axis)]
        return np.array([*poses, *tip, *axis, lateral, short, self.tracker.next / self.count,
                         1.0 if self.tracker.touches else 0.0], dtype=np.float32)

    def feature_scale(self) -> np.ndarray:
        """Centres, tip and guidance lengths over the arm's reach; unit axes and flags as they are."""
        reach = length_scale(self.rig.robot)
        per_opening = [reach] * 3 + [1.0] * 3
        return np.array(per_opening * self.count + [reach] * 3 + [1.0] * 3 + [reach, reach, 1.0, 1.0])

    def goal_free_features(self) -> list[int]:
        """The frames, the rod and progress; not the guidance toward the next opening."""
        n = 6 * self.count
        return [*range(n + 6), n + 8, n + 9]

    def achieved_goal(self) -> np.ndarray:
        return self.rod_pose()[0].copy()

    def desired_goal(self) -> np.ndarray:
        """DEPTH past the next opening's plane on its axis (the last opening's once all are)."""
        opening = self.board.openings[min(self.tracker.next, self.count - 1)]
        return np.asarray(opening.c + DEPTH * opening.a, dtype=float)

    def is_success(self) -> bool:
        return self.tracker.complete and self.tracker.problem is None

    def failure(self) -> str | None:
        return self.tracker.problem

    def reward(self, success: bool) -> float:
        if self.reward_type == "sparse":
            return 0.0 if success else -1.0
        threaded, self._rewarded = self.tracker.next - self._rewarded, self.tracker.next
        lateral, short, misalign = self._guidance()
        value = -(lateral + short + misalign) / 10.0 + 2.0 * threaded
        if self.tracker.problem is not None:
            value -= 5.0
        return value + (10.0 if success else 0.0)

    def info(self) -> dict[str, Any]:
        return {"openings": [opening.describe() for opening in self.board.openings],
                "threaded": self.tracker.next,
                "touches": [(t.time, t.opening + 1, t.part) for t in self.tracker.touches],
                "rod": {"length": ROD_LENGTH, "radius": ROD_RADIUS, "grip": ROD_GRIP},
                "hole": HOLE}
