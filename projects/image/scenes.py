"""IMAGE's hidden pictures: the vision workcell seen by a knocked camera, with the truth.

Per seed: a camera moved a few cm and turned a degree or two from the workcell file's (so a
nominal camera model misses by centimetres); two calibration pictures of thin dark marks at
known points, on the table and on a light board 10 cm above it; and pictures of the
workcell's blocks (bar, cube, small, plate) at random poses that do not overlap, fully in
view, clear of the robot's base (which always shows at the bottom edge: the arm itself is
swung away behind the camera's view). Unused blocks are parked on the table out of view.

Every picture is checked with rhino_gym.vision before it is used: the reference finds
exactly one region per block (or mark), each where the block's centre projects, and only
the base touches the border; a layout that fails is drawn again. So the reference answers
stored here are also what the blocks really look like.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from rhino_gym.robots import load_robot
from rhino_gym.sim import Layout, Rig
from rhino_gym.vision import (PinholeCamera, bounding_boxes, histogram_threshold, label_regions,
                              region_properties, swell, threshold)
from rhino_gym.workcells import Block, Camera, WorkcellSpec, load_workcell

PICTURES = 5  # block pictures per seed
SHIFT = 3.0  # cm: the camera moves up to this far along each axis
TURN = (1.0, 2.0)  # degrees: it tilts and rolls by this much
ARM_AWAY = np.array([math.radians(170.0), -math.pi / 2, math.pi / 2, 0.0, -math.pi / 2])
PARK_X = -30.0  # cm: unused blocks wait here, on the table, out of the camera's view
GAP = 2.0  # cm between blocks' circumscribed circles
MARGIN = 5  # pixels between a block and the border or the base
MARK_SIZE, MARK_THICKNESS = 2.0, 0.2  # cm: the calibration marks are thin dark tiles
MARK_COLOUR = (0.2, 0.2, 0.2)
BOARD_HEIGHT = 10.0  # cm: the raised calibration board's top
BOARD_X = (8.0, 95.0)  # cm: its extent along x (along y it overhangs the table)
MARK_GRID_X = (15.0, 29.0, 43.0, 57.0)
MARK_GRID_Y = (-36.0, -18.0, 0.0, 18.0, 36.0)
MARK_JITTER = 2.0  # cm


@dataclass(frozen=True)
class Seen:
    """One block in a picture: the truth and what rhino_gym.vision measures of it."""

    name: str
    size: tuple[float, float, float]  # cm
    position: tuple[float, float]  # cm, table x, y of its centre (world.block_states())
    yaw: float  # rad
    area: float  # pixels, the reference's
    centroid: tuple[float, float]  # (u, v), the reference's
    angle: float  # rad, the reference's principal angle (from +u towards +v)

    @property
    def elongated(self) -> bool:
        return abs(self.size[0] - self.size[1]) > 1e-9

    @property
    def centre_height(self) -> float:
        return self.size[2] / 2


@dataclass(frozen=True)
class Picture:
    image: np.ndarray  # grey uint8, height x width
    blocks: tuple[Seen, ...]
    base: tuple[tuple[float, float], ...]  # centroids (u, v) of the regions touching the border


@dataclass(frozen=True)
class MarkPicture:
    image: np.ndarray
    points: np.ndarray  # (n, 3) cm: the marks' centres
    pixels: np.ndarray  # (n, 2): where the knocked camera sees them (for pairing answers)


@dataclass(frozen=True)
class Material:
    seed: int
    camera: Camera  # the knocked camera, as a workcell [camera]
    nominal: Camera  # the workcell file's, digitised as IMAGE's pictures are
    marks: tuple[MarkPicture, ...]
    pictures: tuple[Picture, ...]

    @property
    def pinhole(self) -> PinholeCamera:
        return PinholeCamera.from_spec(self.camera)

    @property
    def nominal_pinhole(self) -> PinholeCamera:
        return PinholeCamera.from_spec(self.nominal)


def _rotation(axis: np.ndarray) -> np.ndarray:
    """Rodrigues: the rotation by |axis| radians about axis."""
    angle = float(np.linalg.norm(axis))
    if angle == 0.0:
        return np.eye(3)
    k = axis / angle
    cross = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * cross + (1 - math.cos(angle)) * cross @ cross


FINER = 1.5  # IMAGE's pictures against the vision workcell's camera


def finer(camera: Camera, factor: float = FINER) -> Camera:
    """The same camera digitised `factor` times finer: IMAGE's pictures are 480 x 360, where a
    pixel is 0.22 cm on the table, so the chapter's 0.2 cm and 2 degrees can be met (at the
    vision workcell's 320 x 240 the pixels alone cost up to 0.22 cm and 2.5 degrees)."""
    pitch = camera.pixel_size
    return replace(camera, width=round(camera.width * factor), height=round(camera.height * factor),
                   pixel_size=None if pitch is None else (pitch[0] / factor, pitch[1] / factor))


