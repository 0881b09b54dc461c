"""Env steps per second through vector envs: Gymnasium's async vector env and SB3's SubprocVecEnv.

Each method steps `RhinoGym/Reach-v0` (state observations, tool-tip velocity
actions, seeded random actions) with 1 and 2 worker processes, beside a plain
single env in this process (no vectorisation, no IPC) as the reference:

* plain env: `gymnasium.make`, stepped in this process.
* gymnasium async: `gymnasium.make_vec(id, num_envs=N, vectorization_mode="async")`,
  one subprocess per env.
* SB3 SubprocVecEnv: `SubprocVecEnv([thunk] * N)` (start method forkserver, SB3's default).
* independent processes: N plain envs in N processes started together, no IPC
  per step (their steps summed over the span from the first start to the last
  end). This is the machine's own ceiling for N workers: if it does not scale,
  the cores are busy, not the vector envs.

Every configuration is warmed up, then timed for `--steps` env steps in all
(so `--steps / N` vector steps); the fastest of `--repeats` runs is kept (as
timeit does), so a busy moment on the machine cannot favour one side. The
figure of merit is the speed-up at 2 workers over 1 for each method (target
>= 1.7x on this 2-core machine). The load average is recorded beside the
figures, since anything else running on the cores disturbs them.

Worker processes run with OMP_NUM_THREADS=1 (and the other BLAS thread
variables) so that two workers on two cores do not oversubscribe them;
`--no-pin-threads` leaves the variables alone to compare.

    python benchmarks/vector_envs.py [--steps 3000] [--repeats 3] [--pick-steps 1000]
"""
from __future__ import annotations

import argparse
import os
import sys

THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                    "NUMEXPR_NUM_THREADS")

if __name__ == "__main__" and "--no-pin-threads" not in sys.argv:
    # Before numpy is imported here, so this process and every worker (fork or
    # forkserver, both inherit the environment) start with one BLAS thread.
    for _name in THREAD_VARIABLES:
        os.environ.setdefault(_name, "1")

import platform  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import gymnasium  # noqa: E402
import numpy as np  # noqa: E402

import rhino_gym  # noqa: E402,F401
from _results import write_results  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "vector_envs.json"
ENV_KWARGS = {"obs_mode": "state", "action_mode": "tool"}
BASELINE_REACH = {"obs_mode": "goal", "action_mode": "tool", "tool_axes": ("vx", "vy", "vz"),
                  "control_period": 0.2, "distance_threshold": 1.0}
TARGET_SPEEDUP = 1.7


def load() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


CLOCK_TICKS = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pids) -> float:
    """User + system CPU seconds of the given processes so far (from /proc, Linux)."""
    total = 0
    for pid in pids:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        total += int(fields[11]) + int(fields[12])  # utime, stime
    return total / CLOCK_TICKS


class EnvThunk:
    """A picklable env factory (forkserver and spawn pickle the thunks)."""

    def __init__(self, env_id: str, kwargs: dict) -> None:
        self.env_id, self.kwargs = env_id, kwargs

    def __call__(self):
        import rhino_gym  # noqa: F401  (registers the ids in the worker)
        return gymnasium.make(self.env_id, **self.kwargs)


def seeded_env(env_id: str, kwargs: dict, seed: int, count: int):
    """A plain env reset with `seed` and `count` actions drawn from its seeded action space."""
    env = gymnasium.make(env_id, **kwargs)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    return env, [env.action_space.sample() for _ in range(count)]


def step_through(env, actions: list) -> None:
    """Step a plain env through the actions, resetting it when an episode ends."""
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()


def time_plain(env_id: str, steps: int, warmup: int, seed: int, kwargs: dict) -> dict:
    env, actions = seeded_env(env_id, kwargs, seed, warmup + steps)
    step_through(env, actions[:warmup])
    start, cpu = time.perf_counter(), time.process_time()
    step_through(env, actions[warmup:])
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    env.close()
    return {"env_steps": steps, "wall_seconds": wall, "steps_per_second": steps / wall,
            "main_cpu_ms_per_vector_step": 1000 * cpu / steps}


def _independent_worker(env_id: str, steps: int, warmup: int, seed: int, kwargs: dict,
                        barrier, queue) -> None:
    env, actions = seeded_env(env_id, kwargs, seed, warmup + steps)
    step_through(env, actions[:warmup])
    barrier.wait()
    start = time.monotonic()  # CLOCK_MONOTONIC: comparable across processes
    step_through(env, actions[warmup:])
    queue.put((start, time.monotonic()))
    env.close()


def time_independent(env_id: str, num_envs: int, steps: int, warmup: int, seed: int,
                     kwargs: dict) -> dict:
    import multiprocessing

    context = multiprocessing.get_context("forkserver")
    barrier, queue = context.Barrier(num_envs), context.Queue()
    per_process = steps // num_envs
    workers = [context.Process(target=_independent_worker,
                               args=(env_id, per_process, warmup, seed + i, kwargs, barrier, queue))
               for i in range(num_envs)]
    for worker in workers:
        worker.start()
    spans = [queue.get() for _ in workers]
    for worker in workers:
        worker.join()
    wall = max(end for _, end in spans) - min(start for start, _ in spans)
    done = per_process * num_envs
    return {"env_steps": done, "wall_seconds": wall, "steps_per_second": done / wall}


