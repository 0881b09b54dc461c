"""Throughput of Home-v0 beside the raw PyBullet ceiling and panda-gym's PandaReach-v3, in one run.

Figures: env steps per second and real-time factor (sim seconds per wall
second). Home-v0 runs its own reference solution (real controller strings);
the ceiling steps the same world with bare stepSimulation; PandaReach-v3
(panda-gym, the `bench` extra) takes random actions. Targets: Home-v0's
real-time factor at least 4x PandaReach-v3's, and within 30% of the ceiling.

    python benchmarks/throughput.py [--episodes 8] [--out benchmarks/results/throughput.json]
"""
from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import gymnasium
import pybullet as p

import rhino_gym  # noqa: F401
from rhino_gym.envs.line import EnvLine
from rhino_gym.projects.home.solution import home

RESULTS = Path(__file__).parent / "results" / "throughput.json"


def measure_home(episodes: int) -> dict:
    env = gymnasium.make("RhinoGym/Home-v0")
    steps, sim_time, wall = 0, 0.0, 0.0
    for seed in range(episodes):
        env.reset(seed=seed)
        line = EnvLine(env)
        start = time.perf_counter()
        home(line)
        wall += time.perf_counter() - start
        steps += line.steps
        sim_time += line.info["time"]
    env.close()
    return {"steps": steps, "sim_seconds": sim_time, "wall_seconds": wall,
            "steps_per_second": steps / wall, "real_time_factor": sim_time / wall}


def measure_ceiling(substeps: int) -> dict:
    env = gymnasium.make("RhinoGym/Home-v0")
    env.reset(seed=0)
    world = env.unwrapped.world
    start = time.perf_counter()
    for _ in range(substeps):
        p.stepSimulation(physicsClientId=world.client)
    wall = time.perf_counter() - start
    sim_time = substeps * world.time_step
    period = env.unwrapped.substeps
    env.close()
    return {"substeps": substeps, "sim_seconds": sim_time, "wall_seconds": wall,
            "steps_per_second": substeps / period / wall, "real_time_factor": sim_time / wall}


def measure_panda(steps: int) -> dict | None:
    try:
        import panda_gym  # noqa: F401
    except ImportError:
        return None
    env = gymnasium.make("PandaReach-v3")
    env.reset(seed=0)
    env.action_space.seed(0)
    dt = env.unwrapped.sim.dt
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    wall = time.perf_counter() - start
    env.close()
    return {"steps": steps, "sim_seconds": steps * dt, "wall_seconds": wall,
            "steps_per_second": steps / wall, "real_time_factor": steps * dt / wall}


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=8, help="Home-v0 episodes")
    parser.add_argument("--ceiling-substeps", type=int, default=48_000)
    parser.add_argument("--panda-steps", type=int, default=2_000)
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)

    home_figures = measure_home(args.episodes)
    ceiling = measure_ceiling(args.ceiling_substeps)
    panda = measure_panda(args.panda_steps) if args.panda_steps else None
    result = {
        "machine": {"python": platform.python_version(), "processor": platform.machine(),
                    "pybullet_api": p.getAPIVersion()},
        "home_v0": home_figures, "raw_pybullet_ceiling": ceiling, "panda_reach_v3": panda,
        "env_fraction_of_ceiling": home_figures["real_time_factor"] / ceiling["real_time_factor"],
    }
    if panda:
        result["rtf_ratio_home_over_panda"] = (home_figures["real_time_factor"]
                                               / panda["real_time_factor"])
    result["targets"] = {
        "within_30_percent_of_ceiling": result["env_fraction_of_ceiling"] >= 0.7,
        "at_least_4x_panda": (result["rtf_ratio_home_over_panda"] >= 4.0) if panda else None,
    }
    print(f"{'':24}{'steps/s':>12}{'real-time factor':>20}")
    rows = [("Home-v0", home_figures), ("raw PyBullet ceiling", ceiling),
            ("PandaReach-v3", panda)]
    for name, figures in rows:
        if figures is None:
            print(f"{name:24}{'(panda-gym not installed: pip install .[bench])':>32}")
            continue
        print(f"{name:24}{figures['steps_per_second']:12.0f}{figures['real_time_factor']:20.1f}")
    print(f"Home-v0 is {result['env_fraction_of_ceiling']:.1%} of the ceiling (target >= 70%)")
    if panda:
        print(f"Home-v0 real-time factor is {result['rtf_ratio_home_over_panda']:.1f}x "
              f"PandaReach-v3's (target >= 4x)")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"results written to {args.out}")
    return result


if __name__ == "__main__":
    main()
