"""Throughput of Home-v0 beside the raw PyBullet ceiling and panda-gym's PandaReach-v3, in one run.

Figures are env steps per second and real-time factor (sim seconds per wall
second), all measured in this one process:

* Home-v0: the HOME reference solution's commands on `--episodes` seeds,
  recorded once and then replayed through `env.step` (so the figure is the
  env's cost, not the solution's thinking, as PandaReach gets random actions).
* raw ceiling (same motion): the same worlds stepped with bare
  `stepSimulation`, given the very joint-motor commands the env's servo issued,
  at the same substeps. This is the physics the env cannot avoid; the gap to
  Home-v0 is the env's own overhead (controller, servo, observations).
* raw ceiling (idle): the same world stepped with the arm at rest, for reference.
* PandaReach-v3 (panda-gym, the `bench` extra): random actions.

Targets: Home-v0 within 30% of the same-motion ceiling, and its real-time
factor at least 4x PandaReach-v3's.

    python benchmarks/throughput.py [--episodes 8] [--out benchmarks/results/throughput.json]
"""
from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import gymnasium
import pybullet as p

import rhino_gym  # noqa: F401
from _results import write_results
from rhino_gym.envs.line import EnvLine
from rhino_gym.projects.home.reference.solution import home

RESULTS = Path(__file__).parent / "results" / "throughput.json"


class RecordingLine(EnvLine):
    def __init__(self, env) -> None:
        super().__init__(env)
        self.sent: list[str] = []

    def send(self, commands: str) -> bytes:
        self.sent.append(commands)
        return super().send(commands)


def record_commands(env, episodes: int) -> list[list[str]]:
    """The reference solution's command strings, step by step, for each seed."""
    logs = []
    for seed in range(episodes):
        env.reset(seed=seed)
        line = RecordingLine(env)
        home(line)
        logs.append(line.sent)
    return logs


def substeps_per_step(env) -> int:
    """Physics substeps in one env step."""
    return round(env.unwrapped.control_period / env.unwrapped.rig.world.time_step)


def measure_home(env, logs: list[list[str]]) -> dict:
    steps, sim_time, wall = 0, 0.0, 0.0
    for seed, log in enumerate(logs):
        env.reset(seed=seed)
        start = time.perf_counter()
        for commands in log:
            env.step(commands)
        wall += time.perf_counter() - start
        steps += len(log)
        sim_time += env.unwrapped.rig.time
    return {"steps": steps, "sim_seconds": sim_time, "wall_seconds": wall,
            "steps_per_second": steps / wall, "real_time_factor": sim_time / wall}


def record_motor_commands(env, logs: list[list[str]]) -> list[list[tuple[int, list[float]]]]:
    """Each episode's joint-motor commands as (substep index, velocities), from the servo."""
    traces = []
    original = p.setJointMotorControlArray
    for seed, log in enumerate(logs):
        env.reset(seed=seed)
        world = env.unwrapped.rig.world
        trace: list[tuple[int, list[float]]] = []
        counter = {"substeps": 0}

        def recording(*args, **kwargs):
            trace.append((counter["substeps"], list(kwargs["targetVelocities"])))
            return original(*args, **kwargs)

        original_step = p.stepSimulation

        def counting(*args, **kwargs):
            counter["substeps"] += 1
            return original_step(*args, **kwargs)

        p.setJointMotorControlArray, p.stepSimulation = recording, counting
        try:
            for commands in log:
                env.step(commands)
        finally:
            p.setJointMotorControlArray, p.stepSimulation = original, original_step
        traces.append((trace, counter["substeps"], world))
    return [(trace, total) for trace, total, _ in traces]


def measure_ceiling_same_motion(env, traces) -> dict:
    substeps_total, wall = 0, 0.0
    period = substeps_per_step(env)
    for seed, (trace, total) in enumerate(traces):
        env.reset(seed=seed)
        world = env.unwrapped.rig.world
        arm, joints, cid = world.arm, world.arm_joints + world.finger_joints, world.client
        forces = env.unwrapped.rig.servo.forces
        commands = iter(trace)
        upcoming = next(commands, None)
        start = time.perf_counter()
        for substep in range(total):
            while upcoming is not None and upcoming[0] == substep:
                p.setJointMotorControlArray(arm, joints, p.VELOCITY_CONTROL,
                                            targetVelocities=upcoming[1], forces=forces,
                                            physicsClientId=cid)
                upcoming = next(commands, None)
            p.stepSimulation(physicsClientId=cid)
        wall += time.perf_counter() - start
        substeps_total += total
    sim_time = substeps_total * env.unwrapped.rig.world.time_step
    return {"substeps": substeps_total, "sim_seconds": sim_time, "wall_seconds": wall,
            "steps_per_second": substeps_total / period / wall, "real_time_factor": sim_time / wall}


