"""What the rod's tip and the contacts did on the threading board, one observation at a time:
the crossings of each opening's plane, the threads, the touches and the first failure.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rhino_gym.envs.thread.geometry import AXIS_TOLERANCE, HOLE, PASS_DEPTH, Opening


@dataclass(frozen=True)
class Touch:
    """Something of the arm or rod came to touch a frame."""

    time: float
    opening: int  # index
    part: str  # "rod" or the arm's URDF link name


@dataclass(frozen=True)
class Crossing:
    """The rod's tip crossed an opening's plane inside its hole."""

    time: float
    opening: int
    forward: bool  # along the axis
    offset: float  # cm from the hole's centre


@dataclass
class ThreadTracker:
    """What the rod's tip and the contacts did, watched one observation at a time.

    A crossing is found between two observations from the tip's signed
    distance to each plane, its point interpolated; it is an entry when that
    point is inside the hole (its axis within HOLE/2 of the centre along both
    sides) and the rod lies within AXIS_TOLERANCE of the opening's axis. An
    entry is a thread once the tip gets PASS_DEPTH past the plane with the
    rod still through the hole; backing out before that (a poke) undoes it.
    """

    openings: tuple[Opening, ...]
    threaded: list[float] = field(default_factory=list)  # time each was threaded, in order
    crossings: list[Crossing] = field(default_factory=list)
    touches: list[Touch] = field(default_factory=list)
    problem: str | None = None  # the first reason the task can no longer succeed
    _touching: set = field(default_factory=set)
    _entered: set = field(default_factory=set)
    _pending: set = field(default_factory=set)  # entered, not yet PASS_DEPTH through
    _tip: np.ndarray | None = None

    @property
    def next(self) -> int:
        return len(self.threaded)

    @property
    def complete(self) -> bool:
        return self.next == len(self.openings)

    def _fail(self, why: str) -> None:
        if self.problem is None:
            self.problem = why

    def update(self, time: float, tip: np.ndarray, contacts: set[tuple[int, str]],
               axis: np.ndarray | None = None) -> int:
        """Take one observation (the rod's tip, and its axis if known); returns how many
        openings it threaded."""
        before = self.next
        tip = np.array(tip, dtype=float)
        if self._tip is not None:
            for k, opening in enumerate(self.openings):
                self._cross(time, k, opening, self._tip, tip, axis)
        for k in sorted(self._pending):
            self._through(time, k, tip, axis)
        self._tip = tip
        for k, part in sorted(contacts - self._touching):
            self.touches.append(Touch(time, k, part))
            self._fail(f"the {part} touched opening {k + 1}'s frame at t = {time:.2f} s")
        self._touching = set(contacts)
        return self.next - before

    def _through(self, time: float, k: int, tip: np.ndarray, axis: np.ndarray | None) -> None:
        """An entered opening: threaded once the tip is PASS_DEPTH past with the rod still
        through the hole; undone if the tip backs out of the plane first."""
        opening = self.openings[k]
        depth = float((tip - opening.c) @ opening.a)
        if depth < 0:
            self._pending.discard(k)  # a poke, backed out
            return
        if depth < PASS_DEPTH:
            return
        line = axis if axis is not None else opening.a
        along = float(line @ opening.a)
        point = tip - (depth / along) * line - opening.c if along > 1e-6 else tip - opening.c
        u, v = opening.plane_axes()
        if max(abs(point @ u), abs(point @ v)) > HOLE / 2:
            return  # the tip is past, the rod not through the hole
        self._pending.discard(k)
        if k == self.next:
            self.threaded.append(time)
        elif k > self.next:
            self._fail(f"opening {k + 1} threaded before opening {self.next + 1}")

    def _cross(self, time: float, k: int, opening: Opening, was: np.ndarray, now: np.ndarray,
               axis: np.ndarray | None = None) -> None:
        c, a = opening.c, opening.a
        s0, s1 = float((was - c) @ a), float((now - c) @ a)
        if (s0 < 0) == (s1 < 0):
            return
        point = was + (now - was) * (s0 / (s0 - s1)) - c
        u, v = opening.plane_axes()
        if max(abs(point @ u), abs(point @ v)) > HOLE / 2:
            return
        forward = s1 >= 0
        self.crossings.append(Crossing(time, k, forward, float(np.linalg.norm(point))))
        if forward:
            self._entered.add(k)
            crooked = axis is not None and math.degrees(
                math.acos(max(-1.0, min(1.0, float(np.asarray(axis) @ a))))) > AXIS_TOLERANCE
            if not crooked and k >= self.next:
                self._pending.add(k)
        elif k not in self._entered:
            self._fail(f"the rod went through opening {k + 1} against its axis")
