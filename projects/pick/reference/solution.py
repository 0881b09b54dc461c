"""PICK reference solution: blocks from the gravity feeder to the targets, over the serial line.

Written as a student would: the robot file's numbers copied in, the book's closed-form
inverse kinematics written out (a graded program cannot import rhino_gym.kinematics), and the
only way to the arm is controller strings (with ~TIME and ~WAIT to keep time).

For every block, chapter 5.1's four points, each with the tool's approach vector r:

* pick point: where the tool tip grips the front block in the chute; r is the chute floor's
  normal, reversed (the block lies tilted by the slope, and the fingers must meet it square);
* lift-off point: the pick point backed off NU cm along r, so the block leaves the chute
  straight out of it, clear of the stop and of the next block;
* set-down point: the place point backed off NU cm along its r (straight down);
* place point: where the tool tip is when the block sits on its target.

Chapter 5.2's speed variation: slow (SLOW cm/s, a straight line metered out every UPDATE
seconds) between the lift-off point and the pick point and between the set-down point and
the place point, where the gripper is near the part; fast between those (every motor's
move spread so all finish together, the slowest motor at full speed).

The grasp is GRASP's: close channel A, poll A? until the error stops changing, clear the
stall with AX. The release opens A by exactly the counts it closed.
"""
from __future__ import annotations

import math
import os
import sys

import numpy as np

from rhino_gym.client import RhinoClient
from rhino_gym.controller.protocol import decode_question

# rhino_gym/robots/rhino_xr3.toml: DH lengths (cm), hard home, coupling, counts, speeds
D1, A2, A3, A4, D5 = 26.04, 22.86, 22.86, 0.95, 16.83
DH_D = [D1, 0.0, 0.0, 0.0, D5]
DH_A = [0.0, A2, A3, A4, 0.0]
DH_ALPHA = [-math.pi / 2, 0.0, 0.0, -math.pi / 2, 0.0]
Q_HOME = np.array([0.0, -math.pi / 2, math.pi / 2, 0.0, -math.pi / 2])
C = np.array([[1, 0, 0, 0, 0], [0, 1, 0, 0, 0], [0, 1, 1, 0, 0], [0, 1, 1, 1, 0],
              [0, 0, 0, 0, 1]], dtype=float)
DEG_PER_COUNT = np.array([0.2269, 0.1135, 0.1135, 0.1135, 0.3125])
MAX_SPEED = np.array([13.917, 18.556, 18.556, 18.556, 30.0])  # motor deg/s
MOTORS = "FEDCB"

UPDATE = 0.05  # s between metered moves: five moves take about 25 ms of line time at 9600 baud
NU = 4.0  # cm from the pick (place) point back along the approach to the lift-off (set-down)
SLOW = 2.0  # cm/s of the tool tip near the part
FAST_SHARE = 0.95  # of its speed the slowest motor is asked for between the parts
GRIP_DEPTH = 0.65  # cm: the tool tip below the block's centre, so the finger tips are 0.6
#                    cm above its bottom face
CLOSE = 60  # counts of A: more than the fingers can close on a 2.5 cm block
STEADY_POLLS = 5  # equal nonzero A? answers in a row, POLL apart: the fingers have stopped
POLL = 0.05  # s
SETTLED = 1  # counts of error on every arm motor: the arm has arrived


# -- kinematics, from the book ---------------------------------------------------------------
def tool_frame(q: np.ndarray) -> np.ndarray:
    """The tool frame (4x4, cm) of joint angles q, by the DH table."""
    frame = np.eye(4)
    for theta, d, a, alpha in zip(q, DH_D, DH_A, DH_ALPHA):
        ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
        frame = frame @ np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                                  [0.0, sa, ca, d], [0.0, 0.0, 0.0, 1.0]])
    return frame


def joints_for(point: np.ndarray, approach: np.ndarray, roll: float) -> np.ndarray:
    """The book's closed form for the tool tip at `point` with approach vector `approach` (in
    the arm's vertical plane), elbow up, tool roll q5 = `roll`."""
    w = np.concatenate([point, math.exp(roll / math.pi) * approach / np.linalg.norm(approach)])
    q1 = math.atan2(w[1], w[0])
    c1, s1 = math.cos(q1), math.sin(q1)
    q234 = math.atan2(-(c1 * w[3] + s1 * w[4]), -w[5])
    c234, s234 = math.cos(q234), math.sin(q234)
    b1 = c1 * w[0] + s1 * w[1] - A4 * c234 + D5 * s234
    b2 = D1 - A4 * s234 - D5 * c234 - w[2]
    cos3 = (b1 * b1 + b2 * b2 - A2 * A2 - A3 * A3) / (2 * A2 * A3)
    if abs(cos3) >= 1.0:
        raise ValueError(f"{np.round(point, 2)} is out of reach")
    q3 = math.acos(cos3)
    c3, s3 = math.cos(q3), math.sin(q3)
    q2 = math.atan2((A2 + A3 * c3) * b2 - A3 * s3 * b1, (A2 + A3 * c3) * b1 + A3 * s3 * b2)
    return np.array([q1, q2, q3, q234 - q2 - q3, roll])


