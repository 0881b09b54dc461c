"""Throughput of Home-v0 beside its same-motion physics ceiling and panda-gym's PandaReach-v3, in one run.

Figures are env steps per second and real-time factor (sim seconds per wall
second), all measured in this one process, on two workloads (Home-v0, text
actions, the default 0.05 s step: three 1/60 s servo periods, six 1/120 s
physics substeps):

* motion mix: the actions `F5`, `E-3`, `D4`, ``, `C-2`, `B3`, `` over and
  over, so some motor is always moving and four steps in seven bring commands;
  `--mix-steps` steps from seed 0 (a new seed if an episode ends).
* HOME replay: the HOME reference solution's commands on `--episodes` seeds,
  recorded once and then replayed through `env.step` (so the figure is the
  env's cost, not the solution's thinking, as PandaReach gets random actions).

The ceiling of a workload is the same motion in bare PyBullet: the same
worlds (each episode's `env.reset(seed)` builds them: the same bodies in the
same state), the very `setJointMotorControlArray` calls the servo made
(recorded with their arguments, replayed before the same substep), and the
same number of `stepSimulation` calls; no controller, servo, task, reading of
the joints, observation or info. It reaches the same final joint states as the
env, bit for bit (checked: `same_final_state`), so it is the physics of that
motion and nothing else; what Home-v0 costs beyond it is the env's own overhead.
A raw idle ceiling (the arm at rest) is given for reference.

PandaReach-v3 (panda-gym, the `bench` extra) takes random actions.

Every figure is the median of `--repeats` repeats, interleaved (env, ceiling,
PandaReach in turn), and the ratios are medians of the ratios within each
repeat, so a busy moment on a shared machine cannot favour one side; the load
average is recorded beside them.

Targets: under the motion mix, Home-v0 within 25% of its same-motion ceiling
and its real-time factor at least 6x PandaReach-v3's.

    python benchmarks/throughput.py [--mix-steps 1200] [--episodes 8] [--repeats 5]
"""
from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path

import gymnasium
import pybullet as p

import rhino_gym  # noqa: F401
from _results import write_results
from rhino_gym.envs.line import EnvLine
from rhino_gym.projects.home.reference.solution import home

RESULTS = Path(__file__).parent / "results" / "throughput.json"
MOTION_MIX = ("F5", "E-3", "D4", "", "C-2", "B3", "")


class Episode:
    """One episode of a workload: its seed and its actions, then what its motion took in
    PyBullet (recorded once): each motor call with the substep it came before, the number of
    substeps and the joint states at the end. (A plain class: the tests load this script
    without making it a module of sys.modules, which a dataclass needs.)"""

    def __init__(self, seed: int, actions: list[str]) -> None:
        self.seed, self.actions = seed, actions
        self.motor_calls: list[tuple[int, tuple, dict]] = []
        self.substeps = 0
        self.final_state: tuple | None = None


class RecordingLine(EnvLine):
    def __init__(self, env) -> None:
        super().__init__(env)
        self.sent: list[str] = []

    def send(self, commands: str) -> bytes:
        self.sent.append(commands)
        return super().send(commands)


def home_replay(env, episodes: int) -> list[Episode]:
    """The reference solution's command strings, step by step, for each seed."""
    out = []
    for seed in range(episodes):
        env.reset(seed=seed)
        line = RecordingLine(env)
        home(line)
        out.append(Episode(seed, line.sent))
    return out


def motion_mix(env, steps: int) -> list[Episode]:
    """MOTION_MIX over and over for `steps` steps; an episode that ends starts the next seed."""
    out, seed = [Episode(0, [])], 0
    env.reset(seed=seed)
    for i in range(steps):
        action = MOTION_MIX[i % len(MOTION_MIX)]
        out[-1].actions.append(action)
        _, _, terminated, truncated, _ = env.step(action)
        if (terminated or truncated) and i + 1 < steps:
            seed += 1
            env.reset(seed=seed)
            out.append(Episode(seed, []))
    return out


def joint_states(env) -> tuple:
    world = env.unwrapped.rig.world
    return tuple(p.getJointStates(world.arm, world.arm_joints + world.finger_joints,
                                  physicsClientId=world.client))


def record_motion(env, episodes: list[Episode]) -> None:
    """Each episode's motor calls (substep index, arguments) as the servo makes them."""
    motor, step = p.setJointMotorControlArray, p.stepSimulation
    for episode in episodes:
        env.reset(seed=episode.seed)
        calls: list[tuple[int, tuple, dict]] = []
        substeps = [0]

        def recording(*args, **kwargs):
            calls.append((substeps[0], args, kwargs))
            return motor(*args, **kwargs)

        def counting(*args, **kwargs):
            substeps[0] += 1
            return step(*args, **kwargs)

        p.setJointMotorControlArray, p.stepSimulation = recording, counting
        try:
            for action in episode.actions:
                env.step(action)
        finally:
            p.setJointMotorControlArray, p.stepSimulation = motor, step
        episode.motor_calls, episode.substeps = calls, substeps[0]
        episode.final_state = joint_states(env)


