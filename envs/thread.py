"""Thread (chapter 5.4): pass a rod held in the gripper through square openings, in order.

## Description
The gripper holds a rod (a cylinder 0.4 cm in radius, fixed to the tool: it
runs from 3 cm behind the tool tip, between the closed fingers, to 8 cm past
it along the approach vector). Three square frames hang in the work envelope
at poses hidden per seed: each frames a 2 cm square hole (bars 1 cm wide and
1 cm deep) about its centre, its axis a unit vector in the vertical plane
through the base axis and the centre (the only directions a five-axis arm can
point its tool), pointing out from the arm, drawn 10 to 90 degrees below the
horizontal (about 20 to 90 once the reach checks have had their say). The
frames stand at base angles 38 to 55 degrees apart and are to be threaded in
the order given, from one side of the envelope to the other. An opening is
threaded when the rod's tip goes in through the hole along its axis (the rod
within 15 degrees of it) and on to 3 cm past the frame's plane with the rod
still through the hole (a poke that backs out counts nothing); the clearance between the rod and the bars is 0.6 cm, so the rod
has to go in along the axis: a straight line of the tool tip with the
approach held (chapter 5.4's straight-line motion). Each seed's frames are
chosen so that the straight line through each opening, from the rod's tip
`STANDOFF` (6) cm before its plane to `DEPTH` (4) cm past it, and the straight
lines from the start to the first standoff point and between standoff points
(pitch interpolated), are reachable with margin and keep every part of the
arm and rod 1 cm clear of every frame (docs/thread.md).

The frames' poses are not hidden from an agent: `info["openings"]` has one
line per opening (`cx cy cz ax ay az`, cm and a unit vector) and, in state
mode, the task features hold them.

## Action Space
As every RhinoEnv: `Text(512)` of controller commands, `action_mode="counts"`
a `Box(-1, 1, (6,))` for channels F, E, D, C, B, A, or `action_mode="tool"`
a tool-tip velocity (docs/envs.md).

## Observation Space
`obs_mode="state"`: the RhinoEnv Dict, whose `task` entry is
`Box(-200, 200, (6n + 10,))` for n openings: each opening's centre and axis,
the rod's tip, the rod's axis, the rod tip's distance from the next opening's
axis and how far it is short of `DEPTH` cm past that opening's plane (both 0
once all are threaded), the fraction threaded, and 1 once anything touched a
frame.

`obs_mode="goal"`: `observation` (the normalized state in one vector, less
the features that depend on the desired goal),
`achieved_goal` (the rod's tip; desired: `DEPTH` (4 cm) past the next opening's plane on its axis; points over the arm's reach) and
`desired_goal`; `compute_reward` is the step reward, sparse by default, with a
threshold of 1 cm (docs/envs.md). `normalize=True` scales the state Dict to
[-1, 1].

## Rewards
One function of the achieved goal (the rod's tip) and the desired goal
(`DEPTH` cm past the next opening's plane on its axis), the same in every
mode and goal mode's `compute_reward`: `reward_type="dense"` (the default
but in goal mode): minus the distance in cm / 10, with no bonus on success;
`"sparse"` (goal mode's default): 0 with the tip within 1 cm of that point,
-1 otherwise. A step's reward takes the tip after the step against the goal
of the observation the action was taken from (the goal moves on to the next
opening once one is threaded). A touch or a wrong opening is in `info` and
ends the episode outside goal mode; it costs nothing in the reward.

## Starting State
The arm at hard home (tool pointing straight down), the fingers closed on the
rod.

## Episode End
Terminated on success: every opening threaded in order and nothing of the arm
or rod ever touched a frame (a PyBullet contact point within 0.05 cm).
Terminated as a failure on the first touch, on threading an opening out of
order, or on going through one against its axis. Truncated after 1200 steps
(60 s).

## Arguments
`openings` (1 to 4, default 3), `reward_type`; and RhinoEnv's arguments.

## Version History
* v0: initial release; `obs_mode="goal"` and `normalize=True` added, and counts
  and tool actions bounded by the error counters, before the first published
  release (0.1.0).
* v0 (unreleased): one reward in every mode, goal mode's: the state-mode dense
  reward (the axis distance, depth shortfall and misalignment, +2 a thread, -5
  on a failure, +10 on success) is now minus the rod tip's distance from the
  goal point / 10, as goal mode's.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pybullet as p
from gymnasium import spaces

from rhino_gym.envs.base import RhinoEnv
from rhino_gym.envs.rate import LIMIT_MARGIN, MIN_RADIUS, MIN_SIN_ELBOW
from rhino_gym.envs.goal import REWARD_TYPES, length_scale
from rhino_gym.envs.judge import Judge
from rhino_gym.envs.view import AgentView
from rhino_gym.kinematics import Status, inverse_kinematics_batch, link_frames, tool_pose
from rhino_gym.robots import RobotSpec
from rhino_gym.sim import Layout, Rig

CM = 0.01  # PyBullet works in metres
ROD_LENGTH = 8.0  # cm of rod past the tool tip, along the approach vector
ROD_GRIP = 3.0  # cm of rod behind the tool tip, between the fingers
ROD_RADIUS = 0.4  # cm
ROD_MASS = 0.02  # kg: light beside the arm, so it changes nothing of the servo's motion
ROD_HOLD = 500.0  # N the rod's fixed constraint may use to stay on the tool
HOLE = 2.0  # cm: side of each opening's square hole: 0.6 cm of clearance round the rod
BAR = 1.0  # cm: width of a frame's bars, in its plane
FRAME_DEPTH = 1.0  # cm: thickness of a frame along its axis
STANDOFF = 6.0  # cm before an opening's plane where the rod's tip starts its straight line
DEPTH = 4.0  # cm past the plane the rod's tip goes (the fingers stay 3.5 cm clear)
PASS_DEPTH = 3.0  # cm past the plane the tip must get, in through the hole, for a thread to count
AXIS_TOLERANCE = 15.0  # degrees between the rod and the opening's axis as the tip goes in
CLEARANCE = 1.0  # cm between any part of arm or rod and any frame, along the planned route
FLOOR = 5.5  # cm above the table for the rod and gripper on the route: over the blocks (5 cm)
TOUCH = 0.05  # cm: a contact point this near (or penetrating) is a touch
RING_RADIUS = (22.0, 34.0)  # cm of an opening's centre from the base axis
RING_HEIGHT = (9.0, 24.0)  # cm above the table
ELEVATION = (-90.0, -10.0)  # degrees of the axis above the horizontal, pointing outward
SPACING = (38.0, 55.0)  # degrees of base angle between neighbouring openings
MIDDLE = (-15.0, 15.0)  # degrees: base angle of the middle of the row
SAMPLE = 0.5  # cm between the route points checked
MAX_JOINT_STEP = 0.2  # rad between neighbouring route points: no branch flips on a line
FRAME_COLOURS = ((0.95, 0.55, 0.10), (0.55, 0.25, 0.80), (0.10, 0.60, 0.60), (0.85, 0.20, 0.45))
ROD_COLOUR = (0.80, 0.80, 0.85)
MAX_ATTEMPTS = 500


# -- geometry ----------------------------------------------------------------------------------
def approach_for(points: np.ndarray, pitch: np.ndarray) -> np.ndarray:
    """The approach vectors at tool-tip points (..., 3) for tool pitches q2 + q3 + q4 (rad):
    in each point's vertical plane through the base axis, as a five-axis arm must point."""
    heading = np.arctan2(points[..., 1], points[..., 0])
    pitch = np.asarray(pitch, dtype=float)
    return np.stack([-np.sin(pitch) * np.cos(heading), -np.sin(pitch) * np.sin(heading),
                     -np.cos(pitch) * np.ones_like(heading)], axis=-1)


