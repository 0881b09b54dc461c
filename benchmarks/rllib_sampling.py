"""Ray RLlib's sampling rate on Reach-v0 at 1 and 2 env runners (local Ray, 2 CPUs).

The figure is env steps per second over all the remote env runners together
(RLlib's SingleAgentEnvRunner, the new API stack, torch policy forward pass
included, no learning): each round asks every runner for `--chunk` steps and
waits for all of them, for `--seconds`. The speed-up at 2 runners over 1 is
the figure of merit. Needs the `ray` extra. The load average is recorded,
since anything else on the cores disturbs the figures.

    python benchmarks/rllib_sampling.py [--seconds 15] [--chunk 200] [--env RhinoGym/Reach-v0]
"""
from __future__ import annotations

import argparse
import os
import platform
from pathlib import Path

from rhino_gym.agents.rllib import DEFAULT_ENV_KWARGS
from _results import write_results

RESULTS = Path(__file__).parent / "results" / "rllib_sampling.json"


def load() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


def run(env_id: str = "RhinoGym/Reach-v0", seconds: float = 15.0, chunk: int = 200,
        num_cpus: int = 2, out: Path = RESULTS) -> dict:
    import ray

    from rhino_gym.agents.rllib import sampling_stats

    ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
    stats, loads = {}, {}
    try:
        for runners in (1, 2):
            loads[str(runners)] = load()
            stats[str(runners)] = sampling_stats(env_id, runners, seconds, chunk=chunk)
    finally:
        ray.shutdown()
    rates = {n: s["steps_per_second"] for n, s in stats.items()}
    speedup = rates["2"] / rates["1"]
    result = {
        "machine": {"python": platform.python_version(), "processor": platform.machine(),
                    "cpus": os.cpu_count(), "ray_cpus": num_cpus},
        "ray": ray.__version__,
        "env_id": env_id,
        "env_kwargs": dict(DEFAULT_ENV_KWARGS),
        "workload": f"EnvRunner.sample({chunk} steps) on every runner per round, "
                    f"{seconds:g} s per configuration after one warm-up round",
        "steps_per_second": rates,
        "speedup_2_over_1": speedup,
        "details": stats,
        "load_average_before": loads,
        "load_average_end": load(),
    }
    print(f"{'env runners':>12}{'steps/s':>10}{'runner CPU ms/step':>20}"
          f"{'runner wall ms/step':>21}{'round overhead':>16}")
    for runners, s in stats.items():
        print(f"{runners:>12}{s['steps_per_second']:10.0f}{s['runner_cpu_ms_per_step']:20.3f}"
              f"{s['runner_wall_ms_per_step']:21.3f}{s['round_overhead_fraction']:16.1%}")
    print(f"RLlib sampling at 2 env runners / 1 = {speedup:.2f}x  "
          f"(load average before each: {loads}, end {result['load_average_end']})")
    return write_results(result, out)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="RhinoGym/Reach-v0")
    parser.add_argument("--seconds", type=float, default=15.0)
    parser.add_argument("--chunk", type=int, default=200)
    parser.add_argument("--num-cpus", type=int, default=2)
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    return run(args.env, args.seconds, args.chunk, args.num_cpus, args.out)


if __name__ == "__main__":
    main()
