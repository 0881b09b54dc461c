"""RATE reference solution: resolved-motion rate control of the tool tip over the serial line.

Written as a student would: the robot file's numbers are copied in, the
Jacobian is worked out here, and the only way to the arm is controller
strings (and ~TIME / ~WAIT to keep time). The tool points down and its roll
stays put, so motors C (pitch, measured from the horizontal) and B (roll)
never move; the tip's position then depends on q1, q2, q3 with
q4 = pitch - q2 - q3, and the 3x3 Jacobian of that is what is inverted,
with damped least squares near its singularities.

Every UPDATE seconds: the point the tip should reach next on the path; the
step from where the commanded pose puts the tip (the counts sent are exact,
so the model never drifts); joint steps by damped least squares; motor steps
through the coupling, capped at each motor's speed; counts with the
fractions carried to the next update. Each update goes out as a servo period
begins, the sim time kept to the character (RateController), so its moves
all start in the same period.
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
MOTORS = "FEDCB"

UPDATE = 0.05  # s between updates (three servo periods): at 9600 baud three moves take
#                about 14 ms of line time, less than one servo period (1/60 s)
CHAR_TIME = 11 / 9600  # s one character takes on the line (7E2: 11 bits at 9600 baud)
SERVO_PERIOD = 1 / 60  # s: the controller's servo rate (the robot file's)
SIGMA_DAMP = 1.0  # cm/rad: below this smallest singular value, damping comes in
LAMBDA_MAX = 2.0  # cm/rad: the damping at the singularity itself
PATIENCE = 30.0  # s past the path's end without reaching it: the arm cannot, stop
ARRIVED = 0.15  # cm: the model tip this near the end is there, to within the counts


def tip(q: np.ndarray) -> np.ndarray:
    frame = np.eye(4)
    for theta, d, a, alpha in zip(q, D, A, ALPHA):
        ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
        frame = frame @ np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                                  [0, sa, ca, d], [0, 0, 0, 1]])
    return frame[:3, 3]


def arm_jacobian(q: np.ndarray) -> np.ndarray:
    """d tip / d(q1, q2, q3) with q4 = pitch - q2 - q3 and q5 held (cm/rad), by central
    differences: simple, and exact enough at 1e-6 rad."""
    h, columns = 1e-6, []
    for k in range(3):
        step = np.zeros(5)
        step[k] = h
        if k:
            step[3] = -h
        columns.append((tip(q + step) - tip(q - step)) / (2 * h))
    return np.array(columns).T


def damped_step(J: np.ndarray, dx: np.ndarray) -> np.ndarray:
    """Damped least squares: J^T (J J^T + lambda^2 I)^-1 dx, lambda^2 growing as the smallest
    singular value falls below SIGMA_DAMP (zero above it: exact tracking away from trouble)."""
    sigma = np.linalg.svd(J, compute_uv=False)[-1]
    damping = 0.0 if sigma >= SIGMA_DAMP else (1 - (sigma / SIGMA_DAMP) ** 2) * LAMBDA_MAX ** 2
    return J.T @ np.linalg.solve(J @ J.T + damping * np.eye(3), dx)


class Path:
    def __init__(self, words: list[str]) -> None:
        self.kind, numbers = words[0], np.array([float(w) for w in words[1:]])
        if self.kind == "line":
            self.start, self.end = numbers[:3], numbers[3:6]
            self.length = float(np.linalg.norm(self.end - self.start))
        else:
            self.centre, self.radius = numbers[:3], numbers[3]
            n = numbers[4:7] / np.linalg.norm(numbers[4:7])
            across = np.cross(n, [0.0, 0.0, 1.0])
            self.u = across / np.linalg.norm(across) if np.linalg.norm(across) > 1e-9 else np.array([1.0, 0, 0])
            self.v, self.angle0 = np.cross(n, self.u), math.radians(numbers[7])
            self.length = 2 * math.pi * self.radius

    def point(self, s: float) -> np.ndarray:
        s = min(max(s, 0.0), self.length)
        if self.kind == "line":
            return self.start + s / self.length * (self.end - self.start)
        angle = self.angle0 + s / self.radius
        return self.centre + self.radius * (math.cos(angle) * self.u + math.sin(angle) * self.v)


class RateController:
    """Keeps the pose the counts sent so far command, the fractions not yet sent, and the
    sim time to the character.

    `~TIME` answers the time of the last servo period, without the characters sent since
    (1.15 ms each). An update's moves reach the controller one after the other; if a servo
    period begins among them, their motors start a period apart and the tip leaves the
    path by a millimetre or more. So the controller counts its characters' time too, and
    every update starts as a servo period does (UPDATE is three of them, the first path
    starts at 0): its moves all arrive within that period.
    """

    def __init__(self, line, q0: np.ndarray) -> None:
        self.line, self.q = line, q0.copy()
        self.carry = np.zeros(5)
        self.clock = line.time()  # nothing sent yet: this is the time to the character

    def now(self) -> float:
        """The sim time: the clock, unless ~TIME is a servo period or more ahead of it (a
        realtime line, where more than the characters' time passes; ~TIME's 4 decimals
        may be ahead by a little on any line)."""
        told = self.line.time()
        if told >= self.clock + SERVO_PERIOD:
            self.clock = told
        return self.clock

    def send(self, commands: str) -> None:
        reply = self.line.send(commands)
        self.clock += (len(commands) + 1 + len(reply)) * CHAR_TIME  # each with its CR

    def wait_until(self, t: float) -> None:
        left = t - self.now()
        if left > 0:
            ms = math.ceil(left * 1e6) / 1e3  # ~WAIT in whole microseconds, never short of t
            self.line.wait(ms / 1e3)
            self.clock += ms / 1e3

    def step_towards(self, target: np.ndarray) -> float:
        """Send one update's moves toward target; returns how far the model tip is from it."""
        dx = target - tip(self.q)
        dq3 = damped_step(arm_jacobian(self.q), dx)
        dq = np.array([dq3[0], dq3[1], dq3[2], -dq3[1] - dq3[2], 0.0])
        dphi = C @ dq
        # no motor faster than its speed: the whole step shrinks, its direction kept
        scale = max(1.0, float(np.max(np.abs(dphi) / (MAX_SPEED * UPDATE))))
        exact = dphi / scale / RAD_PER_COUNT + self.carry
        counts = np.round(exact).astype(int)
        self.carry = exact - counts
        moves = [f"{m}{n:+d}" for m, n in zip(MOTORS, counts) if n]
        if moves:
            self.send("\r".join(moves))
        self.q = self.q + np.linalg.solve(C, counts * RAD_PER_COUNT)
        return float(np.linalg.norm(dx))

    def follow(self, path: Path, speed: float) -> bool:
        """Trace the path at speed; False if the arm could not get to its end in time."""
        start, k, duration = self.now(), 0, path.length / speed
        while True:
            k += 1
            s = speed * k * UPDATE
            miss = self.step_towards(path.point(s))
            self.wait_until(start + k * UPDATE)
            if s >= path.length and miss < ARRIVED:
                return True
            if k * UPDATE > duration + PATIENCE:
                print(f"stopped {miss:.2f} cm short of the path's end: the arm cannot follow "
                      "it further (a singularity or the envelope's edge)")
                return False


def parse_job(text: str) -> tuple[float, np.ndarray, list[Path]]:
    """speed (cm/s), the start joint angles (rad) and the paths of the job on stdin."""
    lines = [line.split() for line in text.splitlines() if line.strip()]
    speed = next(float(w[1]) for w in lines if w[0] == "speed")
    q0 = np.radians([float(v) for v in next(w for w in lines if w[0] == "start")[1:6]])
    return speed, q0, [Path(w[1:]) for w in lines if w[0] == "path"]


def rate(line, job: str) -> None:
    """Trace every path of the job in order. `line` has send, wait and time (the sim clock)."""
    speed, q0, paths = parse_job(job)
    controller = RateController(line, q0)
    for path in paths:
        controller.follow(path, speed)


def main() -> None:
    port = sys.argv[1] if len(sys.argv) > 1 else os.environ["RHINO_PORT"]
    job = sys.stdin.read()
    with RhinoClient(port) as rhino:
        rate(rhino, job)


if __name__ == "__main__":
    main()
