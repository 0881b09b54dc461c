"""THREAD reference solution: straight-line motion of the tool (chapter 5.4) over the serial line.

Written as a student would: the robot file's numbers are copied in, forward
and inverse kinematics are worked out here, and the only way to the arm is
controller strings (with ~TIME / ~WAIT to keep time).

Every move is a straight line of the tool tip, with the tool's pitch (motor
C's angle, q2 + q3 + q4) going linearly from its start value to its end value
and the roll held. Along a line the arm goes through knots: the line's ends,
then, by the bounded-deviation rule, the midpoint of any stretch whose
joint-space midpoint puts the tip more than TOLERANCE cm off the line, until
no stretch strays. Between knots the joints move in step (joint
interpolation), streamed as small relative moves every UPDATE seconds so that
every motor starts and stops together. An opening is threaded by a line
from its standoff point, the rod's tip STANDOFF cm before its plane, to DEPTH
cm past it, and the same line back out; transits join the standoff points.
A pose the arm cannot take is refused before anything moves (the reason is
printed, and the opening skipped).
"""
from __future__ import annotations

import math
import os
import sys

import numpy as np

from rhino_gym.client import RhinoClient

# rhino_gym/robots/rhino_xr3.toml
D = np.array([26.04, 0.0, 0.0, 0.0, 16.83])
A = np.array([0.0, 22.86, 22.86, 0.95, 0.0])
ALPHA = np.radians([-90.0, 0.0, 0.0, -90.0, 0.0])
C = np.array([[1, 0, 0, 0, 0], [0, 1, 0, 0, 0], [0, 1, 1, 0, 0], [0, 1, 1, 1, 0],
              [0, 0, 0, 0, 1]], dtype=float)
RAD_PER_COUNT = np.radians([0.2269, 0.1135, 0.1135, 0.1135, 0.3125])
MAX_SPEED = np.radians([13.917, 18.556, 18.556, 18.556, 30.0])  # motor deg/s
LOW = np.radians([-170.0, -160.0, -110.0, -135.0, -1e9])  # motor-angle stops
HIGH = np.radians([170.0, -20.0, 80.0, 135.0, 1e9])
MOTORS = "FEDCB"

TOLERANCE = 0.05  # cm: the most a knot stretch's joint-space midpoint may stray from the line
MAX_HALVINGS = 12  # a stretch halved this often and still straying: refuse the line
UPDATE = 0.05  # s between streamed moves (three servo periods)
CHAR_TIME = 11 / 9600  # s one character takes on the line (7E2: 11 bits at 9600 baud)
SERVO_PERIOD = 1 / 60  # s: the controller's servo rate (the robot file's)
THREAD_SPEED = 4.0  # cm/s of the tool tip through an opening
TRANSIT_SPEED = 6.0  # cm/s between openings
MOTOR_SHARE = 0.8  # of each motor's speed, the most a stretch asks of it


class Refused(ValueError):
    """A pose or line the arm cannot take: nothing is sent for it."""


def frame(q: np.ndarray) -> np.ndarray:
    """The tool frame T_05 (4x4, cm) from the DH table."""
    t = np.eye(4)
    for theta, d, a, alpha in zip(q, D, A, ALPHA):
        ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
        t = t @ np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                          [0, sa, ca, d], [0, 0, 0, 1]])
    return t


def pitch_of(point: np.ndarray, axis: np.ndarray) -> float:
    """The tool pitch that points the tool along `axis` at `point`: the approach of a five-axis
    arm lies in the vertical plane through the base axis and the tip, at angle q2 + q3 + q4
    from straight down (toward the outside for a negative pitch)."""
    heading = math.atan2(point[1], point[0])
    return math.atan2(-(axis[0] * math.cos(heading) + axis[1] * math.sin(heading)), -axis[2])


