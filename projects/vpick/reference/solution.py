"""VPICK reference solution: calibrate the camera on the marks, find the named block, pick it up
and put it on the target, all over the serial line.

Written as a student would: numpy and the line only. The robot file's numbers
are copied in, the inverse kinematics is the book's closed form for the tool
pointing straight down, and the vision is the chapter's: a threshold, regions
labelled from the runs of each row, moments for the centroid and the angle,
and a table calibration (a homography) fitted to the four marks.

Steps:
1. One picture with the arm at home (it hides no block there).
2. The marks are the black regions (grey below MARK_LEVEL) nearest where the
   job's nominal camera would show them: their centroids and the job's mark
   positions fit the homography from pixels to the table.
3. The blocks are the dark regions (grey below BLOCK_LEVEL) outside the strip
   the arm covers at home; each is named by its area on the table and how
   elongated it is, against the sizes in the job. A region's centroid is the
   picture of the block's centre (top and the sides that show, together, are
   symmetric about it), so the homography's point is carried up to half the
   block's height along the ray from the camera.
4. The angle to close across: the principal axis for the bar; for a square
   block (whose second moments are the same in every direction) the angle of
   the tightest bounding box.
5. Pick: over the block, down along the tool axis, close the gripper until
   A's error stops changing (the stall, as in GRASP), AX, lift.
6. Place: over the target, down until the block nearly touches, open by as
   many counts as the fingers closed, up.
7. Home, and a second picture: if the block is not on the target (it can
   slip from the fingers), pick it up from where it is and try again.
"""
from __future__ import annotations

import math
import os
import sys

import numpy as np

from rhino_gym.client import RhinoClient

# rhino_gym/robots/rhino_xr3.toml: DH lengths (cm), soft home, coupling, counts
D1, A2, A3, A4, D5 = 26.04, 22.86, 22.86, 0.95, 16.83
Q_HOME = np.array([0.0, -math.pi / 2, math.pi / 2, 0.0, -math.pi / 2])
C = np.array([[1, 0, 0, 0, 0], [0, 1, 0, 0, 0], [0, 1, 1, 0, 0], [0, 1, 1, 1, 0],
              [0, 0, 0, 0, 1]], dtype=float)
DEG_PER_COUNT = np.array([0.2269, 0.1135, 0.1135, 0.1135, 0.3125])
MOTORS = "FEDCB"

MARK_LEVEL = 40  # grey: the marks are black (about 25), the blocks 44 and up
BLOCK_LEVEL = 150  # grey: the blocks (44..114) against the table (219) and the arm's tops
ARM_STRIP = (27.0, 7.0)  # the handout's strip the arm covers at home, a little widened (cm)
BASE_RADIUS = 14.0  # cm: the arm's base and its shoulder show dark sides within this
MARK_CLEAR = 3.0  # cm: a dark region this near a mark is the mark
MIN_AREA = 1.5  # cm^2: smaller dark specks are not blocks

GRASP_Z = 0.4  # cm: tool tip (the finger ends) above the table when closing
PLACE_Z = 0.7  # ... when letting go: the block's bottom 0.3 cm up
SAFE_Z = 12.0  # cm: a carried block clears every other block this high
CLOSE = 60  # counts of A: more than the fingers travel onto the smallest block
STEADY = 6  # equal answers of A? in a row: the fingers have stopped on the block
POLL = 0.05  # s between polls
ATTEMPTS = 3  # pick-and-place tries: a look from home after each says whether it worked
GOOD_ENOUGH = 0.5  # cm: a block seen this near the target is on it


# -- the job -----------------------------------------------------------------------------------
class Job:
    """The job on stdin: block name, target (x, y), sizes, marks, the nominal camera."""

    def __init__(self, text: str) -> None:
        self.sizes: dict[str, tuple[float, float, float]] = {}
        self.marks: list[tuple[float, float]] = []
        self.mark_height = 0.0
        for line in text.splitlines():
            words = line.split()
            if not words or words[0].startswith("#"):
                continue
            key, values = words[0], words[1:]
            if key == "block":
                self.block = values[0]
            elif key == "target":
                self.target = (float(values[0]), float(values[1]))
            elif key == "size":
                self.sizes[values[0]] = tuple(float(v) for v in values[1:4])
            elif key == "mark":
                self.marks.append((float(values[0]), float(values[1])))
            elif key == "mark_height":
                self.mark_height = float(values[0])
            elif key == "camera":
                self.camera = np.array([float(v) for v in values[:3]])
            elif key == "focal":
                self.focal = float(values[0])
            elif key == "image":
                self.width, self.height = int(values[0]), int(values[1])


