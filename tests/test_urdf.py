"""The URDF's geometry agrees with the DH table, and the shipped file is the builder's output."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as p

from rhino_gym.kinematics import joint_to_motor, tool_pose
from rhino_gym.sim import World, urdf_path
from rhino_gym.sim.urdf_builder import build_urdf

REPO = Path(__file__).resolve().parents[1]


def random_configurations(robot, n, seed):
    """n joint configurations whose motor angles lie within the limits."""
    rng = np.random.default_rng(seed)
    low = np.array([max(m.limits[0], -np.pi) for m in robot.motors])
    high = np.array([min(m.limits[1], np.pi) for m in robot.motors])
    phi = rng.uniform(low, high, (n, 5))
    return phi @ robot.coupling_inverse.T


def test_shipped_urdf_is_the_builders_output(robot):
    assert (REPO / "urdf" / "rhino_xr3.urdf").read_text() == build_urdf(robot)


def test_pybullet_tool_tip_matches_dh_at_200_configurations(robot, workcell):
    world = World(robot, workcell)
    try:
        worst_position, worst_approach = 0.0, 0.0
        for q in random_configurations(robot, 200, seed=1):
            assert np.all(joint_to_motor(q, robot) >= [m.limits[0] for m in robot.motors])
            world.set_arm(q)
            sim = world.tool_pose()
            dh = tool_pose(q, robot)
            worst_position = max(worst_position, np.abs(sim[:3, 3] - dh[:3, 3]).max())
            worst_approach = max(worst_approach, np.abs(sim[:3, 2] - dh[:3, 2]).max())
        assert worst_position < 1e-4  # cm
        assert worst_approach < 1e-6
    finally:
        world.close()


def test_link_frames_match_dh_frames(robot, workcell):
    from rhino_gym.kinematics import link_frames

    world = World(robot, workcell)
    try:
        for q in random_configurations(robot, 20, seed=2):
            world.set_arm(q)
            frames = link_frames(q, robot)
            # URDF link i+1 carries DH frame i rotated by q_{i+1}; its origin is frame i's.
            for i, link in enumerate(["link2", "link3", "link4", "link5"]):
                assert np.allclose(world.link_pose(link)[:3, 3], frames[i][:3, 3], atol=1e-4)
    finally:
        world.close()


def test_urdf_loads_from_package_data_with_every_joint():
    client = p.connect(p.DIRECT)
    try:
        arm = p.loadURDF(urdf_path(), physicsClientId=client)
        names = {p.getJointInfo(arm, j, physicsClientId=client)[1].decode()
                 for j in range(p.getNumJoints(arm, physicsClientId=client))}
        assert {"q1", "q2", "q3", "q4", "q5", "finger_left_slide", "finger_right_slide"} <= names
    finally:
        p.disconnect(client)
