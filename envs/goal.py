"""Goals for `obs_mode="goal"`: points the task wants somewhere, and the reward for getting them there.

A goal is one or more 3-D points (cm in the base frame): the achieved goal is
where the task's points are (the tool tip, blocks, the rod's tip), the
desired goal where they should be. In the observation both are divided by
the arm's reach (`length_scale`), so they lie in [-1, 1] as the rest of the
goal observation does; `goal_reward` multiplies back and works in cm, batched
over any leading dimensions, which is what HER's relabelling calls.
"""
from __future__ import annotations

import numpy as np

from rhino_gym.robots import RobotSpec

DENSE_SCALE = 10.0  # cm of summed distance per unit of dense reward
REWARD_TYPES = ("dense", "sparse")


def length_scale(robot: RobotSpec) -> float:
    """cm: the sum of the DH lengths, which no point of the arm (or its reach) can exceed."""
    return float(sum(abs(row.a) + abs(row.d) for row in robot.dh))


def goal_distances(achieved: np.ndarray, desired: np.ndarray, scale: float) -> np.ndarray:
    """cm between each achieved point and its desired point: shape (..., points)."""
    a = np.asarray(achieved, dtype=np.float64)
    d = np.asarray(desired, dtype=np.float64)
    if a.shape != d.shape or a.shape[-1] % 3:
        raise ValueError(f"achieved and desired goals must have the same shape, a multiple of 3 "
                         f"long, got {a.shape} and {d.shape}")
    difference = (a - d).reshape(*a.shape[:-1], -1, 3)
    return np.linalg.norm(difference, axis=-1) * scale


def goal_reached(achieved: np.ndarray, desired: np.ndarray, scale: float,
                 threshold: float) -> np.ndarray:
    """Whether every point is within `threshold` cm of its place: shape (...)."""
    return np.all(goal_distances(achieved, desired, scale) <= threshold, axis=-1)


def goal_reward(achieved: np.ndarray, desired: np.ndarray, scale: float, threshold: float,
                reward_type: str) -> np.ndarray:
    """Sparse: 0 when every point is within `threshold` cm, else -1. Dense: minus the summed
    distance over DENSE_SCALE cm. float32, shape (...)."""
    if reward_type == "sparse":
        reached = goal_reached(achieved, desired, scale, threshold)
        return np.where(reached, 0.0, -1.0).astype(np.float32)
    if reward_type == "dense":
        return (-goal_distances(achieved, desired, scale).sum(axis=-1) / DENSE_SCALE).astype(np.float32)
    raise ValueError(f"reward_type must be one of {', '.join(map(repr, REWARD_TYPES))}, "
                     f"got {reward_type!r}")
