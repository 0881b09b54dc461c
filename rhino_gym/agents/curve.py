"""The learning curve: success rate and mean return on fixed seeds while the agent trains.

Training returns (Monitor's) mix exploration noise and layouts; the curve
instead replays the same few evaluation seeds (from CURVE_SEED, never trained
on) with the deterministic policy every `every` steps, so points are
comparable across time, runs and envs.
"""
from __future__ import annotations

import csv
import json
import time
from pathlib import Path
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

from rhino_gym.agents.envs import CURVE_SEED, make_env
from rhino_gym.agents.evaluate import run_episodes, summarize

FIELDS = ("timesteps", "success_rate", "mean_return", "std_return", "mean_length", "episodes",
          "wall_seconds")


class LearningCurveCallback(BaseCallback):
    """Evaluates at the start, every `every` steps and at the end; the points are in `.points`."""

    def __init__(self, env_id: str, env_kwargs: dict[str, Any], every: int, episodes: int = 5,
                 seed: int = CURVE_SEED, verbose: int = 0) -> None:
        super().__init__(verbose)
        self.env_id, self.env_kwargs = env_id, env_kwargs
        self.every, self.episodes, self.seed = max(1, int(every)), episodes, seed
        self.points: list[dict[str, Any]] = []
        self._next = 0
        self._env = None
        self._start = 0.0

    def _on_training_start(self) -> None:
        self._start = time.perf_counter()
        self._env = make_env(self.env_id, self.env_kwargs)
        self._measure()

    def _on_step(self) -> bool:
        if self.num_timesteps >= self._next:
            self._measure()
        return True

    def _on_training_end(self) -> None:
        if not self.points or self.points[-1]["timesteps"] != self.num_timesteps:
            self._measure()
        if self._env is not None:
            self._env.close()
            self._env = None

    def _measure(self) -> None:
        if self.episodes <= 0 or self._env is None:
            return
        seeds = [self.seed + i for i in range(self.episodes)]
        runs = run_episodes(self.model, self._env, seeds, True, self.model.get_vec_normalize_env())
        point = {"timesteps": int(self.num_timesteps), **summarize(runs),
                 "wall_seconds": time.perf_counter() - self._start}
        self.points.append(point)
        self._next = (self.num_timesteps // self.every + 1) * self.every
        if self.verbose:
            print(f"{self.env_id} {self.num_timesteps} steps: success "
                  f"{point['success_rate']:.0%} on {self.episodes} curve seeds, return "
                  f"{point['mean_return']:.2f} ({point['wall_seconds']:.0f} s)", flush=True)


def write_curve(points: list[dict[str, Any]], path: str | Path) -> Path:
    """The curve as CSV (path ending .csv) or JSON (anything else)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".csv":
        with path.open("w", newline="") as f:
            writer = csv.DictWriter(f, FIELDS, extrasaction="ignore")
            writer.writeheader()
            writer.writerows(points)
    else:
        path.write_text(json.dumps(points, indent=2) + "\n")
    return path


def read_curve(path: str | Path) -> list[dict[str, Any]]:
    """A curve written by write_curve (CSV or JSON)."""
    path = Path(path)
    if path.suffix == ".csv":
        with path.open(newline="") as f:
            return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    return json.loads(path.read_text())
