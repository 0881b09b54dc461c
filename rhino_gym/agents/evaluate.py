"""Judging a trained agent: success rate, return and length on fixed, fresh seeds.

`evaluate` needs only the model's path and an env id: the algorithm, env
keywords and observation statistics come from what `train` saved beside the
model (model.json, vecnormalize.pkl); without model.json the algorithm is read
from the zip itself. Each episode resets with its own seed and the policy acts
deterministically by default, so the same call gives the same numbers.
"""
from __future__ import annotations

import json
import zipfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from rhino_gym.agents.envs import EVAL_SEED, make_env
from rhino_gym.agents.hyperparams import ALGOS, OFF_POLICY, AgentError, check_algo


@contextmanager
def one_thread():
    """torch on one thread while judging: a policy's float sums then do not depend on the
    thread count, so a model gives the same episodes in the trainer and in `evaluate`."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(before)


def run_episodes(model, env, seeds: list[int], deterministic: bool = True, normalizer=None,
                 frames: list | None = None, every: int = 1) -> list[dict[str, Any]]:
    """One episode per seed with the model's policy; observations through the VecNormalize
    statistics when given. With `frames`, env.render() is appended at the reset and after
    every `every`-th step (and the last)."""
    with one_thread():
        return _run_episodes(model, env, seeds, deterministic, normalizer, frames, every)


def _run_episodes(model, env, seeds, deterministic, normalizer, frames, every):
    episodes = []
    for seed in seeds:
        obs, info = env.reset(seed=int(seed))
        if frames is not None:
            frames.append(env.render())
        total, length, done = 0.0, 0, False
        while not done:
            seen = normalizer.normalize_obs(obs) if normalizer is not None else obs
            action, _ = model.predict(seen, deterministic=deterministic)
            obs, reward, terminated, truncated, info = env.step(action)
            total += float(reward)
            length += 1
            done = terminated or truncated
            if frames is not None and (length % every == 0 or done):
                frames.append(env.render())
        episodes.append({"seed": int(seed), "return": total, "length": length,
                         "success": bool(info.get("is_success", False))})
    return episodes


def summarize(episodes: list[dict[str, Any]]) -> dict[str, Any]:
    returns = np.array([e["return"] for e in episodes], dtype=float)
    return {"episodes": len(episodes),
            "success_rate": float(np.mean([e["success"] for e in episodes])) if episodes else 0.0,
            "mean_return": float(returns.mean()) if episodes else 0.0,
            "std_return": float(returns.std()) if episodes else 0.0,
            "mean_length": float(np.mean([e["length"] for e in episodes])) if episodes else 0.0}


def evaluate_policy(model, env_id: str, env_kwargs: dict[str, Any] | None = None,
                    normalizer=None, episodes: int = 20, seed: int = EVAL_SEED,
                    gif: str | Path | None = None, deterministic: bool = True,
                    gif_every: int = 1) -> dict[str, Any]:
    """`evaluate` for a model in memory (train's final evaluation)."""
    seeds = [seed + i for i in range(episodes)]
    env = make_env(env_id, env_kwargs)
    try:
        check_spaces(model, env, env_id)
        runs = run_episodes(model, env, seeds, deterministic, normalizer)
    finally:
        env.close()
    result = {"env": env_id, **summarize(runs), "seed": seed, "deterministic": deterministic,
              "per_episode": runs}
    if gif is not None:
        result.update(record_gif(model, env_id, env_kwargs, normalizer, seed, gif,
                                 deterministic, gif_every))
    return result


def check_spaces(model, env, env_id: str) -> None:
    """A clear error when the model was trained on other observations or actions."""
    for what in ("observation_space", "action_space"):
        if getattr(model, what) != getattr(env, what):
            raise AgentError(f"the model's {what.replace('_', ' ')} is not {env_id}'s with these "
                             f"env_kwargs: {getattr(model, what)} vs {getattr(env, what)}")


def record_gif(model, env_id: str, env_kwargs: dict[str, Any] | None, normalizer, seed: int,
               path: str | Path, deterministic: bool = True, every: int = 1) -> dict[str, Any]:
    """The first evaluation episode (seed `seed`) again, filmed with render_mode="rgb_array"."""
    from rhino_gym.render import save_gif

    env = make_env(env_id, env_kwargs, render_mode="rgb_array")
    frames: list = []
    try:
        (run,) = run_episodes(model, env, [seed], deterministic, normalizer, frames, every)
        fps = max(1, round(env.metadata.get("render_fps", 20) / every))
    finally:
        env.close()
    saved = save_gif(frames, path, fps=fps)
    return {"gif": str(saved), "gif_frames": len(frames), "gif_episode": run}


def model_file(model_path: str | Path) -> Path:
    """The model's zip: the path itself, with .zip added, or model.zip inside a folder."""
    path = Path(model_path)
    for candidate in (path, path.with_name(path.name + ".zip"), path / "model.zip"):
        if candidate.is_file():
            return candidate
    raise FileNotFoundError(f"no model at {model_path} (a model.zip that `rhino-gym train` "
                            f"wrote, or the folder holding it)")


def metadata(model_zip: Path) -> dict[str, Any]:
    """What train saved beside the model (model.json), or {}."""
    path = model_zip.with_suffix(".json")
    return json.loads(path.read_text()) if path.is_file() else {}


def infer_algo(model_zip: Path) -> str:
    """The algorithm of a saved SB3 model, from its policy class's module (sac, tqc) or its
    saved attributes (ppo's clip_range)."""
    try:
        with zipfile.ZipFile(model_zip) as archive:
            data = json.loads(archive.read("data"))
    except (zipfile.BadZipFile, KeyError, json.JSONDecodeError) as exc:
        raise AgentError(f"{model_zip} is not a stable-baselines3 model: {exc}") from None
    module = str(data.get("policy_class", {}).get("__module__", ""))
    for name in ALGOS:
        if f".{name}." in module:
            return name
    if "clip_range" in data and "n_epochs" in data:
        return "ppo"
    raise AgentError(f"cannot tell the algorithm of {model_zip} (policy from {module or '?'}); "
                     f"pass algo=")


def load_agent(model_path: str | Path, env_id: str, algo: str | None = None,
               env_kwargs: dict[str, Any] | None = None, device: str = "cpu"):
    """(model, normalizer or None, env kwargs, algorithm) of a saved agent. Off-policy models
    load with an env (HER's replay buffer needs it) and a one-transition buffer."""
    from importlib import import_module

    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from rhino_gym.agents.envs import EnvFactory

    zip_path = model_file(model_path)
    meta = metadata(zip_path)
    algo = check_algo(algo or meta.get("algo") or infer_algo(zip_path))
    kwargs = {**meta.get("env_kwargs", {}), **(env_kwargs or {})}
    module, name = ALGOS[algo]
    cls = getattr(import_module(module), name)
    normalizer = None
    stats = zip_path.with_name(meta.get("vecnormalize") or "vecnormalize.pkl")
    if stats.is_file() and (meta.get("vecnormalize") or not meta):
        normalizer = VecNormalize.load(str(stats), DummyVecEnv([EnvFactory(env_id, kwargs)]))
        normalizer.training, normalizer.norm_reward = False, False
    if algo in OFF_POLICY:
        venv = DummyVecEnv([EnvFactory(env_id, kwargs)])
        try:
            model = cls.load(zip_path, env=venv, device=device, buffer_size=1)
        except ValueError as exc:  # spaces differ: another env or other env_kwargs
            raise AgentError(f"{zip_path} does not fit {env_id} with {kwargs}: {exc}") from None
    else:
        model = cls.load(zip_path, device=device)
    return model, normalizer, kwargs, algo


def evaluate(model_path: str | Path, env_id: str, episodes: int = 20, seed: int = EVAL_SEED,
             gif: str | Path | None = None, deterministic: bool = True, *,
             algo: str | None = None, env_kwargs: dict[str, Any] | None = None,
             device: str = "cpu", gif_every: int = 1) -> dict[str, Any]:
    """Success rate (info["is_success"] at each episode's end), mean and std return and mean
    length over `episodes` seeds from `seed` (fresh: training never starts there). With
    `gif`, the first episode is filmed to that GIF."""
    model, normalizer, kwargs, algo = load_agent(model_path, env_id, algo, env_kwargs, device)
    try:
        result = evaluate_policy(model, env_id, kwargs, normalizer, episodes, seed, gif,
                                 deterministic, gif_every)
    finally:
        if model.get_env() is not None:
            model.get_env().close()
        if normalizer is not None:
            normalizer.close()
    return {"model": str(model_file(model_path)), "algo": algo, "env_kwargs": kwargs, **result}
