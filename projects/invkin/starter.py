"""INVKIN starter: fill in the two functions (see README.md)."""
import numpy as np


def w_to_joints(w):
    """Tool configuration w to joint angles q (rad), or None if unreachable."""
    raise NotImplementedError


def go_to(line, w):
    """Drive the tool from hard home to w; False (without moving) if unreachable."""
    raise NotImplementedError
