"""Making the envs an agent trains and is judged on, the same way in every process.

RhinoGym ids register on `import rhino_gym`; panda-gym's (the peers of the
baselines) on `import panda_gym`, done here when an id starts with "Panda".
`EnvFactory` is picklable, so SubprocVecEnv's workers build the env themselves.

Seeds: training env `rank` starts from seed `seed + rank` (SB3 seeds the
VecEnv once, then each env's generator runs on); the learning curve is
measured on seeds from CURVE_SEED and the final evaluation on seeds from
EVAL_SEED, so no evaluation layout is one a training episode started from.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium

from rhino_gym.agents.hyperparams import AgentError, bare_id

CURVE_SEED = 1_000_000  # the learning curve's fixed evaluation seeds start here
EVAL_SEED = 2_000_000  # the final evaluation's fresh seeds start here
MAX_TRAIN_SEED = CURVE_SEED - 1000  # training seeds (plus ranks) stay below the curve's


def require_env(env_id: str) -> str:
    """The env id, registered (importing panda-gym for its ids), or a clear AgentError."""
    import rhino_gym  # noqa: F401  (registers the RhinoGym envs)

    name = bare_id(env_id)
    if name.startswith("Panda"):
        try:
            import panda_gym  # noqa: F401  (registers the Panda envs)
        except ImportError:
            raise AgentError(f"{name} is panda-gym's: pip install panda-gym") from None
    if name not in gymnasium.registry:
        ours = sorted(k for k in gymnasium.registry if k.startswith("RhinoGym/"))
        raise AgentError(f"unknown env {env_id!r}: one of {', '.join(ours)} "
                         f"(or panda-gym's, e.g. PandaReach-v3)")
    return name


def make_env(env_id: str, env_kwargs: dict[str, Any] | None = None,
             render_mode: str | None = None) -> gymnasium.Env:
    """gymnasium.make with the YAML's env_kwargs (`max_episode_steps` sets the TimeLimit;
    `command_choice`, a list of controller strings, wraps a text env in CommandChoice so a
    Discrete policy picks one each step)."""
    name = require_env(env_id)
    kwargs = dict(env_kwargs or {})
    max_steps = kwargs.pop("max_episode_steps", None)
    commands = kwargs.pop("command_choice", None)
    if render_mode is not None:
        kwargs["render_mode"] = render_mode
    try:
        env = gymnasium.make(name, max_episode_steps=max_steps, **kwargs)
    except TypeError as exc:  # an env keyword the env does not take
        raise AgentError(f"{name} does not take these env_kwargs {kwargs}: {exc}") from None
    if commands is not None:
        from rhino_gym.envs.wrappers import CommandChoice

        try:
            env = CommandChoice(env, commands)
        except ValueError as exc:
            env.close()
            raise AgentError(f"command_choice for {name}: {exc}") from None
    return env


@dataclass
class EnvFactory:
    """One training env: made, then Monitor-wrapped (episode return, length, is_success)."""

    env_id: str
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    monitor_file: str | None = None

    def __call__(self) -> gymnasium.Env:
        from stable_baselines3.common.monitor import Monitor

        env = make_env(self.env_id, self.env_kwargs)
        return Monitor(env, self.monitor_file, info_keywords=("is_success",))


def vec_env(env_id: str, env_kwargs: dict[str, Any], n_envs: int, monitor_dir: Path | None):
    """DummyVecEnv for one env, SubprocVecEnv (one process each) for more."""
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    if monitor_dir is not None:
        monitor_dir.mkdir(parents=True, exist_ok=True)
    factories = [EnvFactory(env_id, env_kwargs,
                            str(monitor_dir / str(rank)) if monitor_dir is not None else None)
                 for rank in range(n_envs)]
    return SubprocVecEnv(factories) if n_envs > 1 else DummyVecEnv(factories)