# -- vision ------------------------------------------------------------------------------------
def regions(mask: np.ndarray) -> list[np.ndarray]:
    """8-connected regions of a bool image, each as an (n, 2) array of (u, v) pixels.

    Row by row, the runs of True; a run joins every run of the row above that it touches
    (diagonally too); runs that join are one region (union-find over the runs).
    """
    runs = []  # (row, first column, last column + 1)
    for row in range(mask.shape[0]):
        edges = np.diff(np.concatenate([[0], mask[row].astype(np.int8), [0]]))
        starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
        runs.extend((row, s, e) for s, e in zip(starts, ends))
    parent = list(range(len(runs)))

    def root(k: int) -> int:
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    above, here, row_now = [], [], -1
    for k, (row, start, end) in enumerate(runs):
        if row != row_now:
            above, here = (here if row == row_now + 1 else []), []
            row_now = row
        for j in above:
            _, s, e = runs[j]
            if s <= end and start <= e:  # touching or overlapping, diagonals included
                parent[root(j)] = root(k)
        here.append(k)
    groups: dict[int, list[int]] = {}
    for k in range(len(runs)):
        groups.setdefault(root(k), []).append(k)
    out = []
    for members in groups.values():
        pixels = [(u, runs[k][0]) for k in members for u in range(runs[k][1], runs[k][2])]
        out.append(np.array(pixels, dtype=float))
    return out


def moments(pixels: np.ndarray) -> tuple[float, np.ndarray, float, float]:
    """Area (pixels), centroid (u, v), principal angle (rad, image) and elongation (the ratio of
    the principal axes' lengths), from the zeroth, first and central second moments."""
    centroid = pixels.mean(axis=0)
    d = pixels - centroid
    m20, m02, m11 = (d[:, 0] ** 2).mean(), (d[:, 1] ** 2).mean(), (d[:, 0] * d[:, 1]).mean()
    angle = 0.5 * math.atan2(2 * m11, m20 - m02)
    spread = math.hypot(m20 - m02, 2 * m11)
    major, minor = (m20 + m02 + spread) / 2, (m20 + m02 - spread) / 2
    return float(len(pixels)), centroid, angle, math.sqrt(major / max(minor, 1e-9))


def box_angle(points: np.ndarray) -> float:
    """The angle (rad, mod pi/2) of the smallest-area rectangle around the points (table cm):
    a square's second moments cannot tell its angle, its corners can."""
    def area(a: float) -> float:
        c, s = math.cos(a), math.sin(a)
        x, y = points @ np.array([c, s]), points @ np.array([-s, c])
        return (x.max() - x.min()) * (y.max() - y.min())

    best = min(np.radians(np.arange(0.0, 90.0, 1.0)), key=area)
    return min(best + np.radians(np.arange(-1.0, 1.01, 0.1)), key=area) % (math.pi / 2)


def fit_homography(pixels: np.ndarray, table: np.ndarray) -> np.ndarray:
    """H (3 x 3) with [x w, y w, w] = H [u, v, 1], from 4 or more points (least squares by the
    SVD: each point gives two rows of A h = 0)."""
    rows = []
    for (u, v), (x, y) in zip(pixels, table):
        rows.append([u, v, 1, 0, 0, 0, -x * u, -x * v, -x])
        rows.append([0, 0, 0, u, v, 1, -y * u, -y * v, -y])
    return np.linalg.svd(np.array(rows))[2][-1].reshape(3, 3)


def to_table(H: np.ndarray, uv: np.ndarray) -> np.ndarray:
    p = H @ np.array([uv[0], uv[1], 1.0])
    return p[:2] / p[2]


class Camera:
    """Pixels to the table: the homography at the marks' height, and the camera's (nominal)
    place to carry a point up to another height along its ray."""

    def __init__(self, H: np.ndarray, centre: np.ndarray, plane: float) -> None:
        self.H, self.centre, self.plane = H, centre, plane

    def point(self, uv: np.ndarray, height: float) -> np.ndarray:
        """(x, y) of what shows at pixel uv, known to be `height` cm above the table."""
        on_plane = to_table(self.H, uv)
        scale = (self.centre[2] - height) / (self.centre[2] - self.plane)
        return self.centre[:2] + (on_plane - self.centre[:2]) * scale

    def cm2_per_pixel(self, uv: np.ndarray) -> float:
        a, b, c = (to_table(self.H, uv + step) for step in ([0, 0], [1, 0], [0, 1]))
        (ux, uy), (vx, vy) = b - a, c - a
        return abs(float(ux * vy - uy * vx))


