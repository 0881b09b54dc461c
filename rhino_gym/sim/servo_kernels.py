"""The servo's per-period arithmetic as straight-line Python generated from the robot data file.

The servo runs 60 times a sim second in every env and behind the serial line,
so its Python is the env's main overhead beside the physics. Loops over
motor tuples, closures and list building cost more than the arithmetic; a
function written out once per robot, with its numbers inlined, the
coupling's zeros skipped and each motor angle named once, does the same work
in a fraction of the time. period_kernel does a whole period in one call
(after the physics' substeps the interpreter runs cold, so fewer calls and
objects count for more than the operations). Each expression is the plain
formula's, term for term in the same order, so the results are identical
(tests/test_fast_paths.py). The source is built from numbers of the
(validated) robot file only.
"""
from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from rhino_gym.controller import CHANNELS
from rhino_gym.robots import RobotSpec

CM = 0.01  # the fingers' joints are in metres

# (joint states from p.getJointStates, last counts, switch flags to set) ->
# (counts by channel A..H, counts moved since the last counts, motor angles, joint positions)
SenseKernel = Callable[[Sequence[tuple], Sequence[int], list[bool]],
                       tuple[list[int], list[int], tuple[float, ...], list[float]]]
# (motor angles, counts, drive errors, positions, 1/period) -> joint speeds
DriveKernel = Callable[[Sequence[float], Sequence[int], Sequence[int], Sequence[float], float],
                       list[float]]
# (motor angles, target counts, positions, 1/period) -> joint speeds
CommandKernel = Callable[[Sequence[float], Sequence[float], Sequence[float], float], list[float]]
# (joint states, last counts, switch flags, controller.process, controller.drive, dt, 1/period)
# -> (counts, drive, motor angles, joint positions, joint speeds)
PeriodKernel = Callable[..., tuple[list[int], list[int], tuple[float, ...], list[float],
                                   list[float]]]


def _terms(row: np.ndarray, name: str) -> list[str]:
    return [f"{name}{k}" if v == 1.0 else f"-{name}{k}" if v == -1.0 else f"{v!r}*{name}{k}"
            for k, v in enumerate(row) if v != 0]


def _sum(terms: list[str]) -> str:
    """The terms added left to right, as Python evaluates `a + b - c`."""
    return " ".join([terms[0]] + [f"- {t[1:]}" if t.startswith("-") else f"+ {t}"
                                  for t in terms[1:]]) if terms else "0.0"


def _linear(matrix: np.ndarray, name: str) -> list[str]:
    """Expressions of matrix @ name, one per row, zeros skipped."""
    return [_sum(_terms(row, name)) for row in np.asarray(matrix, dtype=float)]


def _named_linear(matrix: np.ndarray, name: str, out: str) -> tuple[list[str], list[str]]:
    """matrix @ name as assignments to out0, out1, ...: a row that is one input is that input's
    name (no assignment), and a row that begins with an earlier row's terms adds the rest to
    that row's name. Python adds left to right, so `x1 + x2 + x3` is `(x1 + x2) + x3`: the
    same operations on the same numbers as the expressions of `_linear`."""
    lines, names, done = [], [], []
    for k, row in enumerate(np.asarray(matrix, dtype=float)):
        terms = _terms(row, name)
        if len(terms) == 1 and not terms[0].startswith("-") and "*" not in terms[0]:
            names.append(terms[0])
            done.append((terms, terms[0]))
            continue
        head, rest = max(((t, n) for t, n in done if terms[:len(t)] == t and len(t) > 1),
                         key=lambda item: len(item[0]), default=((), None))
        expression = _sum([rest, *terms[len(head):]]) if rest else _sum(terms)
        lines.append(f"    {out}{k} = {expression}")
        names.append(f"{out}{k}")
        done.append((terms, f"{out}{k}"))
    return lines, names


def _round(name: str, expression: str) -> list[str]:
    """Lines that set `name` to `expression` rounded to the nearest count, ties away from zero
    (as kinematics.round_count); the expression is evaluated once."""
    return [f"    v = {expression}",
            f"    {name} = int(v + 0.5) if v >= 0 else -int(0.5 - v)"]


def _compile(source: str, name: str):
    namespace: dict = {}
    exec(compile(source, f"<servo kernel {name}>", "exec"), namespace)  # noqa: S102 - numbers only
    return namespace[name]


def _sense_lines(robot: RobotSpec) -> tuple[list[str], list[str], int, list[str]]:
    """Lines from joint states to positions x, motor angles, counts c (by channel index) and
    the switch flags; the count expressions by channel; how many joints are read; the names
    of the motor angles."""
    n = len(robot.motors)
    joints = n + (2 if robot.gripper is not None else 0)
    lines = [f"    x{k} = states[{k}][0]" for k in range(joints)]
    angle_lines, angles = _named_linear(robot.coupling, "x", "p")
    lines += angle_lines
    counts = ["0"] * len(CHANNELS)
    for k, motor in enumerate(robot.motors):
        home = float(robot.phi_home[motor.axis - 1])
        channel = CHANNELS.index(motor.channel)
        offset = angles[k] if home == 0.0 else f"({angles[k]} - {home!r})"  # x - 0.0 is x
        lines += _round(f"c{channel}", f"{offset} * {1 / motor.rad_per_count!r}")
        counts[channel] = f"c{channel}"
    grip = robot.gripper
    if grip is not None:
        channel = CHANNELS.index(grip.channel)
        lines += _round(f"c{channel}", f"(x{n} + x{n + 1}) * {0.5 / (grip.cm_per_count * CM)!r}")
        counts[channel] = f"c{channel}"
    windows = [(m.channel, m.switch_window) for m in robot.motors]
    if grip is not None:
        windows.append((grip.channel, grip.switch_window))
    for channel, (low, high) in windows:
        index = CHANNELS.index(channel)
        lines.append(f"    closed[{index}] = {low!r} <= c{index} <= {high!r}")
    return lines, counts, joints, angles