def solve(point: np.ndarray, pitch: float, roll: float) -> np.ndarray:
    """Joint angles putting the tip at `point` with this pitch and roll (elbow up), or Refused."""
    x, y, z = point
    radius = math.hypot(x, y)
    if radius < 1.0:
        raise Refused(f"the tip point {np.round(point, 2)} is on the base axis (q1 undefined)")
    q1 = math.atan2(y, x)
    c234, s234 = math.cos(pitch), math.sin(pitch)
    # the wrist: back from the tip along the approach by d5, then by a4 across it
    b1 = radius - A[3] * c234 + D[4] * s234
    b2 = D[0] - A[3] * s234 - D[4] * c234 - z
    cos3 = (b1 * b1 + b2 * b2 - A[1] ** 2 - A[2] ** 2) / (2 * A[1] * A[2])
    if abs(cos3) > 1.0:
        raise Refused(f"the tip point {np.round(point, 2)} is out of reach at this pitch")
    q3 = math.acos(cos3)
    if math.sin(q3) < 0.05:
        raise Refused(f"the arm would be stretched straight at {np.round(point, 2)}")
    k1, k2 = A[1] + A[2] * math.cos(q3), A[2] * math.sin(q3)
    q2 = math.atan2(k1 * b2 - k2 * b1, k1 * b1 + k2 * b2)
    q = np.array([q1, q2, q3, pitch - q2 - q3, roll])
    phi = C @ q
    for motor, value, low, high in zip(MOTORS, phi, LOW, HIGH):
        if not low <= value <= high:
            raise Refused(f"motor {motor} would be at {math.degrees(value):.1f} deg, past its stop")
    return q


class StraightLine:
    """The tool tip from p0 to p1, the pitch from pitch0 to pitch1, the roll held."""

    def __init__(self, p0, pitch0: float, p1, pitch1: float, roll: float) -> None:
        self.p0, self.p1 = np.asarray(p0, float), np.asarray(p1, float)
        self.pitch0, self.pitch1, self.roll = pitch0, pitch1, roll

    def at(self, s: float) -> tuple[np.ndarray, float]:
        return self.p0 + s * (self.p1 - self.p0), self.pitch0 + s * (self.pitch1 - self.pitch0)

    def joints(self, s: float) -> np.ndarray:
        point, pitch = self.at(s)
        return solve(point, pitch, self.roll)

    def knots(self) -> list[tuple[float, np.ndarray]]:
        """(fraction of the line, joint angles) at the knots, start to end: bounded deviation
        (chapter 5.4)."""
        start, end = self.joints(0.0), self.joints(1.0)
        return [(0.0, start)] + self._split(0.0, start, 1.0, end, 0)

    def _split(self, s0: float, q0: np.ndarray, s1: float, q1: np.ndarray, depth: int) -> list:
        middle = (s0 + s1) / 2
        joint_tip = frame((q0 + q1) / 2)[:3, 3]
        if np.linalg.norm(joint_tip - self.at(middle)[0]) <= TOLERANCE:
            return [(s1, q1)]
        if depth >= MAX_HALVINGS:
            raise Refused("the joint path keeps straying from the line (a singularity near it?)")
        qm = self.joints(middle)
        return self._split(s0, q0, middle, qm, depth + 1) + self._split(middle, qm, s1, q1, depth + 1)