def nominal_pixel(job: Job, x: float, y: float, z: float = 0.0) -> np.ndarray:
    """Where the job's nominal camera (straight down, image up = +x, right = -y) shows a point."""
    depth = job.camera[2] - z
    return np.array([job.width / 2 - job.focal * (y - job.camera[1]) / depth,
                     job.height / 2 - 1 - job.focal * (x - job.camera[0]) / depth])


def calibrate(image: np.ndarray, job: Job) -> Camera:
    """The homography from the marks: each mark is the black region nearest where the nominal
    camera would show it (the real camera is a few cm off, the marks far apart)."""
    found = [moments(r)[1] for r in regions(image < MARK_LEVEL) if len(r) >= 20]
    pixels = []
    for x, y in job.marks:
        guess = nominal_pixel(job, x, y, job.mark_height / 2)
        pixels.append(min(found, key=lambda c: float(np.hypot(*(c - guess)))))
    H = fit_homography(np.array(pixels), np.array(job.marks))
    return Camera(H, job.camera, job.mark_height / 2)


def find_blocks(image: np.ndarray, camera: Camera, job: Job) -> dict[str, tuple[np.ndarray, float]]:
    """{name: ((x, y) of its centre, angle to close across)} for every block told apart."""
    far, half = ARM_STRIP
    named: dict[str, tuple[float, np.ndarray, float]] = {}
    for pixels in regions(image < BLOCK_LEVEL):
        area, centroid, angle, elongation = moments(pixels)
        where = camera.point(centroid, 0.0)
        if (where[0] < far and abs(where[1]) < half) or math.hypot(*where) < BASE_RADIUS:
            continue  # the arm, or its base
        if min(math.hypot(where[0] - x, where[1] - y) for x, y in job.marks) < MARK_CLEAR:
            continue  # a mark: as dark as any block
        cm2 = area * camera.cm2_per_pixel(centroid)
        if cm2 < MIN_AREA:
            continue

        def misfit(name: str) -> float:
            sx, sy, _ = job.sizes[name]
            return abs(math.log(cm2 / (sx * sy))) + abs(math.log(elongation / (max(sx, sy) / min(sx, sy))))

        name = min(job.sizes, key=misfit)
        if name in named and named[name][0] <= misfit(name):
            continue
        sx, sy, sz = job.sizes[name]
        centre = camera.point(centroid, sz / 2)
        if sx != sy:  # close across the short side: the long axis's angle on the table
            along = camera.point(centroid + 5 * np.array([math.cos(angle), math.sin(angle)]), sz / 2)
            dx, dy = along - centre
            across = math.atan2(dy, dx) + math.pi / 2
        else:
            across = box_angle(np.array([camera.point(p, sz) for p in pixels]))
        named[name] = (misfit(name), centre, across)
    return {name: (centre, across) for name, (_, centre, across) in named.items()}


# -- kinematics --------------------------------------------------------------------------------
D = np.array([D1, 0.0, 0.0, 0.0, D5])
A = np.array([0.0, A2, A3, A4, 0.0])
ALPHA = np.radians([-90.0, 0.0, 0.0, -90.0, 0.0])


def tool_frame(q: np.ndarray) -> np.ndarray:
    """The tool's 4 x 4 pose from the DH table (forward kinematics)."""
    frame = np.eye(4)
    for theta, d, a, alpha in zip(q, D, A, ALPHA):
        ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
        frame = frame @ np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                                  [0, sa, ca, d], [0, 0, 0, 1]])
    return frame


