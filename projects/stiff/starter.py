"""STIFF starter: fill in the four functions (see README.md)."""
import numpy as np


def joint_stiffness():
    """The 5x5 joint stiffness matrix K_q (N m/rad) of the Rhino's servos."""
    raise NotImplementedError


def tool_compliance(q):
    """The 3x3 compliance of the tool tip (cm per N) at joint angles q (rad)."""
    raise NotImplementedError


def deflection(q, force):
    """The tool tip's deflection (cm, base frame) under `force` (N, base frame) at q."""
    raise NotImplementedError


def motor_deflection(q, force):
    """How many counts each motor F, E, D, C, B yields under `force` at q."""
    raise NotImplementedError