def _command_lines(robot: RobotSpec, angle, target, position) -> tuple[list[str], list[str]]:
    """Lines that give each motor the speed landing it on its target count one period from
    now, capped at its speed and zero against its stop, then joint speeds q' = C^-1 phi';
    each finger moves toward the gripper's target the same way. `angle(k)`, `target(channel)`
    and `position(joint)` are the expressions of motor k's angle, a channel's target count and
    a joint's position. Returns the lines and the joint speeds' expressions."""
    n = len(robot.motors)
    lines = []
    for k, motor in enumerate(robot.motors):
        home = float(robot.phi_home[motor.axis - 1])
        channel = CHANNELS.index(motor.channel)
        vmax, (low, high) = motor.max_speed, motor.limits
        a = angle(k)
        if not a.isidentifier():
            lines.append(f"    a = {a}")
            a = "a"
        lines += [f"    r{k} = ({home!r} + {target(channel)} * {motor.rad_per_count!r} - {a}) * inv",
                  f"    if r{k} > {vmax!r}: r{k} = {vmax!r}",
                  f"    elif r{k} < {-vmax!r}: r{k} = {-vmax!r}"]
        stops = []  # the speed is zero against a stop
        if math.isfinite(high):
            stops += [f"    if r{k} > 0:", f"        if {a} >= {high!r}: r{k} = 0.0"]
        if math.isfinite(low):
            stops += [f"    {'el' if stops else ''}if r{k} < 0:", f"        if {a} <= {low!r}: r{k} = 0.0"]
        lines += stops
    out = _linear(robot.coupling_inverse, "r")
    grip = robot.gripper
    if grip is not None:
        goal_per_count, vmax = grip.cm_per_count * CM, grip.max_speed * CM
        lines.append(f"    g = {target(CHANNELS.index(grip.channel))} * {goal_per_count!r}")
        for f, index in enumerate((n, n + 1)):
            lines += [f"    f{f} = (g - {position(index)}) * inv",
                      f"    if f{f} > {vmax!r}: f{f} = {vmax!r}",
                      f"    elif f{f} < {-vmax!r}: f{f} = {-vmax!r}"]
        out += ["f0", "f1"]
    return lines, out


def sense_kernel(robot: RobotSpec) -> SenseKernel:
    """One servo period's reading: joint states (p.getJointStates' tuples, as they come) ->
    encoder counts by channel A..H, the counts each moved since `old`, the motor angles
    phi = C q and the joint positions (q1..q5, then the fingers); each limit switch's flag
    in `closed` is set from its window."""
    lines, counts, joints, angles = _sense_lines(robot)
    moved = [f"{name} - old[{index}]" if name != "0" else "0" for index, name in enumerate(counts)]
    lines.append(f"    return ([{', '.join(counts)}], [{', '.join(moved)}], "
                 f"({', '.join(angles)},), "
                 f"[{', '.join(f'x{k}' for k in range(joints))}])")
    return _compile("\n".join(["def sense(states, old, closed):", *lines]), "sense")


def command_kernel(robot: RobotSpec) -> CommandKernel:
    """(motor angles, target counts by channel, positions, 1/period) -> joint speeds."""
    lines, out = _command_lines(robot, lambda k: f"phi[{k}]", lambda c: f"t[{c}]",
                                lambda j: f"x[{j}]")
    lines = ["def command(phi, t, x, inv):", *lines, f"    return [{', '.join(out)}]"]
    return _compile("\n".join(lines), "command")


def drive_kernel(robot: RobotSpec) -> DriveKernel:
    """command_kernel with the targets counts + drive formed inline (whole counts, no load
    deflecting them): the speeds set again when commands change the drive between periods."""
    lines, out = _command_lines(robot, lambda k: f"phi[{k}]", lambda c: f"(n[{c}] + d[{c}])",
                                lambda j: f"x[{j}]")
    lines = ["def drive(phi, n, d, x, inv):", *lines, f"    return [{', '.join(out)}]"]
    return _compile("\n".join(lines), "drive")


def period_kernel(robot: RobotSpec) -> PeriodKernel:
    """A whole servo period without loads, in one call: sense_kernel's reading, then
    `process(dt, moved)` (the controller's bookkeeping; None: none, as after a reset), then
    `drive()`, then command_kernel's speeds toward counts + drive. The same arithmetic in
    the same order as those two kernels, with no lists in between."""
    sense, counts, joints, angles = _sense_lines(robot)
    moved = [f"{name} - old[{index}]" if name != "0" else "0" for index, name in enumerate(counts)]
    command, out = _command_lines(robot, angles.__getitem__, lambda c: f"({counts[c]} + d[{c}])",
                                  lambda j: f"x{j}")
    lines = ["def period(states, old, closed, process, drive, dt, inv):", *sense,
             "    if process is not None:",
             f"        process(dt, [{', '.join(moved)}])",
             "    d = drive()", *command,
             f"    return ([{', '.join(counts)}], d, ({', '.join(angles)},), "
             f"[{', '.join(f'x{k}' for k in range(joints))}], [{', '.join(out)}])"]
    return _compile("\n".join(lines), "period")