def joints_down(x: float, y: float, z: float, roll: float) -> np.ndarray:
    """The book's closed form for the tool pointing straight down (pitch q2 + q3 + q4 = 0) with
    its tip at (x, y, z) and roll q5; elbow up, as at home. ValueError out of reach."""
    q1 = math.atan2(y, x)
    b1 = math.hypot(x, y) - A4  # the wrist's distance from the base axis ...
    b2 = D1 - D5 - z  # ... and its height below the shoulder
    cos3 = (b1 * b1 + b2 * b2 - A2 * A2 - A3 * A3) / (2 * A2 * A3)
    if abs(cos3) >= 1:
        raise ValueError(f"({x:.1f}, {y:.1f}, {z:.1f}) is out of reach with the tool down")
    q3 = math.acos(cos3)
    c3, s3 = math.cos(q3), math.sin(q3)
    q2 = math.atan2((A2 + A3 * c3) * b2 - A3 * s3 * b1, (A2 + A3 * c3) * b1 + A3 * s3 * b2)
    return np.array([q1, q2, q3, -q2 - q3, roll])


def closing_yaw(q: np.ndarray) -> float:
    """The angle on the table of the line the fingers close along (the tool's y axis)."""
    y_axis = tool_frame(q)[:3, 1]
    return math.atan2(y_axis[1], y_axis[0])


def roll_for(x: float, y: float, across: float, near: float) -> float:
    """The roll q5 that makes the fingers close along `across` over (x, y): the closing line's
    angle turns with q5 one for one (the sign found by trying), and a line repeats every pi,
    so of the rolls that do it, the one nearest `near`."""
    base = closing_yaw(joints_down(x, y, 10.0, 0.0))
    turned = closing_yaw(joints_down(x, y, 10.0, 0.5))
    sign = 1.0 if math.sin(turned - base) > 0 else -1.0
    roll = sign * (across - base)
    return roll + math.pi * round((near - roll) / math.pi)


def counts_of(q: np.ndarray) -> np.ndarray:
    """Counts from hard home: the motor angles phi = C q from home over degrees per count."""
    return np.round(np.degrees(C @ (q - Q_HOME)) / DEG_PER_COUNT).astype(int)


# -- motion ------------------------------------------------------------------------------------
CHUNK = 40  # counts sent at a time in a long move: the 8-bit error counter never overflows
REFILL = 20  # ... and the next chunk goes once a motor's error is below this
LIFT_SPEED = 5.0  # cm/s of the tip up and down: the elbow and shoulder move a count or more
# every servo period, so the tip glides rather than jerks
UPDATE = 1 / 30  # s between the moves that carry the tip up or down a line
SETTLED = 1  # counts: at the end of a move, every error this small
PATIENCE = 30.0  # s a move may take before the arm is taken to be stuck


