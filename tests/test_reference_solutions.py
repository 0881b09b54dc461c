"""The GRASP and HOME reference solutions succeed on 50 seeds out of 50, using only strings."""
from __future__ import annotations

import pytest

from rhino_gym.envs.line import EnvLine
from rhino_gym.projects.grasp.reference.solution import grasp
from rhino_gym.projects.home.reference.solution import home

from conftest import seed_sweep


class CheckedLine(EnvLine):
    """An EnvLine that insists every command the solution sends is accepted."""

    def send(self, commands: str) -> bytes:
        if not isinstance(commands, str):
            raise TypeError("reference solutions send strings only")
        reply = super().send(commands)
        assert self.info["protocol_errors"] == [], self.info["protocol_errors"]
        return reply


@pytest.mark.parametrize("env_id,solve", [("RhinoGym/Grasp-v0", grasp),
                                          ("RhinoGym/Home-v0", home)])
@pytest.mark.parametrize("seeds", seed_sweep())
def test_reference_solution_succeeds_on_50_seeds(make_env, env_id, solve, seeds):
    env = make_env(env_id)
    failures = []
    for seed in seeds:
        env.reset(seed=seed)
        line = CheckedLine(env)
        solve(line)
        if not line.info["is_success"]:
            failures.append((seed, line.info["status"]))
        assert not any(kind == "overflow" for _, kind, _, _ in line.info["events"])
    assert failures == []


def test_doing_nothing_fails_both_tasks(make_env):
    for env_id in ("RhinoGym/Grasp-v0", "RhinoGym/Home-v0"):
        env = make_env(env_id)
        env.reset(seed=0)
        line = EnvLine(env)
        line.wait(2.0)
        assert not line.info["is_success"]


def test_grasp_without_clearing_the_stall_is_not_a_success(make_env):
    env = make_env("RhinoGym/Grasp-v0")
    env.reset(seed=0)
    line = EnvLine(env)
    line.send("A60")
    line.wait(1.5)
    assert line.info["faults"]["stalled"] == "A" and not line.info["is_success"]