def substeps_per_step(env) -> int:
    """Physics substeps in one env step."""
    return round(env.unwrapped.control_period / env.unwrapped.rig.world.time_step)


def figures(steps: float, sim_seconds: float, wall: float, cpu: float) -> dict:
    return {"steps": steps, "sim_seconds": sim_seconds, "wall_seconds": wall, "cpu_seconds": cpu,
            "steps_per_second": steps / wall, "real_time_factor": sim_seconds / wall}


class Clock:
    """Wall and CPU seconds of the timed parts (the CPU time leaves out the time this process
    waited for a core, so it also tells how the figures stand on a machine shared with others)."""

    def __init__(self) -> None:
        self.wall = self.cpu = 0.0

    def __enter__(self) -> "Clock":
        self._wall, self._cpu = time.perf_counter(), time.process_time()
        return self

    def __exit__(self, *_) -> None:
        self.wall += time.perf_counter() - self._wall
        self.cpu += time.process_time() - self._cpu


def measure_env(env, episodes: list[Episode]) -> dict:
    steps, sim_time, clock = 0, 0.0, Clock()
    for episode in episodes:
        env.reset(seed=episode.seed)
        step = env.step
        with clock:
            for action in episode.actions:
                step(action)
        steps += len(episode.actions)
        sim_time += env.unwrapped.rig.time
    return figures(steps, sim_time, clock.wall, clock.cpu)


def measure_ceiling(env, episodes: list[Episode]) -> dict:
    """The episodes' motion in bare PyBullet: the recorded motor calls, the same substeps."""
    total, same, clock = 0, True, Clock()
    motor, step = p.setJointMotorControlArray, p.stepSimulation
    for episode in episodes:
        env.reset(seed=episode.seed)
        cid = env.unwrapped.rig.world.client
        calls = iter(episode.motor_calls)
        upcoming = next(calls, None)
        with clock:
            for substep in range(episode.substeps):
                while upcoming is not None and upcoming[0] == substep:
                    motor(*upcoming[1], **upcoming[2])
                    upcoming = next(calls, None)
                step(physicsClientId=cid)
            while upcoming is not None:  # the speeds set after the last substep
                motor(*upcoming[1], **upcoming[2])
                upcoming = next(calls, None)
        total += episode.substeps
        same = same and joint_states(env) == episode.final_state
    result = figures(total / substeps_per_step(env), total * env.unwrapped.rig.world.time_step,
                     clock.wall, clock.cpu)
    result["substeps"] = total
    result["same_final_state"] = same
    return result


def measure_ceiling_idle(env, substeps: int) -> dict:
    env.reset(seed=0)
    cid = env.unwrapped.rig.world.client
    with Clock() as clock:
        for _ in range(substeps):
            p.stepSimulation(physicsClientId=cid)
    result = figures(substeps / substeps_per_step(env), substeps * env.unwrapped.rig.world.time_step,
                     clock.wall, clock.cpu)
    result["substeps"] = substeps
    return result


def make_panda():
    try:
        import panda_gym  # noqa: F401
    except ImportError:
        return None
    env = gymnasium.make("PandaReach-v3")
    env.reset(seed=0)
    env.action_space.seed(0)
    return env


def measure_panda(env, steps: int) -> dict:
    dt = env.unwrapped.sim.dt
    env.reset(seed=0)
    with Clock() as clock:
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            if terminated or truncated:
                env.reset()
    return figures(steps, steps * dt, clock.wall, clock.cpu)