class Arm:
    """The arm through the line: the counts sent so far (from hard home, where it starts).

    The controller's servo brings a motor onto its count within a servo period, so a motor
    asked for a count now and then moves in jerks, each a sudden start and stop (a base count
    is 0.12 cm at 30 cm from the axis): enough to shake a held block loose. So long moves go
    in joint space with every motor at its full speed until it is there (`go`), high over the
    table; short moves up and down go along the line at a speed that keeps the elbow and
    shoulder moving every servo period (`vertical`), and the base, which does not move then,
    makes no jerks.
    """

    def __init__(self, line) -> None:
        self.line = line
        self.counts = np.zeros(5, dtype=int)  # commanded, from hard home (the start)
        self.tip = tool_frame(Q_HOME)[:3, 3]
        self.roll = Q_HOME[4]

    def errors(self, channels: str) -> list[int]:
        reply = self.line.send("\r".join(f"{c}?" for c in channels))
        if len(reply) < len(channels):
            raise RuntimeError(f"the controller answered {len(reply)} of {len(channels)} questions")
        return [byte - 32 for byte in reply]

    def settle(self, start: float) -> None:
        """Poll until every motor's error counter is (nearly) empty: the arm is there."""
        while max(self.errors(MOTORS)) > SETTLED:
            if self.line.time() - start > PATIENCE:
                raise RuntimeError(f"the arm has not got there in {PATIENCE:g} s: is it blocked?")
            self.line.wait(POLL)

    def go(self, x: float, y: float, z: float, roll: float | None = None) -> None:
        """Joint-space move to the tip at (x, y, z), the tool down."""
        roll = self.roll if roll is None else roll
        self.drive(counts_of(joints_down(x, y, z, roll)))
        self.tip, self.roll = np.array([x, y, z]), roll

    def home(self) -> None:
        """Back to hard home (counts 0), where the arm hides none of the blocks' places."""
        self.drive(np.zeros(5, dtype=int))
        self.tip, self.roll = tool_frame(Q_HOME)[:3, 3], Q_HOME[4]

    def drive(self, target: np.ndarray) -> None:
        """Each motor's counts to `target` in chunks, refilled before its counter empties, so
        each runs at full speed until it is there; then wait for the arm to settle."""
        left = target - self.counts
        start = self.line.time()
        while left.any():
            errors = self.errors(MOTORS)
            moves = []
            for k, motor in enumerate(MOTORS):
                if left[k] and errors[k] < REFILL:
                    n = int(max(-CHUNK, min(CHUNK, left[k])))
                    left[k] -= n
                    moves.append(f"{motor}{n:+d}")
            if moves:
                self.line.send("\r".join(moves))
            if self.line.time() - start > PATIENCE:
                raise RuntimeError(f"the arm has not got there in {PATIENCE:g} s: is it blocked?")
            self.line.wait(POLL)
        self.counts = target
        self.settle(start)

    def vertical(self, z: float) -> None:
        """Straight up or down to height z along the tool's axis, at LIFT_SPEED."""
        x, y, z0 = self.tip
        steps = max(1, math.ceil(abs(z - z0) / LIFT_SPEED / UPDATE))
        start = self.line.time()
        for k in range(1, steps + 1):
            q = joints_down(x, y, z0 + (z - z0) * k / steps, self.roll)
            moves = counts_of(q) - self.counts
            sends = [f"{m}{n:+d}" for m, n in zip(MOTORS, moves) if n]
            if sends:
                self.line.send("\r".join(sends))
            self.counts = self.counts + moves
            left = start + k * UPDATE - self.line.time()
            if left > 0:
                self.line.wait(left)
        self.settle(start)
        self.tip = np.array([x, y, z])

    def close(self) -> int:
        """Close on a block: A's error stops changing above 0 (the stall), then AX. Returns the
        counts the fingers travelled (to open by as many)."""
        self.line.send(f"A{CLOSE:+d}")
        last, same = -1, 0
        for _ in range(int(10.0 / POLL)):
            self.line.wait(POLL)
            error = self.errors("A")[0]
            same = same + 1 if error == last else 0
            last = error
            if same >= STEADY:
                break
        self.line.send("AX")
        if last == 0:
            print("the fingers closed on nothing")
        return CLOSE - last

    def open(self, counts: int) -> None:
        self.line.send(f"A{-counts:+d}")
        for _ in range(int(10.0 / POLL)):
            self.line.wait(POLL)
            if self.errors("A")[0] == 0:
                return


# -- the job -----------------------------------------------------------------------------------
def pick_and_place(arm: Arm, job: Job, block: tuple[np.ndarray, float]) -> None:
    """Over the block, down, close, up; over the target, down, open, up."""
    (bx, by), across = block
    arm.go(bx, by, SAFE_Z, roll_for(bx, by, across, arm.roll))
    arm.vertical(GRASP_Z)
    closed = arm.close()
    arm.vertical(SAFE_Z)
    tx, ty = job.target
    arm.go(tx, ty, SAFE_Z)
    arm.vertical(PLACE_Z)
    arm.open(closed)
    arm.vertical(SAFE_Z)


def vpick(line, job_text: str) -> None:
    """Calibrate, find the named block, pick it up and put it on the target; then look again
    from home and try again if it is not there (a block can slip in the fingers). `line` has
    send, wait, time and picture() (RhinoClient, or the grader's device line in-process)."""
    job = Job(job_text)
    arm = Arm(line)
    image = line.picture()
    camera = calibrate(image, job)
    for attempt in range(ATTEMPTS + 1):
        blocks = find_blocks(image, camera, job)
        if job.block not in blocks:
            raise SystemExit(f"no {job.block} in the picture (saw {', '.join(sorted(blocks))})")
        (bx, by), _ = blocks[job.block]
        off = math.hypot(bx - job.target[0], by - job.target[1])
        if attempt:
            print(f"the {job.block} is {off:.2f} cm from the target after try {attempt}")
            if off <= GOOD_ENOUGH:
                return
        if attempt == ATTEMPTS:
            raise SystemExit(f"could not put the {job.block} on the target in {ATTEMPTS} tries")
        pick_and_place(arm, job, blocks[job.block])
        arm.home()
        image = line.picture()


def main() -> None:
    port = sys.argv[1] if len(sys.argv) > 1 else os.environ["RHINO_PORT"]
    job_text = sys.stdin.read()
    with RhinoClient(port) as rhino:
        vpick(rhino, job_text)


if __name__ == "__main__":
    main()
