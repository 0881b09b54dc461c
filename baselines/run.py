"""Run the baselines: each (env, algorithm) with 3 training seeds, judged on 20 fresh seeds,
beside its panda-gym peer with the same algorithm and budget, in the same run.

    python baselines/run.py --jobs 2              # every baseline (hours; see README.md)
    python baselines/run.py --env RhinoGym/Reach-v0 --jobs 2     # Reach-v0 and PandaReach-v3
    python baselines/run.py --list                # what would run
    python baselines/run.py --report              # only rebuild the table and the plots

Each run is its own process (torch and BLAS on one thread), so `--jobs 2` keeps both cores
busy; a peer's seed runs beside the RhinoGym seed of the same number. Per run it writes
baselines/results/<env>_<algo>/seed<k>.json (evaluation, curve, hyperparameters, wall
time) and seed<k>_curve.csv; the model and logs go to out/baselines/ (git-ignored). Runs
whose results already exist with the same budget are skipped (--force runs them again).
At the end baselines/report.py writes the table into baselines/README.md and the plots.
Needs the `rl` extra and panda-gym (`pip install -e '.[rl,bench]'`).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
RESULTS = HERE / "results"
ARTEFACTS = REPO / "out" / "baselines"

# The baselines `run.py` runs with no --env: (env, algorithm); peers are added to these.
DEFAULT_RUNS = [
    ("RhinoGym/Reach-v0", "sac"),
    ("RhinoGym/Grasp-v0", "ppo"),
    ("RhinoGym/Pick-v0", "sac"),
    ("RhinoGym/Thread-v0", "sac"),
    ("RhinoGym/Rate-v0", "sac"),
    ("RhinoGym/VPick-v0", "sac"),
    ("RhinoGym/Torque-v0", "ppo"),
    ("RhinoGym/Home-v0", "ppo"),
    ("RhinoGym/Stiff-v0", "ppo"),
]  # Manual-v0 has no reward and no success (the free workcell a teach program jogs in)
PEERS = {"RhinoGym/Reach-v0": "PandaReach-v3", "RhinoGym/Pick-v0": "PandaPickAndPlace-v3"}
SEEDS = (0, 1, 2)
EVAL_EPISODES = 20


@dataclass(frozen=True)
class Job:
    env_id: str
    algo: str
    seed: int
    timesteps: int
    peer_of: str | None = None
    results: Path = RESULTS

    @property
    def name(self) -> str:
        from rhino_gym.agents.train import slug

        return f"{slug(self.env_id)}_{self.algo}"

    @property
    def result_path(self) -> Path:
        return self.results / self.name / f"seed{self.seed}.json"

    @property
    def artefacts(self) -> Path:
        """Where the model and logs go: out/baselines/, or beside a --results elsewhere."""
        return ARTEFACTS if self.results == RESULTS else self.results.parent / "artefacts"

    def done(self) -> bool:
        try:
            saved = json.loads(self.result_path.read_text())
        except (OSError, json.JSONDecodeError):
            return False
        return saved.get("asked_timesteps") == self.timesteps


def plan(runs: list[tuple[str, str]], seeds: list[int], timesteps: int | None,
         peers: bool, results: Path = RESULTS) -> list[Job]:
    """The jobs, seed by seed, each RhinoGym run followed by its peer's (same algorithm,
    same budget: the RhinoGym entry's n_timesteps unless --timesteps)."""
    from rhino_gym.agents.hyperparams import config

    jobs = []
    for seed in seeds:
        for env_id, algo in runs:
            budget = timesteps or config(env_id, algo).n_timesteps
            jobs.append(Job(env_id, algo, seed, budget, results=results))
            peer = PEERS.get(env_id)
            if peers and peer:
                config(peer, algo)  # a clear error now if the YAML lacks the peer
                jobs.append(Job(peer, algo, seed, budget, peer_of=env_id, results=results))
    return jobs


def run_one(job: Job, eval_episodes: int, progress: bool, curve_episodes: int = 5) -> dict:
    """Train and evaluate one job in this process and write its results."""
    from rhino_gym.agents.curve import write_curve
    from rhino_gym.agents.train import train, versions

    out = job.artefacts / job.name / f"seed{job.seed}"
    result = train(job.env_id, job.algo, seed=job.seed, timesteps=job.timesteps, out_dir=out,
                   eval_episodes=eval_episodes, progress_bar=progress, threads=1,
                   log_curve=not progress, curve_episodes=curve_episodes)
    evaluation = dict(result.evaluation or {})
    record = {"env": result.env_id, "algo": result.algo, "seed": job.seed,
              "timesteps": result.timesteps, "asked_timesteps": job.timesteps,
              "wall_seconds": result.wall_seconds, "peer_of": job.peer_of,
              "evaluation": evaluation, "curve": result.curve, "hyperparams": result.hyperparams,
              "versions": versions(), "model": _short(Path(result.model_path).resolve()),
              "finished": time.strftime("%Y-%m-%d %H:%M:%S")}
    job.result_path.parent.mkdir(parents=True, exist_ok=True)
    job.result_path.write_text(json.dumps(record, indent=2, default=str) + "\n")
    write_curve(result.curve, job.result_path.with_name(f"seed{job.seed}_curve.csv"))
    print(f"{job.env_id} {job.algo} seed {job.seed}: success "
          f"{evaluation.get('success_rate', float('nan')):.0%} on {eval_episodes} fresh seeds, "
          f"{result.wall_seconds / 60:.1f} min; {_short(job.result_path)}", flush=True)
    return record


