"""A serial project's grade for a program run in this process, on the grader's own device.

For the references' 50-seed runs, the tests and the benchmarks: the same
SimDevice grade_serial serves (fast mode, the project's profile of
environment commands, its hidden seed's layout), the same stdin, the same
settling time and the same judge, with the program called here over a
DeviceLine instead of run in the sandbox behind a pty. Graded submissions
always go through the sandboxed grader (rhino_gym.grading.grader.grade).
"""
from __future__ import annotations

from typing import Any, Callable

from rhino_gym.grading.grader import projects
from rhino_gym.grading.project import Outcome
from rhino_gym.grading.report import Report, RunResult
from rhino_gym.serial.device import SimDevice
from rhino_gym.serial.envcommands import CommandProfile
from rhino_gym.serial.inprocess import DeviceLine

SETTLE = 0.5  # s of sim time after the program, as grade_serial lets the world settle


def grade_in_process(project: str, program: Any, seed: int,
                     keep: Callable[[SimDevice, dict], None] | None = None) -> Report:
    """Judge `program.<project>(line, job)` (e.g. `program.pick(line, job)`) run here on the
    grader's SimDevice for `project` at `seed`; `job` is the text the grader would put on
    its stdin. `keep(device, context)`, if given, sees the device and the hidden context
    after the judge, before the device closes. The run counts as clean (exit 0): an
    exception from the program propagates."""
    spec = projects()[project]
    if spec.kind != "serial":
        raise ValueError(f"{project} is a functions project: its checker grades it in-process")
    device = SimDevice.for_env(spec.env_id, seed=seed, mode="fast",
                               profile=CommandProfile(spec.env_commands))
    try:
        stdin, context = spec.stdin(seed) if spec.stdin else (b"", {})
        getattr(program, spec.name)(DeviceLine(device), stdin.decode("utf-8"))
        device.wait(SETTLE)
        report = Report(spec.name.upper())
        spec.judge(Outcome(device.rig, device.judge, RunResult(0, False, False, "", 0, 0.0),
                           device.commands, device.first_success, context), report)
        if keep is not None:
            keep(device, context)
        return report
    finally:
        device.close()


__all__ = ["grade_in_process"]
