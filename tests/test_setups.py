"""The registered learning setups: `gymnasium.make(id)` is the baseline's row, and checkers accept it."""
from __future__ import annotations

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import rhino_gym  # noqa: F401
from rhino_gym.experts import expert_for
from rhino_gym.registration import ENVS, SETUPS, judge_class, lab_id

GOAL_SETUPS = [i for i, s in SETUPS.items() if s.kwargs.get("obs_mode") == "goal"]
OTHER_SETUPS = [i for i in SETUPS if i not in GOAL_SETUPS]


@pytest.mark.parametrize("env_id", list(SETUPS))
def test_a_setup_is_its_lab_env_with_the_setups_keywords(make_env, env_id):
    setup = SETUPS[env_id]
    env = make_env(env_id)
    assert env.spec.max_episode_steps == setup.max_steps
    unwrapped = env.unwrapped
    module, name = ENVS[setup.lab_id][0].split(":")
    assert isinstance(unwrapped, getattr(__import__(module, fromlist=[name]), name))
    for key in ("obs_mode", "action_mode", "control_period", "normalize"):
        if key in setup.kwargs:
            assert getattr(unwrapped, key) == setup.kwargs[key], key
    if "tool_axes" in setup.kwargs:
        assert unwrapped._tool.axes == tuple(setup.kwargs["tool_axes"])
    if "reward_type" in setup.kwargs:
        assert unwrapped.view.reward_type == setup.kwargs["reward_type"]
    if "distance_threshold" in setup.kwargs:
        assert unwrapped.judge.goal_threshold == setup.kwargs["distance_threshold"]


def test_the_lab_ids_stay_as_they_were(make_env):
    env = make_env("RhinoGym/Reach-v0")
    assert env.spec.max_episode_steps == 400
    assert (env.unwrapped.obs_mode, env.unwrapped.action_mode) == ("controller", "text")
    assert env.unwrapped.control_period == 0.05 and env.unwrapped.judge.goal_threshold == 0.5


def test_a_setup_knows_its_lab_env_and_judge():
    assert lab_id("RhinoGym/ReachGoal-v0") == "RhinoGym/Reach-v0"
    assert lab_id("rhino_gym:RhinoGym/Home-v0") == "RhinoGym/Home-v0"
    assert judge_class("RhinoGym/PickGoal-v0") is judge_class("RhinoGym/Pick-v0")
    with pytest.raises(ValueError, match="unknown env"):
        lab_id("RhinoGym/Nothing-v0")


