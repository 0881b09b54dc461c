"""Reach-v0: goals inside the envelope; the INVKIN reference reaches them; rewards."""
from __future__ import annotations

import numpy as np
import pytest

from rhino_gym.envs.line import EnvLine
from rhino_gym.kinematics import reachable
from rhino_gym.projects.invkin.reference.solution import go_to


def test_reference_inverse_kinematics_reaches_the_goal_on_10_seeds(make_env):
    env = make_env("RhinoGym/Reach-v0")
    for seed in range(10):
        _, info = env.reset(seed=seed)
        goal = info["goal_w"]
        assert reachable(goal, env.unwrapped.robot) and goal[2] >= 3.0
        line = EnvLine(env)
        assert go_to(line, goal)
        line.wait(0.2)
        assert line.info["is_success"], (seed, env.unwrapped.judge.distance())


def test_dense_and_sparse_rewards(make_env):
    dense = make_env("RhinoGym/Reach-v0", obs_mode="state")
    sparse = make_env("RhinoGym/Reach-v0", obs_mode="state", reward_type="sparse")
    obs, _ = dense.reset(seed=3)
    sparse.reset(seed=3)
    _, r_dense, *_ = dense.step("")
    _, r_sparse, *_ = sparse.step("")
    assert r_dense == pytest.approx(-dense.unwrapped.judge.distance() / 10.0)
    assert r_sparse == -1.0
    assert np.allclose(obs["task"][6:], obs["task"][:3] - obs["task"][3:6], atol=1e-4)
    with pytest.raises(ValueError, match="reward_type"):
        make_env("RhinoGym/Reach-v0", reward_type="shaped")