def pitch_of(point: np.ndarray, approach: np.ndarray) -> float:
    """The tool pitch q2 + q3 + q4 (motor C's angle) that points the tool along `approach` at
    `point` (the approach must lie in the point's vertical plane through the base axis)."""
    heading = math.atan2(point[1], point[0])
    radial = approach[0] * math.cos(heading) + approach[1] * math.sin(heading)
    return math.atan2(-radial, -approach[2])


@dataclass(frozen=True)
class Opening:
    """One square frame: its centre (cm) and the unit axis to thread it along."""

    centre: tuple[float, float, float]
    axis: tuple[float, float, float]

    @property
    def c(self) -> np.ndarray:
        return np.asarray(self.centre)

    @property
    def a(self) -> np.ndarray:
        return np.asarray(self.axis)

    def plane_axes(self) -> tuple[np.ndarray, np.ndarray]:
        """(u, v): u horizontal across the arm's plane, v = axis x u: the hole's sides."""
        heading = math.atan2(self.centre[1], self.centre[0])
        u = np.array([-math.sin(heading), math.cos(heading), 0.0])
        return u, np.cross(self.a, u)

    def standoff(self, rod_length: float = ROD_LENGTH) -> np.ndarray:
        """Where the tool tip is with the rod's tip STANDOFF cm before the plane, on the axis."""
        return self.c - (rod_length + STANDOFF) * self.a

    def deep(self, rod_length: float = ROD_LENGTH) -> np.ndarray:
        """Where the tool tip is with the rod's tip DEPTH cm past the plane, on the axis."""
        return self.c - (rod_length - DEPTH) * self.a

    @property
    def pitch(self) -> float:
        return pitch_of(self.c, self.a)

    def describe(self) -> str:
        return " ".join(f"{v:.4f}" for v in (*self.centre, *self.axis))

    def bars(self) -> np.ndarray:
        """The four bars' centre lines, (4, 2, 3) cm: two along u, two along v."""
        u, v = self.plane_axes()
        c, mid, half = self.c, HOLE / 2 + BAR / 2, HOLE / 2 + BAR
        return np.array([[c + s * mid * v - half * u, c + s * mid * v + half * u] for s in (-1, 1)]
                        + [[c + s * mid * u - HOLE / 2 * v, c + s * mid * u + HOLE / 2 * v]
                           for s in (-1, 1)])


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

    def route(self, robot: RobotSpec) -> list[Leg]:
        """The planned route: from the start to each opening's standoff, through it and back,
        on to the next's standoff (every leg a straight line of the tool tip)."""
        home = tool_pose(self.start, robot)
        here, pitch = home[:3, 3], float(self.start[1] + self.start[2] + self.start[3])
        legs = []
        for k, opening in enumerate(self.openings):
            standoff = opening.standoff()
            legs.append(Leg(here, standoff, pitch, opening.pitch))
            legs.append(Leg(standoff, opening.deep(), opening.pitch, opening.pitch, k))
            here, pitch = standoff, opening.pitch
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