def launch(job: Job, eval_episodes: int, quiet: bool,
           curve_episodes: int = 5) -> tuple[subprocess.Popen, Path | None]:
    """One job in a child process with one thread for torch and BLAS."""
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
           "OPENBLAS_NUM_THREADS": "1"}
    command = [sys.executable, str(Path(__file__).resolve()), "--one", job.env_id, job.algo,
               str(job.seed), str(job.timesteps), "--eval-episodes", str(eval_episodes),
               "--results", str(job.results), "--curve-episodes", str(curve_episodes)]
    if job.peer_of:
        command += ["--peer-of", job.peer_of]
    if quiet:
        command.append("--no-progress")
        log = job.artefacts / "logs" / f"{job.name}_seed{job.seed}.log"
        log.parent.mkdir(parents=True, exist_ok=True)
        with log.open("w") as stream:
            return subprocess.Popen(command, env=env, stdout=stream, stderr=subprocess.STDOUT,
                                    cwd=REPO), log
    return subprocess.Popen(command, env=env, cwd=REPO), None


def _short(path: Path) -> str:
    return os.path.relpath(path, REPO) if path.is_relative_to(REPO) else str(path)


def run_all(jobs: list[Job], n_jobs: int, eval_episodes: int, curve_episodes: int = 5) -> list[Job]:
    """Up to `n_jobs` children at once; the jobs that failed."""
    pending, running, failed = list(jobs), [], []
    quiet = n_jobs > 1
    while pending or running:
        while pending and len(running) < n_jobs:
            job = pending.pop(0)
            process, log = launch(job, eval_episodes, quiet, curve_episodes)
            running.append((job, process, log, time.perf_counter()))
            print(f"started {job.env_id} {job.algo} seed {job.seed} ({job.timesteps} steps)"
                  + (f"; log {_short(log)}" if log else ""), flush=True)
        time.sleep(0.5)
        for entry in list(running):
            job, process, log, start = entry
            if process.poll() is None:
                continue
            running.remove(entry)
            minutes = (time.perf_counter() - start) / 60
            if process.returncode == 0:
                print(f"finished {job.env_id} {job.algo} seed {job.seed} in {minutes:.1f} min",
                      flush=True)
            else:
                failed.append(job)
                print(f"FAILED {job.env_id} {job.algo} seed {job.seed} (exit "
                      f"{process.returncode})" + (f"; see {log}" if log else ""), flush=True)
    return failed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", action="append", help="a RhinoGym env id (repeatable; default: "
                        + ", ".join(e for e, _ in DEFAULT_RUNS) + ")")
    parser.add_argument("--algo", help="the algorithm for every --env (default: the baseline's, "
                        "else the first of sac, ppo, tqc with hyperparameters)")
    parser.add_argument("--seeds", type=int, nargs="+", default=list(SEEDS))
    parser.add_argument("--timesteps", type=int, help="the budget of every run (default: the "
                        "YAML's, the RhinoGym env's for its peer)")
    parser.add_argument("--eval-episodes", type=int, default=EVAL_EPISODES)
    parser.add_argument("--curve-episodes", type=int, default=5,
                        help="fixed seeds each learning-curve point replays")
    parser.add_argument("--jobs", type=int, default=1, help="runs at once (one process each)")
    parser.add_argument("--no-peers", action="store_true", help="skip the panda-gym peers")
    parser.add_argument("--force", action="store_true", help="run again what has results")
    parser.add_argument("--list", action="store_true", help="print the runs and stop")
    parser.add_argument("--report", action="store_true", help="only rebuild the table and plots")
    parser.add_argument("--no-report", action="store_true", help="do not rebuild them at the end")
    parser.add_argument("--results", type=Path, default=RESULTS, help="where the results go "
                        "(default baselines/results; the table goes into its parent's README.md)")
    parser.add_argument("--one", nargs=4, metavar=("ENV", "ALGO", "SEED", "TIMESTEPS"),
                        help=argparse.SUPPRESS)
    parser.add_argument("--peer-of", help=argparse.SUPPRESS)
    parser.add_argument("--no-progress", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    sys.path.insert(0, str(HERE))
    from report import write_report
    from rhino_gym.agents.hyperparams import AgentError, default_algo

    results = args.results.resolve()
    if args.report:
        write_report(results, results.parent / "README.md")
        return 0
    if args.one:
        env_id, algo, seed, timesteps = args.one
        run_one(Job(env_id, algo, int(seed), int(timesteps), args.peer_of, results),
                args.eval_episodes, progress=not args.no_progress,
                curve_episodes=args.curve_episodes)
        return 0
    if args.jobs < 1:
        parser.error(f"--jobs must be at least 1, not {args.jobs}")
    try:
        if args.env:
            baseline = dict(DEFAULT_RUNS)
            runs = [(e, args.algo or baseline.get(e) or default_algo(e)) for e in args.env]
        else:
            runs = [(e, args.algo or a) for e, a in DEFAULT_RUNS]
        jobs = plan(runs, args.seeds, args.timesteps, peers=not args.no_peers, results=results)
    except AgentError as exc:
        print(f"baselines/run.py: {exc}", file=sys.stderr)
        return 2
    todo = [job for job in jobs if args.force or not job.done()]
    for job in jobs:
        state = "to run" if job in todo else "done (results exist; --force runs it again)"
        print(f"{job.env_id:24} {job.algo:4} seed {job.seed}  {job.timesteps:>8} steps  {state}")
    if args.list:
        return 0
    failed = run_all(todo, args.jobs, args.eval_episodes, args.curve_episodes)
    if not args.no_report:
        write_report(results, results.parent / "README.md")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