def time_gymnasium_async(env_id: str, num_envs: int, steps: int, warmup: int, seed: int,
                         kwargs: dict) -> dict:
    envs = gymnasium.make_vec(env_id, num_envs=num_envs, vectorization_mode="async",
                              **kwargs)
    try:
        envs.reset(seed=seed)
        envs.action_space.seed(seed)
        vector_steps = steps // num_envs
        actions = [envs.action_space.sample() for _ in range(warmup + vector_steps)]
        # autoreset is the vector env's own (next step)
        return time_vector_steps(envs, actions, warmup, num_envs)
    finally:
        envs.close()


def time_sb3_subproc(env_id: str, num_envs: int, steps: int, warmup: int, seed: int,
                     kwargs: dict) -> dict:
    from stable_baselines3.common.vec_env import SubprocVecEnv

    envs = SubprocVecEnv([EnvThunk(env_id, kwargs) for _ in range(num_envs)])
    try:
        envs.seed(seed)
        envs.reset()
        space = envs.action_space
        space.seed(seed)
        vector_steps = steps // num_envs
        actions = [np.stack([space.sample() for _ in range(num_envs)])
                   for _ in range(warmup + vector_steps)]
        # SB3 vec envs reset finished episodes themselves
        return time_vector_steps(envs, actions, warmup, num_envs)
    finally:
        envs.close()


def time_vector_steps(envs, actions: list, warmup: int, num_envs: int) -> dict:
    """Step a vector env through `actions` (the first `warmup` untimed): wall time, and the
    CPU time of this process and of the workers (envs.processes) per step."""
    for action in actions[:warmup]:
        envs.step(action)
    pids = [process.pid for process in envs.processes]
    start, cpu, workers_cpu = time.perf_counter(), time.process_time(), cpu_seconds(pids)
    for action in actions[warmup:]:
        envs.step(action)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    workers_cpu = cpu_seconds(pids) - workers_cpu
    vector_steps = len(actions) - warmup
    done = vector_steps * num_envs
    return {"env_steps": done, "wall_seconds": wall, "steps_per_second": done / wall,
            "main_cpu_ms_per_vector_step": 1000 * cpu / vector_steps,
            "worker_cpu_ms_per_env_step": 1000 * workers_cpu / done}


def fastest(measure, repeats: int) -> dict:
    runs = []
    for _ in range(repeats):
        before = load()
        figures = measure()
        figures["load_average_before"] = before
        runs.append(figures)
    best = min(runs, key=lambda f: f["wall_seconds"] / f["env_steps"])
    best["all_steps_per_second"] = [round(r["steps_per_second"], 1) for r in runs]
    if "main_cpu_ms_per_vector_step" in best:
        # The least of the runs: CPU time is inflated by contention less than wall time is.
        for key in ("main_cpu_ms_per_vector_step", "worker_cpu_ms_per_env_step"):
            if key in best:
                best[key] = min(r[key] for r in runs)
    return best


def cpu_bound_speedup(per_n: dict) -> float:
    """The speed-up at 2 workers over 1 that the measured CPU costs allow on two free cores.

    A vector step costs the main process m ms of CPU and each worker w ms per env
    step. The main process sends before and collects after the workers step, so
    a vector step takes at least m + w; and N workers plus the main process need
    m + N w of CPU, at most 2 cores' worth at a time. Wake-up latencies come on
    top, so the real figure is lower even on an idle machine.
    """
    def wall(n: int) -> float:
        m = per_n[str(n)]["main_cpu_ms_per_vector_step"]
        w = per_n[str(n)]["worker_cpu_ms_per_env_step"]
        return max(m + w, (m + n * w) / min(2, n + 1))

    return 2 * wall(1) / wall(2)


def measure_env(env_id: str, steps: int, warmup: int, repeats: int, seed: int,
                kwargs: dict = ENV_KWARGS, label: str | None = None) -> dict:
    plain = fastest(lambda: time_plain(env_id, steps, warmup, seed, kwargs), repeats)
    methods = {}
    for name, timer in (("independent_processes", time_independent),
                        ("gymnasium_async", time_gymnasium_async),
                        ("sb3_subproc", time_sb3_subproc)):
        per_n = {}
        for n in (1, 2):
            per_n[str(n)] = fastest(lambda: timer(env_id, n, steps, warmup, seed, kwargs), repeats)
        speedup = per_n["2"]["steps_per_second"] / per_n["1"]["steps_per_second"]
        methods[name] = {
            "workers": per_n,
            "speedup_2_over_1": speedup,
            "speedup_2_workers_over_plain": per_n["2"]["steps_per_second"]
                                            / plain["steps_per_second"],
            "overhead_ms_per_step_at_1_vs_plain": 1000 * (1 / per_n["1"]["steps_per_second"]
                                                          - 1 / plain["steps_per_second"]),
            "meets_target": speedup >= TARGET_SPEEDUP,
        }
        if "main_cpu_ms_per_vector_step" in per_n["1"]:
            methods[name]["cpu_bound_speedup_2_over_1"] = cpu_bound_speedup(per_n)
    return {"env_id": env_id, "label": label or env_id, "env_kwargs": kwargs, "plain": plain,
            "step_cost_ms": 1000 / plain["steps_per_second"], **methods}


