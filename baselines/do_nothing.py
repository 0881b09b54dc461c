"""The return of doing nothing, beside the baselines that did not solve their env.

    python baselines/do_nothing.py

A policy that sends the zero action every step (no move, no torque; for Grasp's
command choice, "wait"), on the same 20 fresh evaluation seeds and with the same
env keywords as each baseline's YAML entry: the figure a learnt return should beat.
Writes baselines/results/do_nothing.json.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from run import DEFAULT_RUNS  # noqa: E402

from rhino_gym.agents.envs import EVAL_SEED, make_env  # noqa: E402
from rhino_gym.agents.hyperparams import config  # noqa: E402

OUT = HERE / "results" / "do_nothing.json"


def zero_action(space):
    return 0 if not hasattr(space, "shape") or space.shape == () else np.zeros(space.shape, space.dtype)


def main(episodes: int = 20) -> dict:
    figures = {}
    for env_id, algo in DEFAULT_RUNS:
        env = make_env(env_id, config(env_id, algo).env_kwargs)
        returns, successes = [], []
        for k in range(episodes):
            env.reset(seed=EVAL_SEED + k)
            total, done, info = 0.0, False, {}
            while not done:
                _, reward, terminated, truncated, info = env.step(zero_action(env.action_space))
                total += float(reward)
                done = terminated or truncated
            returns.append(total)
            successes.append(bool(info.get("is_success")))
        env.close()
        figures[env_id] = {"mean_return": float(np.mean(returns)), "std_return": float(np.std(returns)),
                           "success_rate": float(np.mean(successes)), "episodes": episodes}
        print(f"{env_id}: doing nothing returns {np.mean(returns):.2f} +- {np.std(returns):.2f}, "
              f"success {np.mean(successes):.0%}")
    OUT.write_text(json.dumps(figures, indent=2) + "\n")
    return figures


if __name__ == "__main__":
    main()