def roll_for(point: np.ndarray, approach: np.ndarray, grip: np.ndarray, near: float,
             step: float) -> float:
    """The roll q5 that closes the fingers (tool y) along `grip`, of those `step` apart (pi for
    any block, pi/2 for a square one), nearest to `near`. Roll turns the tool about its
    approach: tool y = -sin(q5) x4 + cos(q5) y4, with x4, y4 the frame at q5 = 0."""
    frame = tool_frame(joints_for(point, approach, 0.0))
    x4, y4 = frame[:3, 0], frame[:3, 1]
    roll = math.atan2(-float(x4 @ grip), float(y4 @ grip))
    return roll + step * round((near - roll) / step)


def place_roll(place_point: np.ndarray, yaw: float, pick_y: np.ndarray, near: float,
               step: float) -> float:
    """The roll at a place point that leaves the block at `yaw`, of those `step` apart (a
    square block's four), that turns it least about the vertical from the way it lay in the
    chute: the tool's y axis (from finger to finger) nearest its direction at the pick. The
    less the block turns in the hold, the cleaner the fingers let go of it. Then the one of
    its 2 pi turns nearest `near` (the roll motor turns without end)."""
    down = np.array([0.0, 0.0, -1.0])
    grip = np.array([-math.sin(yaw), math.cos(yaw), 0.0])  # the block's y axis there
    first = roll_for(place_point, down, grip, 0.0, math.pi)
    rolls = [first + k * step for k in range(round(2 * math.pi / step))]
    best = max(rolls, key=lambda r: float(tool_frame(joints_for(place_point, down, r))[:3, 1]
                                          @ pick_y))
    return best + 2 * math.pi * round((near - best) / (2 * math.pi))


def counts_of(q: np.ndarray) -> np.ndarray:
    """Counts from hard home of F, E, D, C, B: motor angles over degrees per count, rounded."""
    exact = np.degrees(C @ (q - Q_HOME)) / DEG_PER_COUNT
    return (np.sign(exact) * np.floor(np.abs(exact) + 0.5)).astype(int)


# -- the job --------------------------------------------------------------------------------
def parse_job(text: str) -> dict:
    """The feeder, the block and the targets of the job on stdin (README.md)."""
    job: dict = {"targets": []}
    for words in (line.split() for line in text.splitlines()):
        if not words or words[0].startswith("#"):
            continue
        numbers = [float(v) for v in words[1:]]
        if words[0] == "feeder":
            job["pick"] = np.array(numbers[:3])
            job["heading"], job["slope"] = math.radians(numbers[3]), math.radians(numbers[4])
        elif words[0] == "block":
            job["block"] = np.array(numbers[:3])
        elif words[0] == "target":
            job["targets"].append((np.array(numbers[1:4]), math.radians(numbers[4])))
    return job