# -- the bodies in PyBullet ----------------------------------------------------------------------
def _quaternion(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> list[float]:
    """The quaternion (x, y, z, w) of the rotation whose columns are x, y, z."""
    m = np.column_stack([x, y, z])
    w = math.sqrt(max(0.0, 1.0 + m[0, 0] + m[1, 1] + m[2, 2])) / 2
    if w > 1e-6:
        return [(m[2, 1] - m[1, 2]) / (4 * w), (m[0, 2] - m[2, 0]) / (4 * w),
                (m[1, 0] - m[0, 1]) / (4 * w), w]
    k = int(np.argmax(np.diag(m)))  # a half turn: go through the largest diagonal entry
    i, j = (k + 1) % 3, (k + 2) % 3
    s = math.sqrt(max(0.0, 1.0 + m[k, k] - m[i, i] - m[j, j])) * 2
    out = [0.0, 0.0, 0.0, (m[j, i] - m[i, j]) / s]
    out[k], out[i], out[j] = s / 4, (m[i, k] + m[k, i]) / s, (m[j, k] + m[k, j]) / s
    return out


def build_frame(client: int, opening: Opening, colour: tuple[float, float, float]) -> int:
    """One static body of four boxes framing the hole, its z along the opening's axis."""
    half_long = (HOLE / 2 + BAR) * CM
    half_short = HOLE / 2 * CM
    mid = (HOLE / 2 + BAR / 2) * CM
    depth = FRAME_DEPTH / 2 * CM
    extents = [[half_long, BAR / 2 * CM, depth]] * 2 + [[BAR / 2 * CM, half_short, depth]] * 2
    offsets = [[0, -mid, 0], [0, mid, 0], [-mid, 0, 0], [mid, 0, 0]]
    shapes = dict(shapeTypes=[p.GEOM_BOX] * 4, halfExtents=extents, physicsClientId=client)
    collision = p.createCollisionShapeArray(collisionFramePositions=offsets, **shapes)
    visual = p.createVisualShapeArray(visualFramePositions=offsets, rgbaColors=[[*colour, 1]] * 4,
                                      **shapes)
    u, v = opening.plane_axes()
    return p.createMultiBody(0, collision, visual, list(opening.c * CM),
                             _quaternion(u, v, opening.a), physicsClientId=client)


def attach_rod(world, rod_length: float = ROD_LENGTH) -> int:
    """The rod, fixed to the tool tip by a fixed constraint and never colliding with the arm."""
    cid = world.client
    total = rod_length + ROD_GRIP
    collision = p.createCollisionShape(p.GEOM_CYLINDER, radius=ROD_RADIUS * CM, height=total * CM,
                                       physicsClientId=cid)
    visual = p.createVisualShape(p.GEOM_CYLINDER, radius=ROD_RADIUS * CM, length=total * CM,
                                 rgbaColor=[*ROD_COLOUR, 1], physicsClientId=cid)
    pose = world.tool_pose()
    offset = (rod_length - ROD_GRIP) / 2  # the rod's centre along the approach from the tip
    orientation = p.getLinkState(world.arm, world.tool_link, computeForwardKinematics=1,
                                 physicsClientId=cid)[5]
    rod = p.createMultiBody(ROD_MASS, collision, visual, list((pose[:3, 3] + offset * pose[:3, 2]) * CM),
                            orientation, physicsClientId=cid)
    for link in range(-1, p.getNumJoints(world.arm, physicsClientId=cid)):
        p.setCollisionFilterPair(world.arm, rod, link, -1, 0, physicsClientId=cid)
    constraint = p.createConstraint(world.arm, world.tool_link, rod, -1, p.JOINT_FIXED, [0, 0, 0],
                                    [0, 0, offset * CM], [0, 0, 0], physicsClientId=cid)
    p.changeConstraint(constraint, maxForce=ROD_HOLD, physicsClientId=cid)
    return rod


# -- bookkeeping -------------------------------------------------------------------------------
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


def rod_tip(client: int, rod: int, rod_length: float = ROD_LENGTH) -> tuple[np.ndarray, np.ndarray]:
    """(the rod's tip in cm, its unit axis) from the rod body's pose in the physics."""
    position, orientation = p.getBasePositionAndOrientation(rod, physicsClientId=client)
    axis = np.array(p.getMatrixFromQuaternion(orientation)[2::3])
    centre = np.array(position) / CM
    return centre + (rod_length + ROD_GRIP) / 2 * axis, axis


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
        self.frames = [build_frame(world.client, opening, FRAME_COLOURS[k % len(FRAME_COLOURS)])
                       for k, opening in enumerate(self.board.openings)]
        self.rod = attach_rod(world)
        self._parts = {index: name for name, index in world.links.items()}
        self.tracker = ThreadTracker(self.board.openings)
        self.observe([])

    # -- watching ----------------------------------------------------------------------------
    def rod_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return rod_tip(self.rig.world.client, self.rod)

    def contacts(self) -> set[tuple[int, str]]:
        """(opening, part) of every touch now between the frames and the rod or arm."""
        world, found = self.rig.world, set()
        for k, body in enumerate(self.frames):
            for point in p.getContactPoints(bodyA=body, physicsClientId=world.client):
                if point[8] > TOUCH * CM:
                    continue
                if point[2] == self.rod:
                    found.add((k, "rod"))
                elif point[2] == world.arm:
                    found.add((k, self._parts.get(point[4], "base_link")))
        return found

    def observe(self, events) -> None:
        tip, axis = self.rod_pose()
        self.tracker.update(self.rig.time, tip, self.contacts(), axis)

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


class ThreadEnv(RhinoEnv):
    judge_class = ThreadJudge
    view_class = ThreadView