class Streamer:
    """Sends relative moves over time; keeps the counts sent since the start (the encoders
    read 0 there), so the commanded pose never drifts from the plan.

    It keeps the sim time to the character: `~TIME` answers the time of the last servo
    period, without the characters sent since (1.15 ms each at 9600 baud). A move's motors
    must all start in the same servo period, or the tip leaves the line for a period; so
    each update starts as a servo period does, its characters' time counted here.
    """

    def __init__(self, line, q_start: np.ndarray) -> None:
        self.line = line
        self.phi_start = C @ q_start
        self.sent = np.zeros(5, dtype=int)
        self.clock = line.time()  # nothing sent yet: this is the time to the character

    def now(self) -> float:
        """The clock, unless ~TIME is a servo period or more ahead (a realtime line)."""
        told = self.line.time()
        if told >= self.clock + SERVO_PERIOD:
            self.clock = told
        return self.clock

    def go_to(self, q: np.ndarray) -> None:
        """Send the moves that bring the commanded counts to joint angles q."""
        target = np.round((C @ q - self.phi_start) / RAD_PER_COUNT).astype(int)
        moves = target - self.sent
        self.sent = target
        text = "\r".join(f"{m}{n:+d}" for m, n in zip(MOTORS, moves) if n)
        if text:
            reply = self.line.send(text)
            self.clock += (len(text) + 1 + len(reply)) * CHAR_TIME  # each command with its CR

    def wait_until(self, t: float) -> None:
        left = t - self.now()
        if left > 0:
            ms = math.ceil(left * 1e6) / 1e3  # ~WAIT in whole microseconds, never short of t
            self.line.wait(ms / 1e3)
            self.clock += ms / 1e3

    def follow(self, knots: list[tuple[float, np.ndarray]], length: float, speed: float) -> None:
        """Joint-interpolate from knot to knot at about `speed` cm/s of the tip (slower where
        a motor would pass MOTOR_SHARE of its speed), a move every UPDATE seconds."""
        for (s0, q0), (s1, q1) in zip(knots, knots[1:]):
            dphi = np.abs(C @ (q1 - q0))
            duration = max((s1 - s0) * length / speed, float(np.max(dphi / (MOTOR_SHARE * MAX_SPEED))))
            steps = max(1, math.ceil(duration / UPDATE))
            for k in range(1, steps + 1):
                start = self.now()
                self.go_to(q0 + (q1 - q0) * k / steps)
                self.wait_until(start + UPDATE)


def parse_job(text: str) -> dict:
    job: dict = {"openings": []}
    for words in (line.split() for line in text.splitlines() if line.strip()):
        values = [float(w) for w in words[1:]]
        if words[0] == "opening":
            job["openings"].append((np.array(values[:3]), np.array(values[3:6])))
        elif words[0] == "start":
            job["start"] = np.radians(values[:5])
        else:
            job[words[0]] = values
    return job


def thread(line, text: str) -> None:
    """Thread every opening of the job in order. `line` has send, wait and time (sim clock)."""
    job = parse_job(text)
    rod, standoff, depth = job["rod"][0], job["standoff"][0], job["depth"][0]
    q = job["start"]
    roll = q[4]
    stream = Streamer(line, q)
    here, pitch = frame(q)[:3, 3], float(q[1] + q[2] + q[3])
    for number, (centre, axis) in enumerate(job["openings"], 1):
        axis = axis / np.linalg.norm(axis)
        tilt = pitch_of(centre, axis)
        outside = centre - (rod + standoff) * axis  # the tool tip with the rod's tip before the plane
        inside = centre - (rod - depth) * axis  # ... and past it
        try:
            legs = [(StraightLine(here, pitch, outside, tilt, roll), TRANSIT_SPEED),
                    (StraightLine(outside, tilt, inside, tilt, roll), THREAD_SPEED),
                    (StraightLine(inside, tilt, outside, tilt, roll), THREAD_SPEED)]
            plans = [(leg.knots(), float(np.linalg.norm(leg.p1 - leg.p0)), speed) for leg, speed in legs]
        except Refused as why:
            print(f"opening {number} skipped: {why}")
            continue
        for knots, length, speed in plans:
            stream.follow(knots, length, speed)
        here, pitch = outside, tilt
    stream.wait_until(stream.clock + 0.5)  # let the last moves finish


def main() -> None:
    port = sys.argv[1] if len(sys.argv) > 1 else os.environ["RHINO_PORT"]
    job = sys.stdin.read()
    with RhinoClient(port) as rhino:
        thread(rhino, job)


if __name__ == "__main__":
    main()
