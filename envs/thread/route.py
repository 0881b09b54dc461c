"""The planned threading route and its checks: the arm and rod as capsules, their clearance
from every frame bar, and the straight legs of the tool tip from the start through each opening.

`random_board` draws a seed's openings and keeps a row only when this plan is
comfortable for the arm and 1 cm clear of every frame (docs/thread.md).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rhino_gym.envs.rate import LIMIT_MARGIN, MIN_RADIUS, MIN_SIN_ELBOW
from rhino_gym.envs.thread.geometry import (BAR, FRAME_DEPTH, ROD_GRIP, ROD_LENGTH, ROD_RADIUS,
                                            Opening, approach_for)
from rhino_gym.kinematics import Status, inverse_kinematics_batch, link_frames, tool_pose
from rhino_gym.robots import RobotSpec

CLEARANCE = 1.0  # cm between any part of arm or rod and any frame, along the planned route
FLOOR = 5.5  # cm above the table for the rod and gripper on the route: over the blocks (5 cm)
RING_RADIUS = (22.0, 34.0)  # cm of an opening's centre from the base axis
RING_HEIGHT = (9.0, 24.0)  # cm above the table
ELEVATION = (-90.0, -10.0)  # degrees of the axis above the horizontal, pointing outward
SPACING = (38.0, 55.0)  # degrees of base angle between neighbouring openings
MIDDLE = (-15.0, 15.0)  # degrees: base angle of the middle of the row
SAMPLE = 0.5  # cm between the route points checked
MAX_JOINT_STEP = 0.2  # rad between neighbouring route points: no branch flips on a line
MAX_ATTEMPTS = 500

BAR_RADIUS = math.hypot(BAR, FRAME_DEPTH) / 2  # a capsule round each bar's cross-section
# The arm's parts near the work as capsules (radius cm), over the URDF's boxes:
# upper arm, forearm, wrist and link 5, palm, the two fingers, the rod.
PART_RADII = np.array([3.6, 2.9, 2.5, 0.95, 0.85, 0.85, ROD_RADIUS])
PART_NAMES = ("upper arm", "forearm", "wrist", "palm", "left finger", "right finger", "rod")
LOW_PARTS = slice(2, 7)  # those that must stay over the blocks


def part_capsules(q: np.ndarray, robot: RobotSpec, rod_length: float = ROD_LENGTH,
                  finger_offset: float = ROD_RADIUS + 0.25) -> np.ndarray:
    """End points (N, 7, 2, 3) cm of the arm's capsules (PART_NAMES) at joint angles (N, 5)."""
    frames = link_frames(q, robot)
    origin = frames[..., :3, 3]
    tip, y5, z5 = frames[:, 4, :3, 3], frames[:, 4, :3, 1], frames[:, 4, :3, 2]
    palm = tip - 4.5 * z5  # the palm's plate, 4.5 cm behind the tip (URDF palm_z)
    return np.stack([
        np.stack([origin[:, 0], origin[:, 1]], axis=1),
        np.stack([origin[:, 1], origin[:, 2]], axis=1),
        np.stack([origin[:, 2], palm], axis=1),
        np.stack([palm - 2.5 * y5, palm + 2.5 * y5], axis=1),
        np.stack([tip + finger_offset * y5 - 4.0 * z5, tip + finger_offset * y5], axis=1),
        np.stack([tip - finger_offset * y5 - 4.0 * z5, tip - finger_offset * y5], axis=1),
        np.stack([tip - ROD_GRIP * z5, tip + rod_length * z5], axis=1),
    ], axis=1)