METHODS = (("independent_processes", "independent procs"), ("gymnasium_async", "gymnasium async"),
           ("sb3_subproc", "SB3 SubprocVecEnv"))


def print_table(figures: dict) -> None:
    print(f"\n{figures['label']} ({figures['step_cost_ms']:.2f} ms wall, "
          f"{figures['plain']['main_cpu_ms_per_vector_step']:.2f} ms CPU per plain step)")
    print(f"{'method':22}{'workers':>8}{'steps/s':>10}{'vs 1 worker':>13}{'vs plain':>10}"
          f"{'main CPU ms/vec step':>22}")
    plain = figures["plain"]["steps_per_second"]
    print(f"{'plain env':22}{'-':>8}{plain:10.0f}{'':>13}{1.0:10.2f}"
          f"{figures['plain']['main_cpu_ms_per_vector_step']:22.3f}")
    for name, label in METHODS:
        one = figures[name]["workers"]["1"]["steps_per_second"]
        for n in ("1", "2"):
            run = figures[name]["workers"][n]
            rate = run["steps_per_second"]
            cpu = run.get("main_cpu_ms_per_vector_step")
            cpu_text = f"{cpu:22.3f}" if cpu is not None else f"{'-':>22}"
            print(f"{label:22}{n:>8}{rate:10.0f}{rate / one:12.2f}x{rate / plain:10.2f}{cpu_text}")
    for name, label in METHODS:
        m = figures[name]
        verdict = "meets" if m["meets_target"] else "BELOW"
        bound = m.get("cpu_bound_speedup_2_over_1")
        bound_text = f"; CPU costs allow {bound:.2f}x on 2 free cores" if bound else ""
        print(f"{label}: 2 workers / 1 = {m['speedup_2_over_1']:.2f}x ({verdict} the "
              f"{TARGET_SPEEDUP}x target); overhead at 1 worker vs plain "
              f"{m['overhead_ms_per_step_at_1_vs_plain']:.3f} ms/step{bound_text}")
        if "worker_cpu_ms_per_env_step" in m["workers"]["1"]:
            print(f"    worker CPU per env step: {m['workers']['1']['worker_cpu_ms_per_env_step']:.3f}"
                  f" ms at 1 worker, {m['workers']['2']['worker_cpu_ms_per_env_step']:.3f} at 2")


def run(steps: int = 3000, warmup: int = 100, repeats: int = 3, pick_steps: int = 1000,
        seed: int = 0, out: Path = RESULTS) -> dict:
    pinned = {name: os.environ.get(name) for name in THREAD_VARIABLES}
    start_load = load()
    envs = [measure_env("RhinoGym/Reach-v0", steps, warmup, repeats, seed)]
    # Reach as its SAC+HER baseline trains it: 0.2 s steps do four times the physics a step,
    # so the pipe's fixed cost per step weighs less.
    envs.append(measure_env("RhinoGym/Reach-v0", steps, warmup, repeats, seed, BASELINE_REACH,
                            "RhinoGym/Reach-v0 (baseline: goal, 0.2 s steps)"))
    if pick_steps:
        envs.append(measure_env("RhinoGym/Pick-v0", pick_steps, warmup, repeats, seed))
    result = {
        "machine": {"python": platform.python_version(), "processor": platform.machine(),
                    "cpus": os.cpu_count(), "gymnasium": gymnasium.__version__},
        "workload": f"random seeded actions, {steps} timed env steps per configuration "
                    f"({pick_steps} for Pick-v0) after {warmup} warm-up vector steps; "
                    f"fastest of {repeats} runs",
        "thread_variables": pinned,
        "load_average_start": start_load,
        "load_average_end": load(),
        "target_speedup_2_over_1": TARGET_SPEEDUP,
        "envs": {f["label"]: f for f in envs},
    }
    for figures in envs:
        print_table(figures)
    print(f"load average (1, 5, 15 min): start {start_load}, end {result['load_average_end']}")
    return write_results(result, out)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="timed env steps (Reach-v0)")
    parser.add_argument("--pick-steps", type=int, default=1000, help="Pick-v0 steps; 0 skips it")
    parser.add_argument("--warmup", type=int, default=100, help="warm-up vector steps")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-pin-threads", action="store_true",
                        help="leave OMP_NUM_THREADS and friends as they are")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    return run(args.steps, args.warmup, args.repeats, args.pick_steps, args.seed, args.out)


if __name__ == "__main__":
    main()