def measure_ceiling_idle(env, substeps: int) -> dict:
    env.reset(seed=0)
    world = env.unwrapped.rig.world
    start = time.perf_counter()
    for _ in range(substeps):
        p.stepSimulation(physicsClientId=world.client)
    wall = time.perf_counter() - start
    sim_time = substeps * world.time_step
    return {"substeps": substeps, "sim_seconds": sim_time, "wall_seconds": wall,
            "steps_per_second": substeps / substeps_per_step(env) / wall,
            "real_time_factor": sim_time / wall}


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


def run(episodes: int = 8, idle_substeps: int = 24_000, panda_steps: int = 2_000,
        out: Path = RESULTS, repeats: int = 3) -> dict:
    env = gymnasium.make("RhinoGym/Home-v0")
    logs = record_commands(env, episodes)
    traces = record_motor_commands(env, logs)
    # Interleave env and ceiling runs and keep the fastest of `repeats` of each (as timeit
    # does), so a busy moment on the machine cannot favour one side of the comparison.
    homes, ceilings = [], []
    for _ in range(repeats):
        homes.append(measure_home(env, logs))
        ceilings.append(measure_ceiling_same_motion(env, traces))
    home_figures = min(homes, key=lambda f: f["wall_seconds"])
    same_motion = min(ceilings, key=lambda f: f["wall_seconds"])
    idle = measure_ceiling_idle(env, idle_substeps)
    env.close()
    panda = measure_panda(panda_steps) if panda_steps else None
    result = {
        "machine": {"python": platform.python_version(), "processor": platform.machine(),
                    "pybullet_api": p.getAPIVersion()},
        "workload": f"HOME reference solution, seeds 0..{episodes - 1}, replayed; "
                    f"fastest of {repeats} interleaved repeats",
        "home_v0": home_figures,
        "raw_ceiling_same_motion": same_motion,
        "raw_ceiling_idle": idle,
        "panda_reach_v3": panda,
        "env_fraction_of_ceiling": home_figures["real_time_factor"] / same_motion["real_time_factor"],
        "env_fraction_of_idle_ceiling": home_figures["real_time_factor"] / idle["real_time_factor"],
    }
    if panda:
        result["rtf_ratio_home_over_panda"] = (home_figures["real_time_factor"]
                                               / panda["real_time_factor"])
    result["targets"] = {
        "within_30_percent_of_ceiling": result["env_fraction_of_ceiling"] >= 0.7,
        "at_least_4x_panda": (result["rtf_ratio_home_over_panda"] >= 4.0) if panda else None,
    }
    print(f"{'':32}{'steps/s':>10}{'real-time factor':>20}")
    rows = [("Home-v0", home_figures), ("raw ceiling, same motion", same_motion),
            ("raw ceiling, idle arm", idle), ("PandaReach-v3", panda)]
    for name, figures in rows:
        if figures is None:
            print(f"{name:32}  panda-gym not installed: pip install '.[bench]'")
            continue
        print(f"{name:32}{figures['steps_per_second']:10.0f}{figures['real_time_factor']:20.1f}")
    print(f"Home-v0 runs at {result['env_fraction_of_ceiling']:.1%} of the same-motion ceiling "
          f"(target >= 70%; {result['env_fraction_of_idle_ceiling']:.1%} of the idle one)")
    if panda:
        print(f"Home-v0's real-time factor is {result['rtf_ratio_home_over_panda']:.1f}x "
              f"PandaReach-v3's (target >= 4x)")
    return write_results(result, out)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=8, help="Home-v0 episodes")
    parser.add_argument("--idle-substeps", type=int, default=24_000)
    parser.add_argument("--panda-steps", type=int, default=2_000, help="0 skips panda-gym")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    return run(args.episodes, args.idle_substeps, args.panda_steps, args.out, args.repeats)


if __name__ == "__main__":
    main()