def segment_distance(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """Shortest distance between segments p0p1 and q0q1 (broadcast over leading axes; no
    segment of zero length): the clamped closest-point solution."""
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, e = np.sum(d1 * d1, -1), np.sum(d2 * d2, -1)
    b, c, f = np.sum(d1 * d2, -1), np.sum(d1 * r, -1), np.sum(d2 * r, -1)
    denom = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(denom > 1e-12 * a * e, np.clip((b * f - c * e) / denom, 0.0, 1.0), 0.0)
        t = (b * s + f) / e
        s = np.where(t < 0, np.clip(-c / a, 0.0, 1.0),
                     np.where(t > 1, np.clip((b - c) / a, 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    gap = p0 + d1 * s[..., None] - q0 - d2 * t[..., None]
    return np.linalg.norm(gap, axis=-1)


@dataclass(frozen=True)
class Leg:
    """One straight move of the planned route: the tool tip from start to end, the pitch
    interpolated; `through` is the opening it threads (None for a transit)."""

    start: np.ndarray
    end: np.ndarray
    pitch0: float
    pitch1: float
    through: int | None = None

    def sample(self) -> tuple[np.ndarray, np.ndarray]:
        """Points (N, 3) every SAMPLE cm at most, and the pitch at each."""
        n = max(2, int(math.ceil(np.linalg.norm(self.end - self.start) / SAMPLE)) + 1,
                int(math.ceil(abs(self.pitch1 - self.pitch0) / 0.02)) + 1)
        lam = np.linspace(0.0, 1.0, n)
        return (self.start + lam[:, None] * (self.end - self.start),
                self.pitch0 + lam * (self.pitch1 - self.pitch0))


def leg_configurations(leg: Leg, robot: RobotSpec) -> tuple[np.ndarray, bool]:
    """Joint angles along a leg (roll at home), and whether all are comfortable: reachable,
    |sin q3| >= MIN_SIN_ELBOW, the tip MIN_RADIUS from the base axis, the motors LIMIT_MARGIN
    inside their limits, and no jump between neighbouring points (one IK branch throughout)."""
    points, pitch = leg.sample()
    roll = robot.q_home[4]
    w = np.concatenate([points, math.exp(roll / math.pi) * approach_for(points, pitch)], axis=1)
    q, status = inverse_kinematics_batch(w, robot, "up")
    if not (status == Status.OK).all():
        return q, False
    phi = q @ robot.coupling.T
    low = np.array([m.limits[0] for m in robot.motors]) + LIMIT_MARGIN
    high = np.array([m.limits[1] for m in robot.motors]) - LIMIT_MARGIN
    ok = ((np.abs(np.sin(q[:, 2])) >= MIN_SIN_ELBOW).all()
          and (np.hypot(points[:, 0], points[:, 1]) >= MIN_RADIUS).all()
          and ((phi >= low) & (phi <= high)).all()
          and (np.abs(np.diff(q, axis=0)) <= MAX_JOINT_STEP).all())
    return q, bool(ok)


def clearances(q: np.ndarray, openings: tuple[Opening, ...], robot: RobotSpec,
               skip_rod: int | None = None) -> np.ndarray:
    """Gap (cm) between each part's capsule and the nearest frame bar, (N, 7), at joint angles
    (N, 5); `skip_rod` leaves out the rod against that opening (it is threading it)."""
    parts = part_capsules(q, robot)[:, :, None]  # (N, 7, 1, 2, 3)
    gaps = np.full(parts.shape[:2], np.inf)
    for k, opening in enumerate(openings):
        bars = opening.bars()  # (4, 2, 3)
        d = segment_distance(parts[..., 0, :], parts[..., 1, :], bars[:, 0], bars[:, 1])
        d = d.min(axis=-1) - PART_RADII - BAR_RADIUS
        if skip_rod == k:
            d[:, -1] = np.inf
        gaps = np.minimum(gaps, d)
    return gaps


@dataclass(frozen=True)
class Board:
    """A seed's openings, in the order to thread them, and the arm's start (joint angles)."""

    openings: tuple[Opening, ...]
    start: np.ndarray

    def transit_start(self, k: int, robot: RobotSpec) -> tuple[np.ndarray, float]:
        """(tool tip, pitch q2 + q3 + q4) where the transit to opening k starts: the start's
        for the first, the last opening's standoff point and pitch after."""
        if k == 0:
            return tool_pose(self.start, robot)[:3, 3], float(self.start[1] + self.start[2] + self.start[3])
        last = self.openings[k - 1]
        return last.standoff(), last.pitch

    def route(self, robot: RobotSpec) -> list[Leg]:
        """The planned route: from the start to each opening's standoff, through it and back,
        on to the next's standoff (every leg a straight line of the tool tip)."""
        legs = []
        for k, opening in enumerate(self.openings):
            here, pitch = self.transit_start(k, robot)
            standoff = opening.standoff()
            legs.append(Leg(here, standoff, pitch, opening.pitch))
            legs.append(Leg(standoff, opening.deep(), opening.pitch, opening.pitch, k))
        return legs


def route_ok(board: Board, robot: RobotSpec) -> bool:
    """Every leg comfortable for the arm, 1 cm clear of every frame and over the blocks."""
    for leg in board.route(robot):
        q, ok = leg_configurations(leg, robot)
        if not ok:
            return False
        if (clearances(q, board.openings, robot, leg.through) < CLEARANCE).any():
            return False
        low = part_capsules(q, robot)[:, LOW_PARTS]
        if (low[..., 2].min(axis=-1) - PART_RADII[LOW_PARTS] < FLOOR).any():
            return False
    return True


def _opening_at(heading: float, rng: np.random.Generator, robot: RobotSpec) -> Opening | None:
    """An opening at this base angle whose straight line through is comfortable, or None."""
    for _ in range(40):
        radius, height = rng.uniform(*RING_RADIUS), rng.uniform(*RING_HEIGHT)
        elevation = math.radians(rng.uniform(*ELEVATION))
        out = np.array([math.cos(heading), math.sin(heading), 0.0])
        axis = math.cos(elevation) * out + np.array([0.0, 0.0, math.sin(elevation)])
        centre = radius * out + np.array([0.0, 0.0, height])
        opening = Opening(tuple(map(float, centre)), tuple(map(float, axis)))
        leg = Leg(opening.standoff(), opening.deep(), opening.pitch, opening.pitch, 0)
        if leg_configurations(leg, robot)[1]:
            return opening
    return None


def random_board(rng: np.random.Generator, robot: RobotSpec, count: int = 3) -> Board:
    """A row of `count` openings across the envelope, drawn from the seed, whose planned route
    (Board.route) is comfortable and clear; the arm starts at hard home."""
    start = robot.q_home.copy()
    for _ in range(MAX_ATTEMPTS):
        gaps = np.radians(rng.uniform(*SPACING, size=max(0, count - 1)))
        headings = np.concatenate([[0.0], np.cumsum(gaps)])
        headings += math.radians(rng.uniform(*MIDDLE)) - headings.mean()
        if rng.random() < 0.5:
            headings = headings[::-1]
        openings = []
        for heading in headings:
            opening = _opening_at(float(heading), rng, robot)
            if opening is None:
                break
            openings.append(opening)
        if len(openings) < count:
            continue
        board = Board(tuple(openings), start)
        if route_ok(board, robot):
            return board
    raise RuntimeError("no threading board found for this seed")  # never seen
