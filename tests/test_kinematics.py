"""Kinematics: the book's soft home, inverse against forward, roboticstoolbox, refusals."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rhino_gym.kinematics import (
    Status, Unreachable, counts_to_joint, counts_to_motor, envelope_section, inverse_kinematics,
    inverse_kinematics_batch, joint_to_counts, joint_to_motor, link_frames, motor_to_counts,
    motor_to_joint, plot_envelope, reachable, tool_configuration, tool_pose,
)

SOFT_HOME_Q = [0, -math.pi / 2, math.pi / 2, 0, -math.pi / 2]


def test_books_soft_home(robot):
    w = tool_configuration(np.array(SOFT_HOME_Q), robot)
    assert w == pytest.approx([23.81, 0, 32.07, 0, 0, -0.6065], abs=5e-5)


def test_counts_motor_joint_round_trip_and_rounding(robot):
    counts = np.array([[12, -40, 7, 0, -95], [0, 0, 0, 0, 0]])
    assert np.array_equal(motor_to_counts(counts_to_motor(counts, robot), robot), counts)
    assert np.array_equal(joint_to_counts(counts_to_joint(counts, robot), robot), counts)
    q = counts_to_joint(np.array([0, 10, 0, 0, 0]), robot)  # E10 from home
    assert np.degrees(q - robot.q_home)[1:4] == pytest.approx([1.135, -1.135, 0.0])
    near = counts_to_motor(np.array([0.6, -0.6, 0.4, -0.4, 2.51]), robot)
    assert motor_to_counts(near, robot).tolist() == [1, -1, 0, 0, 3]  # symmetric about zero
    phi = joint_to_motor(q, robot)
    assert motor_to_joint(phi, robot) == pytest.approx(q)


def configurations(robot, n, seed, elbow_up):
    """Configurations within the motor limits, tool tip in front of the base, off singularities."""
    rng = np.random.default_rng(seed)
    low = np.array([max(m.limits[0], -np.pi) for m in robot.motors])
    high = np.array([min(m.limits[1], np.pi) for m in robot.motors])
    out = np.empty((0, 5))
    while len(out) < n:
        q = rng.uniform(low, high, (4 * n, 5)) @ robot.coupling_inverse.T
        q = np.angle(np.exp(1j * q))  # the same poses, each angle in (-pi, pi]
        keep = (np.sign(q[:, 2]) == (1 if elbow_up else -1)) & (np.abs(np.sin(q[:, 2])) > 1e-3)
        w = tool_configuration(q, robot)
        # the base angle faces the tool tip, as the book's q1 = atan2(w2, w1) assumes
        keep &= np.abs(np.angle(np.exp(1j * (np.arctan2(w[:, 1], w[:, 0]) - q[:, 0])))) < 1e-6
        keep &= np.hypot(w[:, 0], w[:, 1]) > 1e-3
        phi = joint_to_motor(q, robot)  # after wrapping, still inside the motor limits
        keep &= np.all((phi >= low) & (phi <= high), axis=1)
        out = np.vstack([out, q[keep]])
    return out[:n]


@pytest.mark.parametrize("elbow", ["up", "down"])
def test_inverse_against_forward_at_10000_configurations(robot, elbow):
    q = configurations(robot, 10_000, seed=3 if elbow == "up" else 4, elbow_up=elbow == "up")
    w = tool_configuration(q, robot)
    solved, status = inverse_kinematics_batch(w, robot, elbow)
    assert np.all(status == Status.OK)
    back = tool_configuration(solved, robot)
    assert np.abs(back[:, :3] - w[:, :3]).max() < 1e-9
    assert np.abs(back[:, 3:] - w[:, 3:]).max() < 1e-12
    wrapped = np.angle(np.exp(1j * (solved - q)))
    assert np.abs(wrapped).max() < 1e-7  # the same configuration, not just the same pose


def test_forward_kinematics_agrees_with_roboticstoolbox_at_1000_configurations(robot):
    from rhino_gym.kinematics import to_roboticstoolbox

    rtb_robot = to_roboticstoolbox(robot)
    q = configurations(robot, 1000, seed=5, elbow_up=True)
    ours = tool_pose(q, robot)
    theirs = np.array([rtb_robot.fkine(row).A for row in q])
    assert np.abs(ours - theirs).max() < 1e-9


def test_forward_kinematics_matches_the_sims_link_poses(robot, workcell):
    from rhino_gym.sim import World

    world = World(robot, workcell)
    try:
        for q in configurations(robot, 25, seed=6, elbow_up=True):
            world.set_arm(q)
            frames = link_frames(q, robot)
            assert np.allclose(world.tool_pose(), frames[-1], atol=1e-4)
            assert np.allclose(world.link_pose("link3")[:3, 3], frames[1][:3, 3], atol=1e-4)
    finally:
        world.close()


@pytest.mark.parametrize("w,status", [
    ([80.0, 0, 30, 0, 0, -0.6], Status.OUT_OF_REACH),  # past the reach
    ([0, 0, 10, 0, 0, -0.6], Status.SINGULAR),  # tool tip on the base axis
    ([25.0, 0, 15, 0, 0.5, -0.6], Status.ORIENTATION),  # approach out of the arm's plane
    ([20.0, 0, 20, 0, 0, 0.6], Status.JOINT_LIMIT),  # pointing up: pitch past its stops
    ([25.0, 0, 15, 0, 0, 0.0], Status.BAD_ROLL),
])
def test_refusals_say_why(robot, w, status):
    with pytest.raises(Unreachable) as caught:
        inverse_kinematics(np.array(w), robot)
    assert caught.value.status == status
    assert not reachable(np.array(w), robot)
    if status == Status.JOINT_LIMIT:
        motor, side = caught.value.limit.split(".")
        assert side in ("lower", "upper") and f"motor {motor}" in str(caught.value)


def test_refusal_near_the_stretched_singularity(robot):
    # the arm fully stretched: q3 = 0 exactly, the elbow branches meet
    q = np.array([0.3, -0.4, 0.0, 0.2, 0.1])
    w = tool_configuration(q, robot)
    with pytest.raises(Unreachable) as caught:
        inverse_kinematics(w, robot)
    assert caught.value.status == Status.SINGULAR
    nudged = tool_configuration(np.array([0.3, -0.4, 0.01, 0.2, 0.1]), robot)
    assert np.allclose(tool_configuration(inverse_kinematics(nudged, robot), robot), nudged)


def test_bad_shapes_are_refused_clearly(robot):
    with pytest.raises(ValueError, match="6-vector"):
        inverse_kinematics(np.zeros(5), robot)
    with pytest.raises(ValueError, match="elbow"):
        inverse_kinematics_batch(np.zeros((2, 6)), robot, elbow="sideways")


def test_envelope_section_and_its_picture(robot, tmp_path):
    points = envelope_section(robot, samples=20_000)
    reach = np.hypot(points[:, 0], points[:, 1] - robot.dh[0].d)
    assert reach.max() <= 22.86 + 22.86 + 0.95 + 16.83 + 1e-9
    assert points[:, 0].max() > 55  # out in front, near the 62 cm horizontal reach
    path = plot_envelope(robot, tmp_path / "envelope.png", samples=20_000)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_servo_encoders_agree_with_the_batch_kinematics(robot):
    """The servo's generated encoder arithmetic counts as kinematics.joint_to_counts does."""
    from rhino_gym.controller import CHANNELS
    from rhino_gym.sim.servo_kernels import sense_kernel

    sense = sense_kernel(robot)
    rng = np.random.default_rng(9)
    per_count = np.array([m.rad_per_count for m in robot.motors])
    counts = rng.uniform(-400, 400, (2000, 5))
    phi = robot.phi_home + counts * per_count
    q = phi @ robot.coupling_inverse.T
    batch = joint_to_counts(q, robot)
    channels = [CHANNELS.index(m.channel) for m in robot.motors]
    # the kernel reads p.getJointStates' tuples (position first) and sets the switch flags
    scalar = np.array([[sense([(x,) for x in [*row, 0.0, 0.0]], [0] * 8, [False] * 8)[0][c]
                        for c in channels] for row in q])
    assert np.array_equal(batch, scalar)