def knocked_camera(camera: Camera, rng: np.random.Generator) -> Camera:
    """The camera moved up to SHIFT cm along each axis, its line of sight tilted by TURN degrees
    in a random direction and the picture rolled by TURN degrees either way."""
    shift = rng.uniform(-SHIFT, SHIFT, 3)
    tilt = math.radians(rng.uniform(*TURN))
    heading = rng.uniform(0.0, 2 * math.pi)
    roll = math.radians(rng.uniform(*TURN)) * rng.choice([-1.0, 1.0])
    sight = np.subtract(camera.target, camera.position)
    axis = tilt * np.array([math.cos(heading), math.sin(heading), 0.0])
    turn = _rotation(sight / np.linalg.norm(sight) * roll) @ _rotation(axis)
    position = np.add(camera.position, shift)
    return replace(camera, position=tuple(position.tolist()),
                   target=tuple((position + turn @ sight).tolist()),
                   up=tuple((turn @ np.asarray(camera.up, float)).tolist()))


def reference_regions(image: np.ndarray):
    """rhino_gym.vision's answer: the moments of every dark region, and which touch the border."""
    binary = threshold(image, histogram_threshold(image), dark_objects=True)
    labels, count = label_regions(binary, connectivity=8)
    table = region_properties(labels, count)
    boxes = bounding_boxes(labels, count)
    height, width = image.shape
    border = (boxes[:, 0] == 0) | (boxes[:, 1] == 0) | (boxes[:, 2] == height) | (boxes[:, 3] == width)
    return labels, table, border


def _corners(block: Block) -> np.ndarray:
    """The 8 corners (cm) of a block at its pose, resting on the table."""
    sx, sy, sz = block.size
    c, s = math.cos(block.yaw), math.sin(block.yaw)
    out = []
    for dx in (-sx / 2, sx / 2):
        for dy in (-sy / 2, sy / 2):
            for z in (0.0, sz):
                out.append((block.position[0] + c * dx - s * dy, block.position[1] + s * dx + c * dy, z))
    return np.array(out)


def _clear(uv: np.ndarray, forbidden: np.ndarray) -> bool:
    """Whether the pixels' bounding box is inside the picture, MARGIN from its border, and
    meets no forbidden pixel."""
    height, width = forbidden.shape
    if not np.all(np.isfinite(uv)):
        return False
    u0, v0 = np.floor(uv.min(axis=0)).astype(int)
    u1, v1 = np.ceil(uv.max(axis=0)).astype(int)
    if u0 < MARGIN or v0 < MARGIN or u1 > width - 1 - MARGIN or v1 > height - 1 - MARGIN:
        return False
    return not forbidden[v0:v1 + 1, u0:u1 + 1].any()


def _forbidden(image: np.ndarray) -> np.ndarray:
    """The regions touching the border of an empty picture (the base), swelled by MARGIN."""
    labels, _, border = reference_regions(image)
    touching = np.isin(labels, np.flatnonzero(border) + 1)
    return swell(touching, MARGIN, connectivity=8)


def _parked(blocks: tuple[Block, ...]) -> tuple[Block, ...]:
    return tuple(replace(b, position=(PARK_X, -36.0 + 24.0 * k), yaw=0.0)
                 for k, b in enumerate(blocks))


def _yaw(quaternion: np.ndarray) -> float:
    x, y, z, w = quaternion
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def _draw_layout(rng: np.random.Generator, blocks: tuple[Block, ...], table, camera: PinholeCamera,
                 forbidden: np.ndarray) -> tuple[Block, ...] | None:
    # the bar in every picture (its axis is graded on the table), and one to three others
    others = [b for b in blocks if b.name != "bar"]
    chosen = [b for b in others if rng.random() < 0.7]
    if not chosen:
        chosen = [others[int(rng.integers(len(others)))]]
    chosen = [b for b in blocks if b.name == "bar"] + chosen
    placed: list[Block] = []
    half_y = table.size[1] / 2 - 1.0
    for block in chosen:
        radius = math.hypot(block.size[0], block.size[1]) / 2
        for _ in range(200):
            candidate = replace(block, position=(float(rng.uniform(8.0, 70.0)),
                                                 float(rng.uniform(-half_y + radius, half_y - radius))),
                                yaw=float(rng.uniform(-math.pi, math.pi)))
            if any(math.dist(candidate.position, other.position) <
                   radius + math.hypot(other.size[0], other.size[1]) / 2 + GAP for other in placed):
                continue
            if _clear(camera.project(_corners(candidate)), forbidden):
                placed.append(candidate)
                break
        else:
            return None
    return tuple(placed)


