"""The servo's stiffness (chapter 6.5): a tool-tip force deflects the arm by J K^-1 J^T F.

The prediction here is the closed form from the robot file (stiffness per
count, the coupling) and the DH Jacobian; the measurement is PyBullet's tool
tip after the servo settles under the force.
"""
from __future__ import annotations

import numpy as np
import pytest

from rhino_gym.controller import CHANNELS
from rhino_gym.kinematics import position_jacobian
from rhino_gym.serial import SimDevice
from rhino_gym.serial.envcommands import CommandProfile, run_env_command

SETTLE = 0.5  # s for the servo to settle under a new force


def predicted(q: np.ndarray, force: np.ndarray, robot) -> tuple[np.ndarray, np.ndarray]:
    """(tip deflection in cm, motor deflection in counts) of force (N) at q."""
    stiffness = np.array([m.stiffness for m in robot.motors])  # N m per count
    lever = position_jacobian(q, robot) / 100.0  # m per rad
    motor_torque = np.linalg.solve(robot.coupling.T, lever.T @ force)  # tau_phi = C^-T J^T F
    counts = motor_torque / stiffness
    rad_per_count = np.array([m.rad_per_count for m in robot.motors])
    dq = robot.coupling_inverse @ (counts * rad_per_count)
    return position_jacobian(q, robot) @ dq, counts


def settled_tip(rig) -> np.ndarray:
    rig.run(SETTLE)
    return rig.world.tool_pose()[:3, 3].copy()


def pose(rig, q) -> None:
    rig.reset()
    rig.world.set_arm(q)
    rig.servo.sync()


@pytest.mark.parametrize("seed", range(8))
def test_tool_tip_deflection_follows_the_compliance_law(rig, seed):
    rng = np.random.default_rng(seed)
    robot = rig.robot
    q = robot.q_home + rng.uniform(-0.5, 0.5, 5)
    pose(rig, q)
    before = settled_tip(rig)
    counts_before = np.array(rig.home_offsets())
    force = rng.normal(size=3)
    force *= 10.0 / np.linalg.norm(force)
    rig.set_tool_force(force)
    after = settled_tip(rig)
    tip, counts = predicted(rig.world.arm_q(), force, robot)
    measured = after - before
    assert np.linalg.norm(measured - tip) <= 0.1 * np.linalg.norm(tip) + 0.02, (measured, tip)
    moved = (np.array(rig.home_offsets()) - counts_before)
    for k, motor in enumerate(robot.motors):
        channel = CHANNELS.index(motor.channel)
        assert abs(moved[channel] - counts[k]) <= 1.0, (motor.channel, moved[channel], counts[k])
        # the error counter holds the deflection, as a P servo's does
        assert abs(rig.controller.error(motor.channel) + moved[channel]) <= 1


def test_the_arm_comes_back_when_the_force_goes(rig):
    rig.run(0.3)
    start = list(rig.home_offsets())
    rig.set_tool_force((0.0, 8.0, -8.0))
    rig.run(SETTLE)
    assert rig.home_offsets() != start
    rig.set_tool_force((0.0, 0.0, 0.0))
    rig.run(1.0)
    assert max(abs(a - b) for a, b in zip(rig.home_offsets(), start)) <= 1
    assert all(abs(e) <= 1 for e in rig.controller.errors())


def test_deflection_stops_at_the_torque_limit_and_a_motor_off_does_not_run_away(rig):
    rig.run(0.3)
    rig.set_tool_force((0.0, 0.0, -150.0))  # far more than the shoulder can hold
    rig.run(0.5)
    for motor in rig.robot.motors:
        bend = rig.servo.deflection[CHANNELS.index(motor.channel)]
        assert abs(bend) <= motor.saturation_counts + 1e-9
    rig.run(8.0)  # stalls, then thermal faults switch motors off
    assert any(rig.controller.thermal())
    counts = list(rig.home_offsets())
    rig.run(2.0)  # a motor that is off yields nothing more: nothing creeps on
    assert max(abs(a - b) for a, b in zip(rig.home_offsets(), counts)) <= 2


def test_a_reset_removes_the_force_and_bad_forces_are_refused(rig):
    rig.set_tool_force((1.0, 2.0, 3.0))
    assert rig.tool_force == (1.0, 2.0, 3.0)
    rig.reset()
    assert rig.tool_force == (0.0, 0.0, 0.0)
    for bad in ((1.0, 2.0), (float("nan"), 0, 0), (1e6, 0, 0), ("x", 0, 0)):
        with pytest.raises(ValueError):
            rig.set_tool_force(bad)
    assert rig.tool_force == (0.0, 0.0, 0.0)


def test_force_command_over_the_line_and_refused_while_grading():
    device = SimDevice.for_env("RhinoGym/Manual-v0", seed=0, mode="fast")
    try:
        assert run_env_command(device, "~FORCE") == b"~FORCE 0 0 0\r\n"
        assert run_env_command(device, "~FORCE 0 0 -9.5") == b"~OK force=0,0,-9.5\r\n"
        assert device.rig.tool_force == (0.0, 0.0, -9.5)
        assert run_env_command(device, "~FORCE") == b"~FORCE 0 0 -9.5\r\n"
        for bad in ("~FORCE 1 2", "~FORCE nan 0 0", "~FORCE 1e6 0 0", "~FORCE a b c", "~FORCE 1 2 3 4"):
            assert run_env_command(device, bad).startswith(b"~ERR FORCE"), bad
        assert device.rig.tool_force == (0.0, 0.0, -9.5)  # a bad command changes nothing
        assert run_env_command(device, "~FORCE 0 0 0") == b"~OK force=0,0,0\r\n"
        device.profile = CommandProfile(frozenset({"HELP", "TIME", "WAIT", "STATUS"}))
        assert run_env_command(device, "~FORCE 0 0 5") == b"~ERR not allowed while grading: ~FORCE\r\n"
        assert device.rig.tool_force == (0.0, 0.0, 0.0)
    finally:
        device.close()
