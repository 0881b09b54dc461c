"""Ray RLlib for rhino-gym: a PPO config on RLlib's new API stack, sampling rate, training.

Ray is optional (the `ray` extra: `pip install -e '.[ray]'`; RLlib pins its own
Gymnasium), so nothing else in rhino_gym imports this module, and ray itself is
imported only inside the functions here.

    from rhino_gym.agents.rllib import ppo_config, train
    algo = ppo_config("RhinoGym/Reach-v0", num_env_runners=2).build_algo()
    result = algo.train()
    result["env_runners"]["episode_return_mean"]

The env runners are Ray actors (one CPU each); each builds its env from the
creator registered here, which imports rhino_gym in the worker, so rhino-gym
must be importable on every node of a cluster. The Dict observation is
flattened to one Box with `gymnasium.wrappers.FlattenObservation`: RLlib's
default RLModule encoders take Box observations, not Dict ones.
"""
from __future__ import annotations

import math
import time
from typing import Any

DEFAULT_ENV_KWARGS = {"obs_mode": "state", "action_mode": "tool", "normalize": True}


def registered_name(env_id: str) -> str:
    """The name the env is registered under with Ray Tune's registry."""
    return f"rhino_gym_rllib/{env_id}"


def make_env(env_id: str, env_config: Any = None):
    """One flattened rhino-gym env: obs_mode="state" (normalized to [-1, 1]), action_mode="tool"
    unless env_config says
    otherwise (RLlib passes the config's env_config, plus "num_envs" for vector entry points)."""
    import gymnasium
    from gymnasium.wrappers import FlattenObservation

    import rhino_gym  # noqa: F401  (registers the ids in the worker process)

    kwargs = dict(DEFAULT_ENV_KWARGS)
    kwargs.update({k: v for k, v in dict(env_config or {}).items() if k != "num_envs"})
    env = gymnasium.make(env_id, **kwargs)
    if isinstance(env.observation_space, gymnasium.spaces.Dict):
        env = FlattenObservation(env)
    return env


class EnvCreator:
    """The env creator registered with Ray Tune: picklable, carries the env id."""

    def __init__(self, env_id: str) -> None:
        self.env_id = env_id

    def __call__(self, env_config):
        return make_env(self.env_id, env_config)


def register(env_id: str) -> str:
    """Register a rhino-gym env with `ray.tune.registry.register_env`; returns its name."""
    from ray.tune.registry import register_env

    name = registered_name(env_id)
    register_env(name, EnvCreator(env_id))
    return name


def ppo_config(env_id: str, num_env_runners: int = 2, *, train_batch_size: int = 2000,
               minibatch_size: int = 250, num_epochs: int = 6, lr: float = 3e-4,
               gamma: float = 0.99, hidden: tuple[int, ...] = (64, 64),
               num_envs_per_env_runner: int = 1, seed: int | None = 0,
               **env_kwargs):
    """A PPOConfig (new API stack, torch) for a rhino-gym env with `num_env_runners` runners.

    The env is registered first (see `register`); extra keyword arguments go to
    `gymnasium.make` (over obs_mode="state", action_mode="tool"). The defaults
    are small, for a 2-core machine: a 2000-step batch split over the runners
    (`rollout_fragment_length="auto"`), 6 epochs of 250-step minibatches, a
    64x64 MLP, one learner in the driver process.
    """
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    name = register(env_id)
    config = (
        PPOConfig()
        .api_stack(enable_rl_module_and_learner=True,
                   enable_env_runner_and_connector_v2=True)
        .framework("torch")
        .environment(env=name, env_config=dict(env_kwargs))
        .env_runners(num_env_runners=num_env_runners,
                     num_envs_per_env_runner=num_envs_per_env_runner,
                     num_cpus_per_env_runner=1,
                     rollout_fragment_length="auto")
        .learners(num_learners=0)
        .training(train_batch_size_per_learner=train_batch_size,
                  minibatch_size=minibatch_size, num_epochs=num_epochs, lr=lr,
                  gamma=gamma, lambda_=0.95, clip_param=0.2, entropy_coeff=0.0,
                  vf_clip_param=1e4)
        .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=list(hidden),
                                                   fcnet_activation="tanh",
                                                   vf_share_layers=False))
    )
    if seed is not None:
        config = config.debugging(seed=seed)
    return config


