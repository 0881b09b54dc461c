"""Ray RLlib PPO on a rhino-gym env: two training iterations with two env runners.

Needs the `ray` extra (skipped without it). Starts a local Ray instance with
two CPUs, so it takes the whole of a 2-core machine for about a minute.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

pytestmark = pytest.mark.slow  # make test-all runs it alone in .venv-ray
ray = pytest.importorskip("ray")
pytest.importorskip("ray.rllib")

from rhino_gym.agents.rllib import make_env, ppo_config, registered_name  # noqa: E402

ENV_ID = "RhinoGym/Reach-v0"


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             ignore_reinit_error=True)
    yield
    ray.shutdown()


@pytest.fixture
def algo(local_ray):
    # 100-step episodes, so each runner's 200-step share of the batch ends episodes.
    config = ppo_config(ENV_ID, num_env_runners=2, train_batch_size=400,
                        minibatch_size=100, num_epochs=2, max_episode_steps=100)
    algo = config.build_algo()
    yield algo
    algo.stop()  # idempotent: the test stops it before restoring


def weights(algo) -> dict[str, np.ndarray]:
    """The learner's policy weights (module state), as numpy copies."""
    state = algo.learner_group.get_weights()
    module = state[next(iter(state))] if "default_policy" in state else state
    return {k: np.array(v, copy=True) for k, v in module.items()}


def test_env_creator_flattens_the_dict_observation():
    import gymnasium

    env = make_env(ENV_ID)
    assert isinstance(env.observation_space, gymnasium.spaces.Box)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert env.action_space.shape == (6,)
    env.close()
    assert registered_name(ENV_ID) != ENV_ID


def test_two_iterations_train_sample_and_checkpoint(algo, tmp_path):
    assert algo.config.num_env_runners == 2
    assert algo.config.enable_env_runner_and_connector_v2
    assert algo.config.framework_str == "torch"
    assert len(algo.env_runner_group.healthy_worker_ids()) == 2

    before = weights(algo)
    results = [algo.train(), None]
    after_first = weights(algo)
    results[1] = algo.train()
    after_second = weights(algo)

    lifetime = []
    for result in results:
        runners = result["env_runners"]
        assert runners["num_env_steps_sampled"] > 0
        assert runners["num_episodes"] > 0
        assert math.isfinite(runners["episode_return_mean"])
        assert 0 < runners["episode_len_mean"] <= 100
        lifetime.append(result["num_env_steps_sampled_lifetime"])
    assert lifetime[1] > lifetime[0] > 0

    assert before.keys() == after_first.keys() == after_second.keys()
    for first, second in ((before, after_first), (after_first, after_second)):
        changed = [k for k in first if not np.array_equal(first[k], second[k])]
        assert changed, "no policy weight changed in a training iteration"
        assert all(np.all(np.isfinite(v)) for v in second.values())

    # Save, restore into a fresh algorithm, and get the same weights back.
    path = tmp_path / "checkpoint"
    algo.save_to_path(str(path))
    assert any(path.iterdir())
    algo.stop()  # frees its two env runners' CPUs for the restored algorithm's
    from ray.rllib.algorithms.algorithm import Algorithm

    restored = Algorithm.from_checkpoint(str(path))
    try:
        restored_weights = weights(restored)
        assert restored_weights.keys() == after_second.keys()
        for k in after_second:
            np.testing.assert_array_equal(restored_weights[k], after_second[k])
        assert restored.iteration == 2
    finally:
        restored.stop()