def _picture(rig: Rig, placed: tuple[Block, ...], camera: PinholeCamera) -> Picture | None:
    names = {b.name for b in placed}
    parked = _parked(tuple(b for b in rig.workcell.blocks if b.name not in names))
    rig.reset(Layout(ARM_AWAY.copy(), blocks=placed + parked))
    image = rig.world.overhead_image()
    truth = {s.name: s for s in rig.world.block_states()}
    _, table, border = reference_regions(image)
    seen, base = [], []
    used = set()
    for k in range(len(border)):
        uv = table.centroid_uv[k]
        if border[k]:
            base.append((float(uv[0]), float(uv[1])))
            continue
        near = [b for b in placed
                if np.linalg.norm(camera.project(np.array([*b.position, b.size[2] / 2])) - uv) < 4.0]
        if len(near) != 1 or near[0].name in used:
            return None  # a region that is not one block: draw again
        block = near[0]
        used.add(block.name)
        state = truth[block.name]
        seen.append(Seen(block.name, tuple(block.size), (float(state.position[0]), float(state.position[1])),
                         _yaw(state.orientation), float(table.area[k]), (float(uv[0]), float(uv[1])),
                         float(table.angle[k])))
    if used != names:
        return None
    return Picture(image, tuple(seen), tuple(base))


def _marks(rng: np.random.Generator, thickness: float, raised: float) -> tuple[Block, ...]:
    marks = []
    for i, x in enumerate(MARK_GRID_X):
        for j, y in enumerate(MARK_GRID_Y):
            marks.append(Block(f"mark{i}{j}", (MARK_SIZE, MARK_SIZE, thickness + raised),
                               (x + rng.uniform(-MARK_JITTER, MARK_JITTER),
                                y + rng.uniform(-MARK_JITTER, MARK_JITTER)),
                               rng.uniform(-math.pi, math.pi), 0.01, MARK_COLOUR))
    return tuple(marks)


def _mark_picture(robot, spec: WorkcellSpec, rng: np.random.Generator, raised: float,
                  camera: PinholeCamera) -> MarkPicture:
    """Thin marks on the table (raised = 0) or on the light board `raised` cm above it: a mark
    on the board is a tall tile whose top MARK_THICKNESS stands out of the board."""
    for _ in range(20):
        marks = _marks(rng, MARK_THICKNESS, raised)
        extra: tuple[Block, ...] = ()
        if raised:
            length = BOARD_X[1] - BOARD_X[0]
            extra = (Block("board", (length, 120.0, raised), ((BOARD_X[0] + BOARD_X[1]) / 2, 0.0),
                           0.0, 1.0, spec.table.colour),)
        rig = Rig(robot, workcell=replace(spec, blocks=marks + extra))
        try:
            rig.reset(Layout(ARM_AWAY.copy()))
            image = rig.world.overhead_image()
        finally:
            rig.close()
        points = np.array([[m.position[0], m.position[1], raised + MARK_THICKNESS / 2] for m in marks])
        pixels = camera.project(points)
        _, table, border = reference_regions(image)
        inner = table.centroid_uv[~border]
        if len(inner) != len(marks):
            continue
        nearest = np.linalg.norm(inner[:, None, :] - pixels[None, :, :], axis=2).min(axis=0)
        if np.all(nearest < 1.0):
            return MarkPicture(image, points, pixels)
    raise RuntimeError("no clean calibration picture for this camera")


@lru_cache(maxsize=8)
def material(seed: int) -> Material:
    """The hidden pictures of one seed (the same seed always gives the same pictures)."""
    rng = np.random.default_rng([8, seed])
    robot = load_robot()
    workcell = load_workcell("vision")
    camera = knocked_camera(finer(workcell.camera), rng)
    spec = replace(workcell, camera=camera)
    pinhole = PinholeCamera.from_spec(camera)
    marks = tuple(_mark_picture(robot, spec, rng, raised, pinhole) for raised in (0.0, BOARD_HEIGHT))
    rig = Rig(robot, workcell=spec)
    try:
        rig.reset(Layout(ARM_AWAY.copy(), blocks=_parked(spec.blocks)))
        forbidden = _forbidden(rig.world.overhead_image())
        pictures: list[Picture] = []
        for _ in range(50 * PICTURES):
            if len(pictures) == PICTURES:
                break
            placed = _draw_layout(rng, spec.blocks, spec.table, pinhole, forbidden)
            picture = _picture(rig, placed, pinhole) if placed else None
            if picture is not None:
                pictures.append(picture)
        else:
            raise RuntimeError(f"seed {seed}: no clean layouts for this camera")
    finally:
        rig.close()
    return Material(seed, camera, finer(workcell.camera), marks, tuple(pictures))
