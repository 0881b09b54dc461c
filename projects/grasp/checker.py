"""GRASP checker: the grasp must be detected by polling `A?`, then cleared with `AX`.

The project teaches detecting a grasp from the error counter, so the record of
what the program asked is judged, not only the world it left: a program that
closes the gripper, waits a fixed time and sends `AX` ends with the block held
but has detected nothing, and earns nothing.
"""
from __future__ import annotations

from rhino_gym.controller.protocol import decode_question
from rhino_gym.grading.project import Outcome
from rhino_gym.grading.report import Report

DETECTED, CLEARED, HELD, THERMAL, PROTOCOL = (
    "grasp detected by polling A?", "stall cleared with AX after detecting it",
    "block held between the fingers", "no thermal fault", "clean protocol")
RUBRIC = ((DETECTED, 3.0), (CLEARED, 3.0), (HELD, 2.0), (THERMAL, 1.0), (PROTOCOL, 1.0))
POINTS = dict(RUBRIC)
STEADY_ANSWERS = 2  # equal nonzero A? answers in a row: the error has stopped changing ...
STEADY_SPAN = 0.1  # ... over at least this much sim time (two polls in one breath show nothing)
NO_DETECTION = "No credit: GRASP is about detecting the grasp by polling A? (see above)."


def detection_time(journal, channel: str = "A") -> float | None:
    """Sim time at which `A?` had answered the same nonzero error at least twice in a row, over
    at least STEADY_SPAN of sim time, with no `AX` between: when a polling program could know
    that the fingers had stopped on the block (the motor was driven, the encoder did not move)."""
    question, stop = f"{channel}?", f"{channel}X"
    last, run, since = None, 0, 0.0
    for entry in journal:
        if entry.command == stop:
            last, run = None, 0
            continue
        if entry.command != question or entry.error or not entry.reply:
            continue
        value = decode_question(entry.reply[0])
        if value == last and value > 0:
            run += 1
        else:
            last, run, since = value, 1, entry.time
        if run >= STEADY_ANSWERS and entry.time - since >= STEADY_SPAN - 1e-9:
            return entry.time
    return None


def first_stop_after(journal, time: float, channel: str = "A") -> float | None:
    return next((e.time for e in journal if e.command == f"{channel}X" and e.time >= time), None)


def judge(outcome: Outcome, report: Report) -> None:
    rig, grasp = outcome.rig, outcome.judge
    journal = rig.record.journal
    detected = detection_time(journal)
    if rig.record.dropped:
        detected = None
        why = (f"Your program sent more than {len(journal):,} commands: the grader could not "
               "follow them all, so nothing it did can be credited.")
    elif detected is None:
        polls = sum(1 for e in journal if e.command == "A?")
        why = (f"Your program asked A? {polls} times, but never saw two equal nonzero answers in a "
               f"row, at least {STEADY_SPAN:g} s apart, before AX: close the gripper (A60), then "
               "poll A? until the answer stops changing; that is the grasp.")
    else:
        why = (f"By t = {detected:.2f} s A? had answered the same nonzero error for at least "
               f"{STEADY_SPAN:g} s: the fingers had stopped on the block.")
    report.add(DETECTED, 1.0 if detected is not None else 0.0, POINTS[DETECTED], why)
    if detected is None:
        for name in (CLEARED, HELD, THERMAL, PROTOCOL):
            report.add(name, 0.0, POINTS[name], NO_DETECTION)
        return
    stop = first_stop_after(journal, detected)
    if grasp.stall_cleared and stop is not None and grasp.cleared_time is not None:
        report.add(CLEARED, 1.0, POINTS[CLEARED],
                   f"AX at t = {stop:.2f} s cleared the stall, {stop - detected:.2f} s after you "
                   "saw it.")
    elif stop is None:
        report.add(CLEARED, 0.0, POINTS[CLEARED], "You detected the grasp but never sent AX: the "
                   "stalled motor keeps pushing until it overheats.")
    else:
        report.add(CLEARED, 0.0, POINTS[CLEARED], f"AX at t = {stop:.2f} s did not clear a stall "
                   "(the controller declares one after 0.25 s of a steady error).")
    closure = rig.world.finger_closure()
    if grasp.block_held():
        report.add(HELD, 1.0, POINTS[HELD], "Both fingers are on the block.")
    else:
        report.add(HELD, 0.0, POINTS[HELD],
                   "The gripper is open at the end: something moved it off the block."
                   if closure < 0.2 else
                   f"The fingers closed {closure:.2f} cm but are not both on the block.")
    if grasp.thermal_seen:
        report.add(THERMAL, 0.0, POINTS[THERMAL], f"The stalled motor overheated: clear the stall "
                   f"within {rig.robot.servo.thermal_limit:g} s of it.")
    else:
        report.add(THERMAL, 1.0, POINTS[THERMAL], "The motor never overheated.")
    refused = [e for e in journal if e.error]
    report.add(PROTOCOL, 0.0 if refused else 1.0, POINTS[PROTOCOL],
               f"{outcome.commands} commands, {len(refused)} refused by the controller.")
