"""Trajectories (chapter 5 of the book): polynomial joint-space segments and Cartesian paths.

Chapter 5's library grows here (via points, pick-and-place points, straight
lines); chapter 7's torque project tracks its quintic; chapter 6's RATE
follows its lines and circles.
"""
from rhino_gym.trajectory.paths import CirclePath, LinePath, Path, parse_path
from rhino_gym.trajectory.polynomial import Polynomial, cubic, quintic

__all__ = ["Polynomial", "cubic", "quintic", "LinePath", "CirclePath", "Path", "parse_path"]