# -- the arm --------------------------------------------------------------------------------
class Arm:
    """The counts sent so far (from hard home, where the arm starts) and the pose they command."""

    def __init__(self, line) -> None:
        self.line = line
        self.sent = np.zeros(5, dtype=int)
        self.q = Q_HOME.copy()
        self.grip_counts = 0

    def wait_until(self, t: float) -> None:
        left = t - self.line.time()
        if left > 0:
            self.line.wait(left)

    def send_counts(self, target: np.ndarray) -> None:
        moves = target - self.sent
        text = "\r".join(f"{m}{int(n):+d}" for m, n in zip(MOTORS, moves) if n)
        if text:
            self.line.send(text)
        self.sent = target.copy()

    def settle(self, limit: float = 5.0) -> None:
        """Poll the arm motors until each has drained its error counter (or `limit` s pass)."""
        start = self.line.time()
        while self.line.time() - start < limit:
            reply = self.line.send("\r".join(f"{m}?" for m in MOTORS))
            if len(reply) == len(MOTORS) and max(decode_question(b) for b in reply) <= SETTLED:
                return
            self.line.wait(POLL)

    def slow_line(self, start: np.ndarray, end: np.ndarray, approach: np.ndarray,
                  roll: float) -> None:
        """The tool tip along the straight line at SLOW cm/s, the approach and roll held: a
        point every UPDATE s, its counts sent, the clock kept."""
        steps = max(1, math.ceil(np.linalg.norm(end - start) / SLOW / UPDATE))
        t0 = self.line.time()
        for k in range(1, steps + 1):
            self.q = joints_for(start + (end - start) * k / steps, approach, roll)
            self.send_counts(counts_of(self.q))
            self.wait_until(t0 + k * UPDATE)
        self.settle()

    def fast_to(self, q: np.ndarray) -> None:
        """Every motor's move spread over the time the slowest needs at FAST_SHARE of its
        speed, so all arrive together (joint-interpolated motion), metered every UPDATE s."""
        start, target = self.sent.copy(), counts_of(q)
        seconds = np.abs(target - start) * DEG_PER_COUNT / (FAST_SHARE * MAX_SPEED)
        steps = max(1, math.ceil(float(seconds.max()) / UPDATE))
        t0 = self.line.time()
        for k in range(1, steps + 1):
            exact = start + (target - start) * k / steps
            self.send_counts((np.sign(exact) * np.floor(np.abs(exact) + 0.5)).astype(int))
            self.wait_until(t0 + k * UPDATE)
        self.q = q.copy()
        self.settle()

    def grasp(self) -> bool:
        """GRASP's detection: close A, poll A? until it answers the same nonzero error
        STEADY_POLLS times in a row, then AX clears the stall. Remembers how far A closed."""
        self.line.send(f"A+{CLOSE}")
        last, steady = None, 0
        for _ in range(100):
            reply = self.line.send("A?")
            self.line.wait(POLL)
            if not reply:
                continue
            value = decode_question(reply[-1])
            steady = steady + 1 if value == last and value > 0 else 0
            last = value
            if steady >= STEADY_POLLS:
                self.line.send("AX")
                self.grip_counts = CLOSE - value
                return True
        self.line.send("AX")
        return False

    def release(self) -> None:
        """Open A by the counts it closed, and wait until it has."""
        self.line.send(f"A-{self.grip_counts}")
        for _ in range(60):
            self.line.wait(POLL)
            reply = self.line.send("A?")
            if reply and decode_question(reply[-1]) == 0:
                break
        self.grip_counts = 0


# -- the cycle ------------------------------------------------------------------------------
def pick_block(arm: Arm, lift_off: np.ndarray, pick_point: np.ndarray, approach: np.ndarray,
               roll: float) -> bool:
    """Fast to the lift-off point, slowly in along the approach to the pick point, grasp by
    the stall, slowly back out to the lift-off point."""
    arm.fast_to(joints_for(lift_off, approach, roll))
    arm.slow_line(lift_off, pick_point, approach, roll)
    held = arm.grasp()
    arm.slow_line(pick_point, lift_off, approach, roll)
    return held


def place_block(arm: Arm, set_down: np.ndarray, place_point: np.ndarray, approach: np.ndarray,
                roll: float) -> None:
    """Fast to the set-down point, slowly down to the place point, let go, slowly back up."""
    arm.fast_to(joints_for(set_down, approach, roll))
    arm.slow_line(set_down, place_point, approach, roll)
    arm.release()
    arm.slow_line(place_point, set_down, approach, roll)


def pick(line, job_text: str) -> None:
    """Every target in order: a block from the feeder, then onto the target. `line` has send,
    wait and time (the sim clock)."""
    job = parse_job(job_text)
    heading, slope = job["heading"], job["slope"]
    size = job["block"]
    step = math.pi / 2 if abs(size[0] - size[1]) < 1e-9 else math.pi  # a square block's turns
    normal = np.array([math.sin(slope) * math.cos(heading), math.sin(slope) * math.sin(heading),
                       math.cos(slope)])  # out of the chute's floor
    across = np.array([-math.sin(heading), math.cos(heading), 0.0])
    # the pick point and its approach vector, r = -normal; the lift-off point NU back along r
    pick_point = job["pick"] - GRIP_DEPTH * normal
    lift_off = pick_point + NU * normal
    # at the pick the fingers close across the chute: the stop and the next block are on the
    # other two sides
    pick_roll = roll_for(pick_point, -normal, across, Q_HOME[4], math.pi)
    pick_y = tool_frame(joints_for(pick_point, -normal, pick_roll))[:3, 1]
    up = np.array([0.0, 0.0, 1.0])
    arm = Arm(line)
    for centre, yaw in job["targets"]:
        pick_block(arm, lift_off, pick_point, -normal, pick_roll)
        # the place point and its approach vector, r = down; the set-down point NU above it.
        # The block turns with the tool, its y axis along the grip.
        place_point = centre - GRIP_DEPTH * up
        set_down = place_point + NU * up
        roll = place_roll(place_point, yaw, pick_y, pick_roll, step)
        place_block(arm, set_down, place_point, -up, roll)


def main() -> None:
    port = sys.argv[1] if len(sys.argv) > 1 else os.environ["RHINO_PORT"]
    job = sys.stdin.read()
    with RhinoClient(port) as rhino:
        pick(rhino, job)


if __name__ == "__main__":
    main()
