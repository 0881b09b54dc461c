"""ThreadJudge: the seed's board laid out, its frames and rod made, the rod watched going
through, and whether it threaded every opening in order touching nothing (no gymnasium)."""
from __future__ import annotations

from typing import Any

import numpy as np

from rhino_gym.envs.judge import Judge
from rhino_gym.envs.thread.geometry import (DEPTH, HOLE, PASS_DEPTH, ROD_GRIP, ROD_LENGTH, ROD_RADIUS,
                                            Opening)
from rhino_gym.envs.thread.route import Board, random_board
from rhino_gym.envs.thread.scene import FRAME_COLOURS, attach_rod, build_frame, frame_contacts, rod_tip
from rhino_gym.envs.thread.tracker import ThreadTracker
from rhino_gym.sim import Layout, Rig


class ThreadJudge(Judge):
    """Thread the held rod through the board's openings in order, touching nothing."""

    goal_threshold = DEPTH - PASS_DEPTH  # cm: within it the tip is PASS_DEPTH through

    def __init__(self, rig: Rig, openings: int = 3) -> None:
        if not (isinstance(openings, (int, np.integer)) and 1 <= openings <= 4):
            raise ValueError(f"openings must be a whole number from 1 to 4, got {openings!r}")
        super().__init__(rig)
        self.count = int(openings)
        self.board = Board(tuple(Opening((25.0 + 5 * k, 0.0, 10.0), (0.0, 0.0, -1.0))
                                 for k in range(self.count)), rig.robot.q_home.copy())
        self.tracker = ThreadTracker(self.board.openings)
        self.frames: list[int] = []
        self.rod = -1
        self._parts: dict[int, str] = {}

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

    # -- judging -----------------------------------------------------------------------------
    def is_success(self) -> bool:
        return self.tracker.complete and self.tracker.problem is None

    def failure(self) -> str | None:
        return self.tracker.problem

    def info(self) -> dict[str, Any]:
        return {"openings": [opening.describe() for opening in self.board.openings],
                "threaded": self.tracker.next,
                "touches": [(t.time, t.opening + 1, t.part) for t in self.tracker.touches],
                "rod": {"length": ROD_LENGTH, "radius": ROD_RADIUS, "grip": ROD_GRIP},
                "hole": HOLE}
