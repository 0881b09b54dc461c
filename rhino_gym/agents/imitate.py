"""Behaviour cloning from a setup's expert, with DAgger rounds: `rhino-gym train ID --algo bc`.

Why a short torch loop on SB3's own policy rather than the `imitation` library:
the cloned policy is an SB3 PPO model (its actor trained by regression, its critic
untouched), so `rhino-gym evaluate` and everything that loads `train`'s models
loads it unchanged, and nothing new is installed (imitation pins its own SB3 and
gymnasium ranges, which move slower than this project's).

The demonstrations are the expert's episodes: recorded here on training seeds, or
read from a Minari dataset that `rhino-gym collect` wrote (`dataset=`). A DAgger
round then lets the cloned policy act on fresh training seeds while the expert,
which reads the task's privileged state, labels every state the policy visits;
the policy is refitted on all labels so far. The policy kept is the best of the
rounds' (judged on training seeds, `select_best`), as DAgger's paper does: one fit
can undo the one before. Plain BC is `dagger_rounds: 0`.
Observations are standardised with the first demonstrations' mean and spread,
saved as vecnormalize.pkl (what `evaluate` reads beside the model).

The settings live in rhino_gym/agents/hyperparams/bc.yml (defaults, then one
entry per setup); model.json records the ones a run used.
"""
from __future__ import annotations

import copy
import json
import time
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Callable

import gymnasium
import numpy as np
import yaml

from rhino_gym.agents.envs import EVAL_SEED, MAX_TRAIN_SEED, EnvFactory, make_env
from rhino_gym.agents.hyperparams import AgentError

SEED_STRIDE = 10_000  # training seed s records its episodes on seeds s*SEED_STRIDE + k
SETTINGS = ("demo_episodes", "dagger_rounds", "dagger_episodes", "gradient_steps",
            "batch_size", "learning_rate", "net_arch", "select_best", "anneal")


@dataclass
class Demonstrations:
    """(observation, expert action) pairs; a Dict space's observations as a dict of arrays."""

    observations: Any
    actions: np.ndarray
    episodes: int = 0
    expert_successes: int = 0

    def __len__(self) -> int:
        return len(self.actions)

    def extend(self, other: "Demonstrations") -> None:
        if isinstance(self.observations, dict):
            self.observations = {k: np.concatenate([v, other.observations[k]])
                                 for k, v in self.observations.items()}
        else:
            self.observations = np.concatenate([self.observations, other.observations])
        self.actions = np.concatenate([self.actions, other.actions])
        self.episodes += other.episodes
        self.expert_successes += other.expert_successes

    def take(self, index: np.ndarray):
        if isinstance(self.observations, dict):
            return {k: v[index] for k, v in self.observations.items()}, self.actions[index]
        return self.observations[index], self.actions[index]


