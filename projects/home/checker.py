"""HOME checker: every axis at hard home within a few counts, in time, without overflow."""
from __future__ import annotations

from rhino_gym.envs.home import HOME_TOLERANCE
from rhino_gym.grading import Report

TIME_LIMIT_SIM = 60.0  # s of sim time to be homed in


def judge(device, run, report: Report, context: dict) -> None:
    env = device.env
    offsets = env.home_offsets()
    lines, earned = [], 0.0
    for motor, offset in zip(env.robot.motors, offsets):
        if abs(offset) <= HOME_TOLERANCE:
            earned += 1
            lines.append(f"{motor.channel}: {offset:+d} counts from hard home, ok")
        elif abs(offset) <= 3 * HOME_TOLERANCE:
            earned += 0.5
            lines.append(f"{motor.channel}: {offset:+d} counts from hard home (within "
                         f"{3 * HOME_TOLERANCE}: half credit; stop at the middle of the switch window)")
        else:
            lines.append(f"{motor.channel}: {offset:+d} counts from hard home: not homed")
    report.add("every axis at hard home", earned / len(offsets), 6.0, "\n".join(lines))
    success = env.is_success()
    report.add("switches closed and errors drained", 1.0 if success else 0.0, 1.0,
               "All switches closed, every error counter drained." if success else
               f"Status at the end: {env.status()}")
    overflows = env.controller.counts.get("overflow", 0)
    moved = any(env.encoder_counts())
    if not moved:
        report.add("no error-counter overflow", 0.0, 1.0, "The arm never moved.")
    else:
        report.add("no error-counter overflow", 1.0 if overflows == 0 else 0.0, 1.0,
                   "No move overflowed the 8-bit counters." if overflows == 0 else
                   f"{overflows} moves overflowed an error counter and were refused: send long "
                   "moves in pieces and let each drain.")
    first = device.first_success
    in_time = first is not None and first <= TIME_LIMIT_SIM
    report.add("homed in time", 1.0 if in_time else 0.0, 1.0,
               f"Homed after {first:.1f} s of sim time (limit {TIME_LIMIT_SIM:g} s)."
               if first is not None else "The arm never reached hard home.")
    report.add("program ran cleanly", 1.0 if run.clean else 0.0, 1.0, run.describe())