@pytest.mark.parametrize("env_id", list(SETUPS))
def test_gymnasiums_checker_passes_every_setup_as_gymnasium_make_returns_it(make_env, env_id):
    """On the made env (GraspChoice's CommandChoice included), every warning a failure but
    the checker's note that the env is wrapped."""
    env = make_env(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*is different from the unwrapped version")
        check_env(env, skip_render_check=True)


@pytest.mark.parametrize("env_id", OTHER_SETUPS)
def test_sb3s_checker_passes_a_setup_as_gymnasium_make_returns_it(make_env, env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(make_env(env_id))


def judged_by_the_desired_goal_the_action_was_for(env, monkeypatch) -> None:
    """SB3's checker compares a step's reward with compute_reward(achieved, desired) of the
    observation after the step, which holds only for a goal that stays put. Rate's
    reference point and Thread's point past the next opening move on with the step, and
    a step's reward is judged against the desired goal of the observation the action was
    taken from, as HER's buffer pairs them (next achieved goal, this desired goal). Its
    check is replaced by that rule, for every goal setup; the checker's other checks run
    as they are."""
    from stable_baselines3.common import env_checker

    seen: dict = {}
    reset, step = env.reset, env.step

    def recording_reset(*, seed=None, options=None):
        observation, info = reset(seed=seed, options=options)
        seen["desired"] = observation["desired_goal"].copy()
        return observation, info

    def recording_step(action):
        seen["before"] = seen["desired"]
        result = step(action)
        seen["desired"] = result[0]["desired_goal"].copy()
        return result

    def check(observation, env, reward, info):
        assert reward == env.compute_reward(observation["achieved_goal"], seen["before"], info)
        seen["checked"] = seen.get("checked", 0) + 1

    # The checker also asserts reward == compute_reward(achieved, desired) inline, after the
    # step's other checks; asked with the desired goal the step returned, the same rule
    # answers for the one the action was taken from (a random action that holds Rate's tip
    # within 0.5 cm of its start earns 0 against it and -1 against the point moved on).
    compute = env.compute_reward

    def compute_for_the_action(achieved_goal, desired_goal, info):
        if "before" in seen and np.array_equal(desired_goal, seen["desired"]):
            desired_goal = seen["before"]
        return compute(achieved_goal, desired_goal, info)

    env.reset, env.step = recording_reset, recording_step
    monkeypatch.setattr(env_checker, "_check_goal_env_compute_reward", check)
    monkeypatch.setattr(env, "compute_reward", compute_for_the_action)
    return seen


@pytest.mark.parametrize("env_id", GOAL_SETUPS)
def test_sb3s_checker_passes_a_goal_setup_unwrapped(make_env, env_id, monkeypatch):
    """SB3's checker calls `env.compute_reward` on the env it is given, and Gymnasium 1.x's
    wrappers (TimeLimit, OrderEnforcing) do not forward attributes: on gymnasium.make's env
    it stops with that AttributeError, as it does on PandaReach-v3 (docs/envs.md). HER
    itself reaches compute_reward through the VecEnv, so training is not affected."""
    env = make_env(env_id)
    with pytest.raises(AttributeError, match="compute_reward"):
        sb3_check_env(env)
    seen = judged_by_the_desired_goal_the_action_was_for(env.unwrapped, monkeypatch)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # SB3 prints that it detected a goal env
        sb3_check_env(env.unwrapped)
    assert seen["checked"] >= 1


def test_rates_goal_moves_on_so_sb3s_own_reward_check_would_not_hold(make_env):
    """Why the check above is replaced: the tip held on the reference point earns 0 for
    that step, while the point has moved on 1 cm (5 cm/s x 0.2 s) past the threshold."""
    env = make_env("RhinoGym/RateGoal-v0").unwrapped
    observation, _ = env.reset(seed=0)
    before = observation["desired_goal"].copy()
    observation, reward, _, _, info = env.step(np.zeros(env.action_space.shape, np.float32))
    assert not np.allclose(before, observation["desired_goal"])
    assert reward == env.compute_reward(observation["achieved_goal"], before, info) == 0.0
    assert env.compute_reward(observation["achieved_goal"], observation["desired_goal"], info) == -1.0


@pytest.mark.parametrize("env_id", ["RhinoGym/Reach-v0", "RhinoGym/Pick-v0", "RhinoGym/Rate-v0"])
def test_text_actions_under_goal_mode_are_refused_naming_what_to_pass(env_id):
    with pytest.raises(ValueError, match=r"action_mode='tool'.*Goal-v0"):
        gymnasium.make(env_id, obs_mode="goal")


def test_lean_info_keeps_the_outcome_alone_and_changes_nothing_else(make_env):
    full, lean = (make_env("RhinoGym/ReachGoal-v0", lean_info=flag) for flag in (False, True))
    expert = expert_for("RhinoGym/ReachGoal-v0")
    outcomes = []
    for env in (full, lean):
        observation, info = env.reset(seed=8)
        expert.reset()
        trace, done = [], False
        while not done:
            observation, reward, terminated, truncated, info = env.step(expert(observation, env))
            trace.append((observation["achieved_goal"].tolist(), reward, info["is_success"], info["time"]))
            done = terminated or truncated
        outcomes.append((trace, info))
    assert outcomes[0][0] == outcomes[1][0]  # the same trajectory, rewards and success
    assert set(outcomes[1][1]) == {"is_success", "failure", "time"}
    assert {"replies", "events", "status", "goal_w"} <= set(outcomes[0][1])
    assert outcomes[1][1]["is_success"]
