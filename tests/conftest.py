"""Shared fixtures: the robot file, the simulator core (a Rig), envs."""
from __future__ import annotations

from pathlib import Path

import gymnasium
import pytest

import rhino_gym  # noqa: F401  (registers the envs)
from rhino_gym.robots import load_robot
from rhino_gym.sim import Rig
from rhino_gym.workcells import load_workcell


@pytest.fixture(scope="session")
def robot():
    return load_robot()


@pytest.fixture(scope="session")
def workcell():
    return load_workcell()


class TestRig(Rig):
    """The simulator core with two shorthands for physics tests."""

    __test__ = False  # not a test class, for pytest

    def run(self, seconds: float) -> None:
        self.advance(seconds)

    def send(self, command: str) -> bytes:
        result = self.execute(command)
        assert result.error is None, result.error
        return result.reply


@pytest.fixture
def rig(robot, workcell):
    r = TestRig(robot, workcell)
    r.reset()
    yield r
    r.close()


@pytest.fixture
def make_env():
    made = []

    def factory(env_id: str, **kwargs):
        env = gymnasium.make(env_id, **kwargs)
        made.append(env)
        return env

    yield factory
    for env in made:
        env.close()


def module_of(path: Path, name: str):
    """A Python file imported as a module under `name` (a reference solution, a benchmark),
    with its folder on sys.path while it loads, as `python path` has it (so a benchmark finds
    benchmarks/_results.py)."""
    import importlib.util
    import sys

    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    folder = str(Path(path).resolve().parent)
    sys.path.insert(0, folder)
    try:
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(folder)
    return module


def reference_solution(project: str) -> Path:
    """A project's reference solution (in the repo only: it is not in the wheel)."""
    path = Path(__file__).resolve().parents[1] / "projects" / project / "reference" / "solution.py"
    if not path.is_file():
        raise FileNotFoundError(f"no reference solution for {project} at {path}")
    return path


def _grade_one(job: tuple) -> tuple[float, dict]:
    """One seed of a serial project's reference, in a worker process (see grade_seeds)."""
    from rhino_gym.grading.inprocess import grade_in_process
    from rhino_gym.grading.report import load_submission

    project, path, seed, measure = job
    kept: dict = {}

    def keep(device, context):
        if measure is not None:
            kept.update(measure(device, context))

    return grade_in_process(project, load_submission(path), seed, keep=keep).score, kept


def grade_seeds(project: str, path: Path, seeds, measure=None) -> dict[int, tuple[float, dict]]:
    """A reference's grade on many seeds, two processes at a time (the suite runs on two
    cores, one test at a time): {seed: (score, what `measure(device, context)` returned)}.
    `measure` must be a module-level function (it crosses to the workers)."""
    import os
    from concurrent.futures import ProcessPoolExecutor

    seeds = list(seeds)
    with ProcessPoolExecutor(max_workers=max(1, min(2, os.cpu_count() or 1))) as pool:
        results = pool.map(_grade_one, [(project, str(path), seed, measure) for seed in seeds])
        return dict(zip(seeds, results))


def seed_sweep(count: int = 50) -> list:
    """Seeds 0..count-1 as two parameters of one sweep: seed 0 in the fast tier (make test),
    the others marked slow (make test-all runs both)."""
    return [pytest.param(range(1), id="seed0"),
            pytest.param(range(1, count), id=f"seeds1-{count - 1}", marks=pytest.mark.slow)]
