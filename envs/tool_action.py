"""`action_mode="tool"`: an action is a tool-tip velocity, made into counts by rate control.

The action is a Box(-1, 1, (6,)): the tip's velocity vx, vy, vz (base
coordinates, 1 = TOOL_SPEED cm/s), the tool's pitch rate and roll rate (1 =
APPROACH_RATE rad/s: the tool's angle in the arm's vertical plane and its spin
about the approach) and the gripper (1 = as far as channel A travels in one
control period, closing). Each step the joint angles come from the encoders
(what the controller knows), resolved-motion rate control
(rhino_gym.kinematics.RateController: damped least squares near
singularities, every motor within its speed) gives each motor's counts for
the control period, fractions carried to the next step, and they are sent as
relative moves, as a program on the serial line would (RhinoEnv bounds them so no
error counter piles up when a motor cannot follow). `tool_axes` keeps a subset
of the six (in this order). A velocity or the gripper left out is held at 0; the
pitch or the roll left out is free: the rate controller solves for the rates
kept and moves the joints least, so ("vx", "vy", "vz") moves the tip alone, the
tool's pitch following the arm (panda-gym's Reach, its gripper blocked; with the
pitch held a tool pointing down cannot reach the envelope's top). This is panda-gym's
`ee` control for the Rhino.
"""
from __future__ import annotations

import numpy as np
from gymnasium import spaces

from collections.abc import Sequence

from rhino_gym.controller import CHANNELS
from rhino_gym.kinematics import RateController, counts_to_joint
from rhino_gym.robots import RobotSpec

TOOL_SPEED = 10.0  # cm/s of the tip at action 1
APPROACH_RATE = 0.5  # rad/s of pitch or roll at action 1
TOOL_AXES = ("vx", "vy", "vz", "pitch", "roll", "gripper")


class ToolAction:
    """Turns tool-velocity actions into controller commands for one env."""

    def __init__(self, robot: RobotSpec, control_period: float, gripper_counts: float,
                 axes: Sequence[str] = TOOL_AXES) -> None:
        if isinstance(axes, str):
            raise ValueError(f"tool_axes is a sequence of axis names, e.g. ({axes!r},), "
                             f"not one string")
        axes = tuple(axes)
        unknown = [a for a in axes if a not in TOOL_AXES]
        if unknown or not axes or len(set(axes)) != len(axes):
            raise ValueError(f"tool_axes must be distinct names from {', '.join(TOOL_AXES)}, "
                             f"got {list(axes)}")
        self.axes = tuple(a for a in TOOL_AXES if a in axes)  # always in TOOL_AXES's order
        self._index = [TOOL_AXES.index(a) for a in self.axes]
        # The task rates the rate controller holds: the tip velocity always (an axis left
        # out is held at 0), the pitch and roll only when kept (left out, they are free).
        rates = [0, 1, 2] + [3 + k for k, a in enumerate(("pitch", "roll")) if a in self.axes]
        self._rows = None if len(rates) == 5 else tuple(rates)
        self.robot = robot
        self.controller = RateController(robot, period=control_period)
        self.gripper_counts = gripper_counts
        self.gripper_channel = robot.gripper.channel if robot.gripper else None
        self._gripper_carry = 0.0
        self.space = spaces.Box(-1.0, 1.0, (len(self.axes),), np.float32)

    def reset(self) -> None:
        self.controller.reset()
        self._gripper_carry = 0.0

    def counts(self, action, counts_from_home: list[int]) -> dict[str, int]:
        """Each channel's counts for one control period, from the arm's encoder counts (A..H)."""
        given = np.asarray(action, dtype=float)
        if given.shape != (len(self.axes),):
            raise ValueError(f"a tool action is {len(self.axes)} numbers ({', '.join(self.axes)}), "
                             f"got shape {given.shape}")
        finite = np.isfinite(given)
        if not finite.all():
            bad = int(np.flatnonzero(~finite)[0])
            raise ValueError(f"tool action {self.axes[bad]} is {given[bad]}: each of "
                             f"{', '.join(self.axes)} must be a finite number in [-1, 1]")
        values = np.zeros(len(TOOL_AXES))  # an axis left out is held: 0
        values[self._index] = np.clip(given, -1.0, 1.0)
        channels = [m.channel for m in self.robot.motors]
        q = counts_to_joint(np.array([counts_from_home[CHANNELS.index(c)] for c in channels]),
                            self.robot)
        counts = self.controller.step(q, values[:3] * TOOL_SPEED, values[3:5] * APPROACH_RATE,
                                      self._rows)
        moves = {c: int(n) for c, n in zip(channels, counts)}
        if self.gripper_channel is not None:
            exact = values[5] * self.gripper_counts + self._gripper_carry
            grip = int(np.round(exact))
            self._gripper_carry = exact - grip
            moves[self.gripper_channel] = grip
        return moves
