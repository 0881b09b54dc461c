"""One reward per task in every mode: a goal task's state-mode step reward is goal mode's compute_reward."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rhino_gym.envs.goal import length_scale
from rhino_gym.envs.tool_action import TOOL_SPEED
from rhino_gym.workcells import Block

GOAL_ENVS = ["RhinoGym/Reach-v0", "RhinoGym/Pick-v0", "RhinoGym/Thread-v0", "RhinoGym/Rate-v0",
             "RhinoGym/VPick-v0"]
NO_GOAL_ENVS = ["RhinoGym/Grasp-v0", "RhinoGym/Home-v0", "RhinoGym/Manual-v0", "RhinoGym/Stiff-v0"]
GAIN = 4.0  # 1/s: the tool-tip pull toward the desired goal's first point


def put_a_block_near_its_target(env, offset: np.ndarray) -> None:
    """A block of the goal put down `offset` cm from its target, as the pulled tip never
    carries one: VPick's named block, Pick's front block in the feeder (the next slides in)."""
    judge = env.unwrapped.judge
    if env.unwrapped.spec.id == "RhinoGym/VPick-v0":
        block, target = next(b for b in judge.episode.blocks if b.name == judge.block), judge.episode.target
    else:
        f = judge.feeder
        block = Block(judge.blocks[0], f.block_size, (0.0, 0.0), 0.0, f.block_mass, f.block_colour)
        target = judge.targets[0][:2]
    x, y = np.add(target, offset)
    env.unwrapped.rig.world.place_blocks((dataclasses.replace(block, position=(x, y)),))


def lockstep(make, env_id: str, reward_type: str, steps: int = 80, seed: int = 2):
    """A task's state env and goal env stepped together by the same tool actions (the tip
    pulled toward the desired goal's first point, with some noise), until the state env ends;
    Pick's and VPick's blocks are moved too, the same in both, as the tip carries none.
    Returns the state env's rewards, its achieved goals after each step and desired goals
    before it (cm), the goal env's rewards and the goal env itself."""
    state = make(env_id, obs_mode="state", action_mode="tool", reward_type=reward_type)
    goal = make(env_id, obs_mode="goal", action_mode="tool", reward_type=reward_type)
    state.reset(seed=seed)
    goal.reset(seed=seed)
    view, world = state.unwrapped.view, state.unwrapped.rig.world
    rng = np.random.default_rng(seed)
    rewards, achieved, desired, goal_rewards = [], [], [], []
    for _ in range(steps):
        before = view.desired_goal()
        action = np.zeros(6, np.float32)
        pull = GAIN * (before[:3] - world.tool_pose()[:3, 3]) / TOOL_SPEED
        action[:3] = np.clip(pull + rng.normal(0.0, 0.2, 3), -1.0, 1.0)
        if env_id in ("RhinoGym/Pick-v0", "RhinoGym/VPick-v0") and len(rewards) % 8 == 0:
            offset = rng.uniform(-2.0, 2.0, 2) * (1.0 - len(rewards) / steps)
            for env in (state, goal):
                put_a_block_near_its_target(env, offset)
        _, reward, terminated, truncated, _ = state.step(action)
        _, goal_reward, *_ = goal.step(action)
        rewards.append(reward)
        achieved.append(view.achieved_goal())
        desired.append(before)
        goal_rewards.append(goal_reward)
        if terminated or truncated:
            break
    return (np.array(rewards), np.array(achieved), np.array(desired), np.array(goal_rewards),
            goal.unwrapped)


@pytest.mark.parametrize("env_id", GOAL_ENVS)
def test_state_dense_reward_is_goal_modes_compute_reward_of_the_same_points(make_env, env_id):
    rewards, achieved, desired, goal_rewards, goal = lockstep(make_env, env_id, "dense")
    assert len(np.unique(np.round(rewards, 4))) > 5  # the points moved: a real test
    scale = length_scale(goal.robot)
    batched = goal.compute_reward(achieved / scale, desired / scale, {})
    assert batched.shape == rewards.shape
    np.testing.assert_allclose(batched, rewards, atol=1e-5)  # float32 points in goal mode
    one_at_a_time = [goal.compute_reward(a / scale, d / scale, {}) for a, d in zip(achieved, desired)]
    np.testing.assert_array_equal(np.array(one_at_a_time, np.float32), batched)
    np.testing.assert_allclose(goal_rewards, rewards, atol=1e-4)  # the goal env's own steps
    np.testing.assert_allclose(rewards, -np.linalg.norm(
        (achieved - desired).reshape(len(rewards), -1, 3), axis=-1).sum(axis=-1) / 10.0, atol=1e-5)


@pytest.mark.parametrize("env_id", GOAL_ENVS)
def test_state_sparse_reward_is_goal_modes_sparse_compute_reward(make_env, env_id):
    rewards, achieved, desired, goal_rewards, goal = lockstep(make_env, env_id, "sparse")
    scale = length_scale(goal.robot)
    np.testing.assert_array_equal(goal.compute_reward(achieved / scale, desired / scale, {}), rewards)
    np.testing.assert_array_equal(goal_rewards, rewards)
    assert set(rewards) <= {0.0, -1.0}
    if env_id in ("RhinoGym/Reach-v0", "RhinoGym/Rate-v0", "RhinoGym/VPick-v0"):  # goals reached
        assert set(rewards) == {0.0, -1.0}


@pytest.mark.parametrize("env_id", NO_GOAL_ENVS)
def test_a_task_without_a_goal_pays_the_same_reward_in_every_mode(make_env, env_id):
    envs = [make_env(env_id, obs_mode=mode, action_mode="counts") for mode in ("controller", "state")]
    for env in envs:
        env.reset(seed=4)
    rng = np.random.default_rng(4)
    paid = []
    for _ in range(30):
        action = rng.uniform(-1.0, 1.0, 6).astype(np.float32)
        paid.append([env.step(action)[1] for env in envs])
    controller, state = np.array(paid).T
    np.testing.assert_array_equal(controller, state)
    if env_id in ("RhinoGym/Home-v0", "RhinoGym/Stiff-v0"):  # the others pay a constant here
        assert len(np.unique(state)) > 5
