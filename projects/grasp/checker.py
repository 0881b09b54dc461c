"""GRASP checker: the world the program left: block held, stall detected and cleared, no thermal fault."""
from __future__ import annotations

from rhino_gym.grading import Report


def judge(device, run, report: Report, context: dict) -> None:
    env = device.env
    held = env.block_held()
    closure = env.world.finger_closure()
    if held:
        report.add("block held between the fingers", 1.0, 3.0, "Both fingers are on the block.")
    else:
        hint = ("The gripper is still open: close it with positive A moves." if closure < 0.2 else
                f"The fingers closed {closure:.2f} cm but are not both on the block.")
        report.add("block held between the fingers", 0.0, 3.0, hint)
    counts = env.controller.counts
    if env.stall_cleared:
        report.add("stall detected and cleared with AX", 1.0, 4.0,
                   "The gripper motor stalled on the block and AX cleared it.")
    elif env.stall_seen:
        report.add("stall detected and cleared with AX", 0.25, 4.0,
                   "The motor stalled on the block but the stall was never cleared with AX: poll "
                   "A? until the answer stays the same, then send AX.")
    else:
        report.add("stall detected and cleared with AX", 0.0, 4.0,
                   "The gripper motor never stalled: close it onto the block (A60, say) and keep "
                   "polling A? until the error stops changing.")
    if env.thermal_seen:
        report.add("no thermal fault", 0.0, 2.0,
                   f"The stalled motor overheated: clear the stall within "
                   f"{env.robot.servo.thermal_limit:g} s of it.")
    elif env.stall_seen:
        report.add("no thermal fault", 1.0, 2.0, "The motor never overheated.")
    else:
        report.add("no thermal fault", 0.0, 2.0, "No credit without a grasp.")
    errors = counts.get("protocol-error", 0)
    report.add("clean protocol", 1.0 if errors == 0 and device.commands else 0.0, 1.0,
               f"{device.commands} commands, {errors} refused by the controller.")
