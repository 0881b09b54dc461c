"""Tool actions toward a pose: the tip to a point, the tool pointing down, the fingers' closing line at a yaw.

What the pick-and-place experts share. The tool action's rates are the rate
controller's (rhino_gym.kinematics.rate): the tip's velocity, the pitch rate
(d/dt of q2 + q3 + q4, which is 0 with the tool pointing straight down, as
rhino_gym.kinematics' closed form has it) and the spin about the approach
vector (pointing down, a spin turns the closing line's yaw the other way).
Each is a proportional step: `STEP_FRACTION` of the remaining error a
control period, saturating at the action's bounds.
"""
from __future__ import annotations

import math

import gymnasium
import numpy as np

from rhino_gym.controller import CHANNELS
from rhino_gym.envs.tool_action import APPROACH_RATE, TOOL_AXES, TOOL_SPEED
from rhino_gym.kinematics import counts_to_joint

STEP_FRACTION = 0.6  # of the remaining error made up in one control period


def joint_angles(env: gymnasium.Env) -> np.ndarray:
    """The arm's joint angles from its encoders (what the tool action itself uses)."""
    unwrapped = env.unwrapped
    counts = unwrapped.rig.home_offsets()
    robot = unwrapped.robot
    return counts_to_joint(np.array([counts[CHANNELS.index(m.channel)] for m in robot.motors]), robot)


def tool_pitch(env: gymnasium.Env) -> float:
    """rad: the tool's pitch q2 + q3 + q4 from the encoders (0: pointing straight down)."""
    q = joint_angles(env)
    return float(q[1] + q[2] + q[3])


def closing_yaw(env: gymnasium.Env) -> float:
    """rad: the direction the fingers close along (the tool's y axis) in the table's plane."""
    axis = env.unwrapped.rig.world.tool_pose()[:3, 1]
    return math.atan2(axis[1], axis[0])


def wrap(angle: float, period: float) -> float:
    """The angle within (-period/2, period/2]."""
    return (angle + period / 2) % period - period / 2


def pitch_for(point: np.ndarray, approach: np.ndarray) -> float:
    """rad: q2 + q3 + q4 that points the tool along `approach` (in the arm's vertical plane
    through `point`), as rhino_gym.kinematics' closed form has it; 0 is straight down."""
    q1 = math.atan2(point[1], point[0])
    return math.atan2(-(math.cos(q1) * approach[0] + math.sin(q1) * approach[1]), -approach[2])


def tool_down_action(env: gymnasium.Env, target: np.ndarray, yaw: float | None,
                     gripper: float = 0.0, symmetry: float = math.pi,
                     pitch: float = 0.0) -> np.ndarray:
    """The tool action (the env's own tool_axes) moving the tip toward `target` (cm), the
    tool toward `pitch` (0: pointing down; pitch_for gives others) and, given `yaw`, the
    closing line toward it (modulo `symmetry`); `gripper` in [-1, 1] as the action's own
    gripper axis."""
    unwrapped = env.unwrapped
    gain = STEP_FRACTION / unwrapped.control_period
    tip = unwrapped.rig.world.tool_pose()[:3, 3]
    full = np.zeros(len(TOOL_AXES))
    full[:3] = gain * (np.asarray(target, float) - tip) / TOOL_SPEED
    full[3] = gain * (pitch - tool_pitch(env)) / APPROACH_RATE
    if yaw is not None:
        full[4] = -gain * wrap(yaw - closing_yaw(env), symmetry) / APPROACH_RATE
    full[5] = gripper
    full = np.clip(full, -1.0, 1.0)
    return full[[TOOL_AXES.index(a) for a in unwrapped._tool.axes]].astype(np.float32)
