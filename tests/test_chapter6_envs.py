"""Chapter 6's envs and the tool-velocity action: Rate-v0 followed by rate control, Stiff-v0
compensated from the encoders, tool actions that move the tip as asked and never a motor past
its speed."""
from __future__ import annotations

import numpy as np
import pytest

from rhino_gym.controller import CHANNELS
from rhino_gym.envs.tool_action import APPROACH_RATE, TOOL_SPEED
from rhino_gym.kinematics import counts_to_motor, tool_pose


def tip(env) -> np.ndarray:
    return env.unwrapped.rig.world.tool_pose()[:3, 3].copy()


def test_a_tool_action_moves_the_tip_at_the_asked_velocity_and_holds_the_tool(make_env):
    env = make_env("RhinoGym/Reach-v0", obs_mode="state", action_mode="tool")
    env.reset(seed=2)
    start, axis = tip(env), env.unwrapped.rig.world.tool_pose()[:3, 2].copy()
    velocity = np.array([0.3, -0.4, 0.2])
    for _ in range(20):  # 1 s
        env.step(np.concatenate([velocity, [0, 0, 0]]))
    moved = tip(env) - start
    assert np.linalg.norm(moved - velocity * TOOL_SPEED) <= 0.15  # cm, over 4 cm of travel
    assert np.degrees(np.arccos(np.clip(axis @ env.unwrapped.rig.world.tool_pose()[:3, 2], -1, 1))) < 1.0


def test_a_tool_pitch_rate_turns_the_tool_about_the_tip(make_env):
    env = make_env("RhinoGym/Reach-v0", obs_mode="state", action_mode="tool")
    env.reset(seed=2)
    start = tip(env)
    rig = env.unwrapped.rig
    pitch = lambda: float(rig.world.arm_q()[1:4].sum())  # noqa: E731 - q2 + q3 + q4
    before = pitch()
    for _ in range(10):  # 0.5 s at 0.4 of APPROACH_RATE
        env.step(np.array([0, 0, 0, 0.4, 0, 0]))
    assert pitch() - before == pytest.approx(0.4 * APPROACH_RATE * 0.5, rel=0.1)
    assert np.linalg.norm(tip(env) - start) <= 0.15


@pytest.mark.parametrize("seed", range(3))
def test_full_tool_actions_never_ask_a_motor_past_its_speed(make_env, seed):
    env = make_env("RhinoGym/Reach-v0", obs_mode="state", action_mode="tool")
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    unwrapped = env.unwrapped
    robot = unwrapped.robot
    for _ in range(60):
        action = np.sign(rng.uniform(-1, 1, 6))  # every axis at full rate
        _, _, terminated, truncated, info = env.step(action)
        for command in info["commands"]:
            channel, counts = command[0], int(command[1:])
            if channel == "A":
                continue
            motor = robot.motor(channel)
            allowed = motor.max_speed * unwrapped.control_period / motor.rad_per_count
            assert abs(counts) <= allowed + 1, (command, allowed)
        assert not info["protocol_errors"]
        if terminated or truncated:
            break


def test_tool_actions_that_are_not_finite_are_refused_naming_the_axis(make_env):
    env = make_env("RhinoGym/Reach-v0", obs_mode="state", action_mode="tool")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="roll"):
        env.step(np.array([0, 0, 0, 0, np.nan, 0]))
    with pytest.raises(ValueError, match="6 numbers"):
        env.step(np.zeros(5))


def follow(env, gain: float = 4.0) -> dict:
    """A rate controller on Rate-v0: feed-forward the reference velocity, correct the error."""
    obs, info = env.reset()
    task = env.unwrapped.judge
    while True:
        features = obs["task"]
        velocity = features[3:6] + gain * features[9:12]  # reference velocity + gain x error
        action = np.concatenate([velocity / TOOL_SPEED, [0, 0, 0]])
        obs, reward, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return {**info, "terminated": terminated, "max": task.tracker.max_deviation}


@pytest.mark.parametrize("seed", range(6))
def test_rate_env_is_followed_by_tool_actions(make_env, seed):
    env = make_env("RhinoGym/Rate-v0", obs_mode="state", action_mode="tool")
    env.reset(seed=seed)
    result = follow(env)
    assert result["terminated"] and result["is_success"], result
    assert result["max"] <= 0.5


def test_rate_env_fails_when_the_arm_stays_still(make_env):
    env = make_env("RhinoGym/Rate-v0", obs_mode="state")
    env.reset(seed=0)
    for _ in range(300):
        _, _, terminated, truncated, info = env.step("")
        if terminated or truncated:
            break
    assert terminated and not info["is_success"] and "from where it should be" in info["failure"]


def test_rate_paths_are_comfortable_and_differ_by_seed(make_env):
    env = make_env("RhinoGym/Rate-v0")
    paths = set()
    for seed in range(12):
        _, info = env.reset(seed=seed)
        paths.add(info["path"])
        assert np.linalg.norm(tip(env) - env.unwrapped.judge.path.point(0.0)) <= 0.05
    assert len(paths) == 12 and {p.split()[0] for p in paths} == {"line", "circle"}


@pytest.mark.parametrize("seed", range(4))
def test_stiff_env_is_compensated_from_the_encoders(make_env, seed):
    """Once the servo has settled under the force, move each motor back by what its encoder
    moved: its equilibrium, target + deflection, is then the rest pose."""
    env = make_env("RhinoGym/Stiff-v0", obs_mode="state")
    obs, info = env.reset(seed=seed)
    rest = obs["encoder"].copy()
    motors = [m.channel for m in env.unwrapped.robot.motors]
    settled = 0
    for _ in range(100):
        moves = []
        if info["force_on"]:
            settled += 1
            if settled >= 6:  # 0.3 s since the last correction
                offset = (obs["encoder"] - rest).astype(int)
                moves = [f"{c}{-offset[CHANNELS.index(c)]:+d}" for c in motors
                         if offset[CHANNELS.index(c)]]
                settled = 0 if moves else settled
        obs, reward, terminated, truncated, info = env.step("\r".join(moves))
        if terminated or truncated:
            break
    assert terminated and info["is_success"], info["offset"]


def test_stiff_env_without_compensation_fails_and_the_offset_is_the_compliance_law(make_env):
    from rhino_gym.kinematics import deflection

    env = make_env("RhinoGym/Stiff-v0", obs_mode="state")
    env.reset(seed=1)
    for _ in range(100):
        _, _, terminated, truncated, info = env.step("")
        if terminated or truncated:
            break
    assert truncated and not info["is_success"]
    task = env.unwrapped.judge
    predicted = deflection(env.unwrapped.rig.world.arm_q(), task.force, env.unwrapped.robot)
    assert np.linalg.norm(info["offset"] - predicted) <= 0.1 * np.linalg.norm(predicted) + 0.02
