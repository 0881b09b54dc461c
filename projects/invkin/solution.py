"""INVKIN reference solution: the book's closed form, counts from it, and a program that drives there."""
from __future__ import annotations

import math

import numpy as np

from rhino_gym.envs.line import Line, drive_counts
from rhino_gym.kinematics import Unreachable, inverse_kinematics, joint_to_counts
from rhino_gym.robots import load_robot

ROBOT = load_robot()


def w_to_joints(w) -> np.ndarray | None:
    try:
        return inverse_kinematics(np.asarray(w, dtype=float), ROBOT)
    except Unreachable:
        return None


def go_to(line: Line, w) -> bool:
    q = w_to_joints(w)
    if q is None:
        return False
    counts = joint_to_counts(q, ROBOT)
    return drive_counts(line, {m.channel: int(n) for m, n in zip(ROBOT.motors, counts)})