def median_figures(runs: list[dict]) -> dict:
    """The run of median wall time, with every run's steps per second beside it."""
    ordered = sorted(runs, key=lambda f: f["wall_seconds"])
    middle = dict(ordered[(len(ordered) - 1) // 2])
    middle["steps_per_second_each_repeat"] = [f["steps_per_second"] for f in runs]
    return middle


def run(mix_steps: int = 1200, episodes: int = 8, idle_substeps: int = 24_000,
        panda_steps: int = 2_000, out: Path = RESULTS, repeats: int = 5) -> dict:
    env = gymnasium.make("RhinoGym/Home-v0")
    workloads = {"motion_mix": motion_mix(env, mix_steps), "home_replay": home_replay(env, episodes)}
    for recorded in workloads.values():
        record_motion(env, recorded)
    panda_env = make_panda() if panda_steps else None
    load_before = os.getloadavg()
    runs: dict[str, dict[str, list[dict]]] = {name: {"env": [], "ceiling": []} for name in workloads}
    pandas: list[dict] = []
    for _ in range(repeats):
        for name, recorded in workloads.items():
            runs[name]["env"].append(measure_env(env, recorded))
            runs[name]["ceiling"].append(measure_ceiling(env, recorded))
        if panda_env is not None:
            pandas.append(measure_panda(panda_env, panda_steps))
    idle = measure_ceiling_idle(env, idle_substeps)
    load_after = os.getloadavg()
    env.close()
    if panda_env is not None:
        panda_env.close()
    panda = median_figures(pandas) if pandas else None
    result = {
        "machine": {"python": platform.python_version(), "processor": platform.machine(),
                    "cores": os.cpu_count(), "pybullet_api": p.getAPIVersion()},
        "load_average": {"before": list(load_before), "after": list(load_after)},
        "statistic": f"median of {repeats} interleaved repeats",
    }
    for name, recorded in workloads.items():
        envs, ceilings = runs[name]["env"], runs[name]["ceiling"]
        entry = {
            "episodes": [{"seed": e.seed, "steps": len(e.actions)} for e in recorded],
            "home_v0": median_figures(envs),
            "raw_ceiling_same_motion": median_figures(ceilings),
            "same_final_state": all(c["same_final_state"] for c in ceilings),
            "env_fraction_of_ceiling": statistics.median(
                e["real_time_factor"] / c["real_time_factor"] for e, c in zip(envs, ceilings)),
            "env_fraction_of_ceiling_cpu_time": statistics.median(
                c["cpu_seconds"] / e["cpu_seconds"] for e, c in zip(envs, ceilings)),
        }
        if pandas:
            entry["rtf_ratio_home_over_panda"] = statistics.median(
                e["real_time_factor"] / q["real_time_factor"] for e, q in zip(envs, pandas))
            entry["ceiling_rtf_ratio_over_panda"] = statistics.median(
                c["real_time_factor"] / q["real_time_factor"] for c, q in zip(ceilings, pandas))
        result[name] = entry
    result["workloads"] = {
        "motion_mix": f"Home-v0, the actions {list(MOTION_MIX)} repeated for {mix_steps} steps",
        "home_replay": f"HOME reference solution, seeds 0..{episodes - 1}, replayed",
    }
    result["raw_ceiling_idle"] = idle
    result["panda_reach_v3"] = panda
    mix = result["motion_mix"]
    result["targets"] = {
        "motion_mix_within_25_percent_of_ceiling": mix["env_fraction_of_ceiling"] >= 0.75,
        "motion_mix_at_least_6x_panda": (mix["rtf_ratio_home_over_panda"] >= 6.0) if pandas else None,
    }
    report(result)
    return write_results(result, out)


def report(result: dict) -> None:
    print(f"load average {result['load_average']['before'][0]:.2f} before, "
          f"{result['load_average']['after'][0]:.2f} after; {result['statistic']}")
    print(f"{'':34}{'steps/s':>10}{'real-time factor':>20}")
    for name in ("motion_mix", "home_replay"):
        entry = result[name]
        for label, key in (("Home-v0", "home_v0"), ("raw ceiling, same motion", "raw_ceiling_same_motion")):
            f = entry[key]
            print(f"{name + ': ' + label:34}{f['steps_per_second']:10.0f}{f['real_time_factor']:20.1f}")
    for label, f in (("raw ceiling, idle arm", result["raw_ceiling_idle"]),
                     ("PandaReach-v3", result["panda_reach_v3"])):
        if f is None:
            print(f"{label:34}  panda-gym not installed: pip install '.[bench]'")
        else:
            print(f"{label:34}{f['steps_per_second']:10.0f}{f['real_time_factor']:20.1f}")
    for name in ("motion_mix", "home_replay"):
        entry = result[name]
        line = (f"{name}: Home-v0 at {entry['env_fraction_of_ceiling']:.1%} of the same-motion "
                f"ceiling ({entry['env_fraction_of_ceiling_cpu_time']:.1%} in CPU time; same final "
                f"state: {entry['same_final_state']})")
        if "rtf_ratio_home_over_panda" in entry:
            line += (f", real-time factor {entry['rtf_ratio_home_over_panda']:.2f}x PandaReach-v3's "
                     f"(the ceiling's {entry['ceiling_rtf_ratio_over_panda']:.2f}x)")
        print(line)
    print(f"targets (motion mix: >= 75% of the ceiling, >= 6x PandaReach-v3): {result['targets']}")


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mix-steps", type=int, default=1200, help="motion-mix steps")
    parser.add_argument("--episodes", type=int, default=8, help="HOME replay episodes")
    parser.add_argument("--idle-substeps", type=int, default=24_000)
    parser.add_argument("--panda-steps", type=int, default=2_000, help="0 skips panda-gym")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    return run(args.mix_steps, args.episodes, args.idle_substeps, args.panda_steps, args.out,
               args.repeats)


if __name__ == "__main__":
    main()