def iteration_summary(result: dict) -> dict:
    """The few figures of one `algo.train()` result worth keeping (new API stack keys)."""
    runners = result.get("env_runners", {})

    def number(value):
        value = float(value) if value is not None else math.nan
        return value

    return {
        "iteration": int(result.get("training_iteration", 0)),
        "episode_return_mean": number(runners.get("episode_return_mean")),
        "episode_len_mean": number(runners.get("episode_len_mean")),
        "num_episodes": int(runners.get("num_episodes", 0) or 0),
        "env_steps_sampled": int(runners.get("num_env_steps_sampled", 0) or 0),
        "env_steps_sampled_lifetime": int(result.get("num_env_steps_sampled_lifetime",
                                                     runners.get("num_env_steps_sampled_lifetime", 0))
                                          or 0),
        "time_this_iter_s": number(result.get("time_this_iter_s")),
    }


def train(env_id: str, iterations: int, num_env_runners: int = 2, *, checkpoint_dir=None,
          progress=None, **config_kwargs) -> list[dict]:
    """Train PPO for `iterations` iterations; returns one `iteration_summary` per iteration.

    Ray must be initialised already (`ray.init(...)`), or RLlib starts a local
    instance. `progress(summary)` is called after each iteration; with
    `checkpoint_dir` the algorithm is saved there at the end (`algo.save_to_path`).
    Other keyword arguments go to `ppo_config`.
    """
    algo = ppo_config(env_id, num_env_runners, **config_kwargs).build_algo()
    summaries = []
    try:
        for _ in range(iterations):
            summary = iteration_summary(algo.train())
            summaries.append(summary)
            if progress is not None:
                progress(summary)
        if checkpoint_dir is not None:
            algo.save_to_path(str(checkpoint_dir))
    finally:
        algo.stop()
    return summaries


def _sample_steps(env_runner, num_timesteps: int) -> tuple[int, float, float]:
    """Run on an env runner: sample `num_timesteps` steps; return the steps taken and the
    runner process's CPU and wall seconds spent on them."""
    cpu, wall = time.process_time(), time.perf_counter()
    episodes = env_runner.sample(num_timesteps=num_timesteps, explore=True)
    steps = sum(len(episode) for episode in episodes)
    return steps, time.process_time() - cpu, time.perf_counter() - wall


def sampling_stats(env_id: str, num_env_runners: int, seconds: float = 10.0, *,
                   chunk: int = 200, warmup_chunks: int = 1, **config_kwargs) -> dict:
    """RLlib's sampling rate over all remote env runners together, with where the time goes.

    Each round asks every runner for `chunk` steps at once (the policy's forward
    pass included, no learning) and waits for all of them, for about `seconds`.
    Returns steps_per_second, and per env step the runners' CPU ms
    (`runner_cpu_ms_per_step`, which contention inflates less than wall time)
    and wall ms inside `sample()` (`runner_wall_ms_per_step`), and the share of
    the driver's wall time spent outside the runners' sampling (Ray calls,
    waiting for the slowest runner: `round_overhead_fraction`).
    """
    algo = ppo_config(env_id, num_env_runners, **config_kwargs).build_algo()
    try:
        group = algo.env_runner_group

        def round_of_sampling() -> list[tuple[int, float, float]]:
            return group.foreach_env_runner(
                lambda runner: _sample_steps(runner, chunk), local_env_runner=False)

        for _ in range(warmup_chunks):
            round_of_sampling()
        steps, cpu, inside, rounds = 0, 0.0, 0.0, 0
        start = time.perf_counter()
        while time.perf_counter() - start < seconds:
            results = round_of_sampling()
            steps += sum(r[0] for r in results)
            cpu += sum(r[1] for r in results)
            inside += max(r[2] for r in results)
            rounds += 1
        wall = time.perf_counter() - start
        return {"env_runners": num_env_runners, "steps": steps, "wall_seconds": wall,
                "rounds": rounds, "steps_per_second": steps / wall,
                "runner_cpu_ms_per_step": 1000 * cpu / steps,
                "runner_wall_ms_per_step": 1000 * inside * num_env_runners / steps,
                "round_overhead_fraction": 1 - inside / wall}
    finally:
        algo.stop()


def sampling_rate(env_id: str, num_env_runners: int, seconds: float = 10.0, **kwargs) -> float:
    """RLlib's sampling rate: env steps per second over all remote env runners together
    (see `sampling_stats`)."""
    return sampling_stats(env_id, num_env_runners, seconds, **kwargs)["steps_per_second"]
