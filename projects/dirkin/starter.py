"""DIRKIN starter: fill in the three functions (see README.md)."""
import numpy as np


def counts_to_joints(counts):
    """Motor counts from hard home (F, E, D, C, B) to joint angles q (rad)."""
    raise NotImplementedError


def joints_to_w(q):
    """Joint angles (rad) to the tool-configuration vector w (cm)."""
    raise NotImplementedError


def report_pose(line, counts):
    """Move by `counts` (dict channel -> counts) from hard home; return the predicted w."""
    raise NotImplementedError