def settings_for(setup_id: str, overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """bc.yml's defaults, then its entry for the setup, then `overrides` (--set)."""
    text = resources.files("rhino_gym.agents").joinpath("hyperparams/bc.yml").read_text()
    table = yaml.safe_load(text)
    chosen = {**table["defaults"], **(table.get(setup_id) or {}), **(overrides or {})}
    unknown = sorted(set(chosen) - set(SETTINGS))
    if unknown:
        raise AgentError(f"bc takes no setting {', '.join(unknown)}: one of {', '.join(SETTINGS)}")
    return chosen


def _stack(observations: list, space: gymnasium.Space):
    if isinstance(space, gymnasium.spaces.Dict):
        return {k: np.asarray([o[k] for o in observations], dtype=np.float32) for k in space}
    return np.asarray(observations, dtype=np.float32)


def roll_out(env: gymnasium.Env, expert, seeds: list[int], act: Callable | None = None,
             progress: Callable[[], None] | None = None) -> Demonstrations:
    """Episodes on `seeds`, every visited state labelled with the expert's action; the env is
    stepped with `act(observation)` (DAgger) or, when None, with the expert's own action."""
    observations, actions, successes = [], [], 0
    for seed in seeds:
        observation, info = env.reset(seed=int(seed))
        expert.reset()
        done = False
        while not done:
            label = expert(observation, env)
            observations.append(observation)
            actions.append(label)
            move = label if act is None else act(observation)
            observation, _, terminated, truncated, info = env.step(move)
            done = terminated or truncated
        successes += bool(info.get("is_success", False))
        if progress is not None:
            progress()
    return Demonstrations(_stack(observations, env.observation_space), np.asarray(actions),
                          len(seeds), successes)


def from_dataset(dataset_id: str, root: str | Path, space: gymnasium.Space) -> Demonstrations:
    """A Minari dataset's (observation, action) pairs (each episode's last observation has no
    action and is dropped)."""
    from rhino_gym.datasets.collect import load

    dataset = load(dataset_id, root)
    observations, actions, successes, episodes = [], [], 0, 0
    for episode in dataset.iterate_episodes():
        steps = len(episode.actions)
        if isinstance(space, gymnasium.spaces.Dict):
            observations.append({k: np.asarray(episode.observations[k][:steps]) for k in space})
        else:
            observations.append(np.asarray(episode.observations[:steps]))
        actions.append(np.asarray(episode.actions))
        successes += bool(np.asarray(episode.infos.get("is_success", [False]))[-1])
        episodes += 1
    if isinstance(space, gymnasium.spaces.Dict):
        stacked = {k: np.concatenate([o[k] for o in observations]).astype(np.float32) for k in space}
    else:
        stacked = np.concatenate(observations).astype(np.float32)
    return Demonstrations(stacked, np.concatenate(actions), episodes, successes)


def standardiser(env_id: str, demos: Demonstrations):
    """A VecNormalize that never updates, holding the demonstrations' mean and variance."""
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    normalizer = VecNormalize(DummyVecEnv([EnvFactory(env_id, {})]), norm_obs=True,
                              norm_reward=False, clip_obs=10.0)
    if isinstance(demos.observations, dict):
        for key, values in demos.observations.items():
            normalizer.obs_rms[key].mean = values.mean(axis=0).astype(np.float64)
            normalizer.obs_rms[key].var = values.var(axis=0).astype(np.float64)
            normalizer.obs_rms[key].count = len(values)
    else:
        normalizer.obs_rms.mean = demos.observations.mean(axis=0).astype(np.float64)
        normalizer.obs_rms.var = demos.observations.var(axis=0).astype(np.float64)
        normalizer.obs_rms.count = len(demos.observations)
    normalizer.training = False
    return normalizer


def fit(model, normalizer, demos: Demonstrations, settings: dict[str, Any],
        rng: np.random.Generator) -> float:
    """`gradient_steps` of regression (Box: the policy's mean onto the expert's action) or
    cross-entropy (Discrete) on minibatches of `demos`; the last loss. With `anneal` the
    learning rate falls to zero over the fit (a cosine), so the fit ends at the bottom of
    its minibatch noise rather than anywhere in it: the round-to-round swings of a
    constant rate are that noise."""
    import torch

    policy = model.policy
    optimizer = getattr(policy, "_bc_optimizer", None)
    if optimizer is None:
        optimizer = policy._bc_optimizer = torch.optim.Adam(policy.parameters(),
                                                            lr=settings["learning_rate"])
    discrete = isinstance(model.action_space, gymnasium.spaces.Discrete)
    loss_value = float("nan")
    policy.set_training_mode(True)
    steps = settings["gradient_steps"]
    for step in range(steps):
        if settings.get("anneal"):  # cosine from learning_rate to 0 over each fit
            for group in optimizer.param_groups:
                group["lr"] = settings["learning_rate"] * 0.5 * (1 + np.cos(np.pi * step / steps))
        index = rng.integers(0, len(demos), size=min(settings["batch_size"], len(demos)))
        observations, actions = demos.take(index)
        observations, _ = policy.obs_to_tensor(normalizer.normalize_obs(observations))
        distribution = policy.get_distribution(observations)
        target = torch.as_tensor(actions, device=policy.device)
        if discrete:
            loss = -distribution.log_prob(target.long()).mean()
        else:
            loss = torch.nn.functional.mse_loss(distribution.distribution.mean, target.float())
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        loss_value = float(loss.detach())
    policy.set_training_mode(False)
    return loss_value


@dataclass
class CloneResult:
    env_id: str
    seed: int
    out_dir: str
    model_path: str
    wall_seconds: float
    settings: dict[str, Any]
    labelled_steps: int
    rounds: list[dict[str, Any]] = field(default_factory=list)
    evaluation: dict[str, Any] | None = None
    chosen_round: int = 0


def clone(env_id: str, seed: int = 0, out_dir: str | Path | None = None, eval_episodes: int = 20,
          dataset: str | None = None, dataset_root: str | Path = Path("out") / "datasets",
          progress_bar: bool = True, overrides: dict[str, Any] | None = None) -> CloneResult:
    """Behaviour-clone `env_id`'s expert (then DAgger rounds), save model.zip, model.json and
    vecnormalize.pkl into `out_dir` and judge the policy on `eval_episodes` fresh seeds."""
    import torch
    from stable_baselines3 import PPO

    from rhino_gym.agents.evaluate import evaluate_policy
    from rhino_gym.agents.train import slug, versions
    from rhino_gym.experts import EXPERTS, expert_for

    if env_id not in EXPERTS:
        raise AgentError(f"bc clones a setup's expert; {env_id} has none: one of "
                         f"{', '.join(EXPERTS)}")
    settings = settings_for(env_id, overrides)
    if not 0 <= seed < MAX_TRAIN_SEED // SEED_STRIDE:
        raise AgentError(f"bc's seed must be in 0..{MAX_TRAIN_SEED // SEED_STRIDE - 1}")
    out = Path(out_dir) if out_dir else Path("out") / "train" / f"{slug(env_id)}_bc" / f"seed{seed}"
    out.mkdir(parents=True, exist_ok=True)
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    start = time.monotonic()
    env = make_env(env_id, {})
    expert = expert_for(env_id)
    seeds = iter(range(seed * SEED_STRIDE, (seed + 1) * SEED_STRIDE))
    total = (0 if dataset else settings["demo_episodes"]) + \
        (settings["dagger_rounds"] + bool(settings["select_best"] and settings["dagger_rounds"])) \
        * settings["dagger_episodes"]
    bar = _bar(total, progress_bar, f"bc {slug(env_id)}")
    try:
        if dataset:
            demos = from_dataset(dataset, dataset_root, env.observation_space)
        else:
            demos = roll_out(env, expert, [next(seeds) for _ in range(settings["demo_episodes"])],
                             progress=bar.update)
        normalizer = standardiser(env_id, demos)
        policy = "MultiInputPolicy" if isinstance(env.observation_space,
                                                  gymnasium.spaces.Dict) else "MlpPolicy"
        model = PPO(policy, env, seed=seed, device="cpu", verbose=0,
                    policy_kwargs=dict(net_arch=dict(pi=list(settings["net_arch"]), vf=[64])))
        rounds = [{"round": 0, "episodes": demos.episodes, "labelled_steps": len(demos),
                   "expert_successes": demos.expert_successes,
                   "loss": fit(model, normalizer, demos, settings, rng)}]

        def act(observation):
            action, _ = model.predict(normalizer.normalize_obs(observation), deterministic=True)
            return action

        snapshots = [copy.deepcopy(model.policy.state_dict())]  # the policy each round fitted
        for k in range(1, settings["dagger_rounds"] + 1):
            visited = roll_out(env, expert, [next(seeds) for _ in range(settings["dagger_episodes"])],
                               act=act, progress=bar.update)
            demos.extend(visited)
            rounds[-1]["policy_successes"] = visited.expert_successes  # round k-1's policy
            rounds.append({"round": k, "episodes": visited.episodes,
                           "learner_successes": visited.expert_successes,
                           "labelled_steps": len(demos),
                           "loss": fit(model, normalizer, demos, settings, rng)})
            snapshots.append(copy.deepcopy(model.policy.state_dict()))
        chosen = len(rounds) - 1
        if settings["select_best"] and settings["dagger_rounds"]:
            chosen = _select_best(model, env, expert, act, rounds, snapshots, seeds, settings,
                                  bar.update)
    finally:
        bar.close()
        env.close()
    wall = time.monotonic() - start
    model.save(out / "model.zip")
    normalizer.save(str(out / "vecnormalize.pkl"))
    result = CloneResult(env_id, seed, str(out), str(out / "model.zip"), round(wall, 1),
                         settings, len(demos), rounds, chosen_round=chosen)
    if eval_episodes:
        evaluation = evaluate_policy(model, env_id, {}, normalizer, eval_episodes, EVAL_SEED)
        result.evaluation = {k: v for k, v in evaluation.items() if k != "per_episode"}
        result.evaluation["failed_seeds"] = [e["seed"] for e in evaluation["per_episode"]
                                             if not e["success"]]
    normalizer.close()
    meta = {"algo": "ppo", "method": "dagger" if settings["dagger_rounds"] else "bc",
            "env_id": env_id, "env_kwargs": {}, "vecnormalize": "vecnormalize.pkl",
            "seed": seed, "dataset": dataset, "settings": settings, "rounds": rounds,
            "chosen_round": chosen,
            "labelled_steps": len(demos), "wall_seconds": result.wall_seconds,
            "evaluation": result.evaluation, "versions": versions()}
    (out / "model.json").write_text(json.dumps(meta, indent=2, default=float) + "\n")
    return result


def _select_best(model, env, expert, act, rounds: list[dict], snapshots: list, seeds,
                 settings: dict[str, Any], progress) -> int:
    """DAgger's own rule (Ross, Gordon and Bagnell 2011): keep the best of the rounds'
    policies, not the last. Each round's learner episodes already judged the policy fitted
    before them; the last fit is judged on as many fresh training seeds (never an evaluation
    seed), unlabelled. Ties go to the later round (more labels). Loads the chosen policy."""
    judged = roll_out(env, expert, [next(seeds) for _ in range(settings["dagger_episodes"])],
                      act=act, progress=progress)
    rounds[-1]["policy_successes"] = judged.expert_successes
    chosen = max(range(len(rounds)), key=lambda k: (rounds[k].get("policy_successes", -1), k))
    model.policy.load_state_dict(snapshots[chosen])
    return chosen


def _bar(total: int, enabled: bool, label: str):
    from tqdm import tqdm

    return tqdm(total=total, desc=label, unit="episode", disable=not enabled)
