"""Train Ray RLlib PPO (new API stack, torch) on a rhino-gym env with several env runners.

    python baselines/rllib_ppo.py --env RhinoGym/Reach-v0 --env-runners 2 --iterations 20
    python baselines/rllib_ppo.py --address auto ...   # join a running Ray cluster

Starts a local Ray instance by default (`--address` or RAY_ADDRESS joins a
cluster instead: rhino-gym must be installed on every node). Prints one line
per iteration, saves the algorithm under out/rllib/ (ignored by git; reload it
with `Algorithm.from_checkpoint`) and writes results.json (per-iteration
return, episode length, env steps, wall time) to --out. Needs the `ray` extra
(`pip install -e '.[ray]'`; it pins Gymnasium to RLlib's version).
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

from rhino_gym.agents.rllib import DEFAULT_ENV_KWARGS

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))  # the benchmarks' results writer

from _results import write_results  # noqa: E402

OUT = Path(__file__).parent / "results" / "rllib_ppo"
CHECKPOINTS = ROOT / "out" / "rllib"


def slug(env_id: str) -> str:
    return env_id.split("/")[-1].lower().replace("-", "_")


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="RhinoGym/Reach-v0")
    parser.add_argument("--env-runners", type=int, default=2, help="num_env_runners (1 CPU each)")
    parser.add_argument("--iterations", type=int, default=20)
    parser.add_argument("--address", default=None,
                        help="Ray cluster address ('auto', HOST:6379); default: RAY_ADDRESS "
                             "if set, else a new local instance")
    parser.add_argument("--num-cpus", type=int, default=None,
                        help="CPUs of a new local instance (default: all)")
    parser.add_argument("--train-batch-size", type=int, default=2000)
    parser.add_argument("--max-episode-steps", type=int, default=None,
                        help="episode length (default: the env's)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=OUT, help="results.json goes here")
    parser.add_argument("--checkpoint", type=Path, default=None,
                        help="checkpoint directory (default: out/rllib/<env>_ppo)")
    args = parser.parse_args(argv)

    import ray

    from rhino_gym.agents.rllib import iteration_summary, ppo_config

    address = args.address or os.environ.get("RAY_ADDRESS")
    if address:
        ray.init(address=address, log_to_driver=False)
    else:
        ray.init(num_cpus=args.num_cpus, include_dashboard=False, log_to_driver=False)
    resources = ray.cluster_resources()
    print(f"ray {ray.__version__}: {'cluster at ' + address if address else 'local'}, "
          f"{resources.get('CPU', 0):.0f} CPUs, {len(ray.nodes())} node(s)")

    env_kwargs = {}
    if args.max_episode_steps:
        env_kwargs["max_episode_steps"] = args.max_episode_steps
    config = ppo_config(args.env, args.env_runners, train_batch_size=args.train_batch_size,
                        seed=args.seed, **env_kwargs)
    checkpoint = args.checkpoint or CHECKPOINTS / f"{slug(args.env)}_ppo"
    start = time.perf_counter()
    algo = config.build_algo()
    summaries = []
    try:
        for _ in range(args.iterations):
            summary = iteration_summary(algo.train())
            summary["wall_seconds"] = time.perf_counter() - start
            summaries.append(summary)
            print(f"iter {summary['iteration']:3d}  return {summary['episode_return_mean']:9.2f}  "
                  f"len {summary['episode_len_mean']:6.1f}  episodes {summary['num_episodes']:3d}  "
                  f"steps {summary['env_steps_sampled']:5d} "
                  f"(total {summary['env_steps_sampled_lifetime']:7d})  "
                  f"{summary['time_this_iter_s']:5.1f} s", flush=True)
        checkpoint.mkdir(parents=True, exist_ok=True)
        algo.save_to_path(str(checkpoint))
        print(f"checkpoint saved to {checkpoint}")
    finally:
        algo.stop()
        ray.shutdown()
    wall = time.perf_counter() - start
    total_steps = summaries[-1]["env_steps_sampled_lifetime"] if summaries else 0
    result = {
        "env_id": args.env,
        "algorithm": "PPO (Ray RLlib, new API stack, torch)",
        "ray": ray.__version__,
        "machine": {"python": platform.python_version(), "processor": platform.machine(),
                    "cpus": os.cpu_count(), "cluster_cpus": resources.get("CPU")},
        "address": address or "local",
        "num_env_runners": args.env_runners,
        "iterations": args.iterations,
        "train_batch_size": args.train_batch_size,
        "env_kwargs": {**DEFAULT_ENV_KWARGS, **env_kwargs},
        "seed": args.seed,
        "env_steps": total_steps,
        "wall_seconds": wall,
        "env_steps_per_second": total_steps / wall if wall else None,
        "final_episode_return_mean": summaries[-1]["episode_return_mean"] if summaries else None,
        "checkpoint": os.path.relpath(checkpoint, ROOT) if checkpoint.is_relative_to(ROOT)
                      else str(checkpoint),
        "per_iteration": summaries,
    }
    return write_results(result, args.out / "results.json")


if __name__ == "__main__":
    main()
