"""Home's, Stiff's and Torque's rewards pay progress: a step toward success earns more than standing still."""
from __future__ import annotations

import numpy as np

from rhino_gym.dynamics.planar import gravity
from rhino_gym.experts import expert_for


def twins(make_env, env_id: str, seed: int, **kwargs):
    """Two copies of an env reset from the same seed."""
    envs = [make_env(env_id, **kwargs) for _ in range(2)]
    for env in envs:
        env.reset(seed=seed)
    return envs


def test_home_pays_a_step_toward_home_and_nothing_for_standing_still(make_env):
    toward, still = twins(make_env, "RhinoGym/HomeCounts-v0", seed=2)
    unwrapped = toward.unwrapped  # each arm motor a full step toward home, from the judge's truth
    from rhino_gym.envs.base import COUNTS_CHANNELS

    action = np.zeros(len(COUNTS_CHANNELS), np.float32)
    for motor, offset in zip(unwrapped.robot.motors, unwrapped.judge.home_offsets()):
        action[COUNTS_CHANNELS.index(motor.channel)] = -np.sign(offset)
    assert np.abs(action).max() > 0.5  # a real move
    moved = toward.step(action)[1]
    stood = still.step(np.zeros(6, np.float32))[1]
    assert stood == 0.0
    assert moved > stood
    away = still.step(-action)[1]  # and a step away costs
    assert away < 0.0


def test_stiff_pays_a_step_back_toward_rest_more_than_standing_still(make_env):
    toward, still = twins(make_env, "RhinoGym/StiffTool-v0", seed=3)
    zero = np.zeros(6, np.float32)
    for env in (toward, still):  # the push comes on at 0.5 s (after the second 0.4 s step,
        for _ in range(3):      # the judge applies it), and deflects the tip in the third
            env.step(zero)
    offset = np.linalg.norm(toward.unwrapped.judge.offset())
    assert offset > 0.2  # cm: deflected, so a step back is possible
    moved = toward.step(expert_for("RhinoGym/StiffTool-v0")(None, toward))[1]
    stood = still.step(zero)[1]
    assert moved > stood
    assert moved > 0.0


def test_torque_pays_a_step_toward_the_setpoint_more_than_holding_still(make_env):
    toward, hold = twins(make_env, "RhinoGym/Torque-v0", seed=4, task="regulate", normalize=True)
    arm = hold.unwrapped.arm
    q, _ = arm.state()
    holding = (gravity(arm.robot, q) / arm.max_torque).astype(np.float32)
    moved = toward.step(expert_for("RhinoGym/TorqueNorm-v0")(None, toward))[1]
    stood = hold.step(holding)[1]
    assert moved > stood
    assert moved > 0.0  # progress outweighs the squared error's cost
