"""Chapter 7: the torque env, the TORQUE project's checker, its references and wrong ones."""
from __future__ import annotations

import json
import warnings
from pathlib import Path

import gymnasium
import numpy as np
import pytest

from rhino_gym.grading.grader import grade
from rhino_gym.grading.report import load_submission
from rhino_gym.projects.torque import checker

from conftest import seed_sweep

REPO = Path(__file__).resolve().parents[1]
REFERENCE = REPO / "projects" / "torque" / "reference" / "solution.py"
SUBMISSIONS = Path(__file__).parent / "submissions"


def variant(tmp_path: Path, tail: str) -> Path:
    path = tmp_path / tail.replace(".tail", "")
    path.write_text(REFERENCE.read_text() + (SUBMISSIONS / tail).read_text())
    return path


@pytest.mark.parametrize("task", ["regulate", "track", None])
def test_torque_env_passes_gymnasium_and_sb3_checkers_with_render(task):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gymnasium.make("RhinoGym/Torque-v0", task=task, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=False)
        sb3_check_env(env.unwrapped, warn=True)
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.std() > 3
    env.close()
    raw = gymnasium.make("RhinoGym/Torque-v0", normalize_actions=False)
    assert raw.action_space.high.tolist() == [40.0, 15.0]  # N m, the data file's limits
    raw.close()


def policy(solution, env, obs):
    q, qd, q_d, qd_d, qdd_d, t = obs[0:2], obs[2:4], obs[4:6], obs[6:8], obs[8:10], obs[10]
    if env.unwrapped.task == "track":
        return np.asarray(solution.computed_torque(t, q, qd, q_d, qd_d, qdd_d), np.float32)
    return np.asarray(solution.pd_gravity(t, q, qd, q_d), np.float32)


@pytest.mark.parametrize("seeds", seed_sweep())
def test_pd_gravity_regulates_and_computed_torque_tracks_on_50_seeds(seeds):
    solution = load_submission(REFERENCE)
    env = gymnasium.make("RhinoGym/Torque-v0", normalize_actions=False)  # torques in N m
    failures = []
    for seed in seeds:
        obs, info = env.reset(seed=seed)
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(policy(solution, env, obs))
            done = terminated or truncated
        if not info["is_success"]:
            failures.append((seed, info["task"], info["worst_tracking_error"]))
    env.close()
    assert failures == []


def test_the_same_seed_and_torques_give_the_same_trajectory():
    runs = []
    for _ in range(2):
        env = gymnasium.make("RhinoGym/Torque-v0")
        obs, _ = env.reset(seed=3)
        trace = [obs]
        for k in range(50):
            obs, *_ = env.step(np.array([np.sin(k / 5) * 10, 2.0], np.float32))
            trace.append(obs)
        runs.append(np.array(trace))
        env.close()
    assert np.array_equal(runs[0], runs[1])


def test_a_non_finite_torque_is_refused_clearly():
    env = gymnasium.make("RhinoGym/Torque-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0.0], np.float32))
    env.close()


@pytest.mark.slow
def test_the_reference_scores_full_marks_in_process_and_through_the_sandbox(tmp_path):
    assert checker.check(load_submission(REFERENCE), seed=4).score == 10
    out = tmp_path / "results.json"
    report = grade("torque", REFERENCE, out, seed=8)
    assert report.score == 10, report.summary()
    assert json.loads(out.read_text())["max_score"] == 10


@pytest.mark.slow
def test_a_pid_without_integral_action_loses_points_and_is_told_why(tmp_path):
    report = checker.check(load_submission(variant(tmp_path, "torque_no_integral.tail.py")), seed=4)
    tests = {t.name: t for t in report.tests}
    assert tests[checker.PID].score < tests[checker.PID].max_score
    assert "steady-state error" in tests[checker.PID].output
    assert "without integral action" in tests[checker.PID].output
    assert tests[checker.PD_GRAVITY].score == 3  # the others are untouched


@pytest.mark.slow
def test_a_controller_past_the_torque_limit_is_scored_with_the_limit_named(tmp_path):
    report = checker.check(load_submission(variant(tmp_path, "torque_over_limit.tail.py")), seed=4)
    limits = {t.name: t for t in report.tests}[checker.LIMITS]
    assert limits.score == 0 and "40 and 15 N m" in limits.output and "clip" in limits.output


def test_the_starter_scores_zero():
    report = checker.check(load_submission(REPO / "projects" / "torque" / "starter.py"), seed=1)
    assert report.score == 0
    assert "NotImplementedError" in report.tests[0].output
