"""The physics the book teaches: coupling, stalls, thermal faults, pushed joints, switches."""
from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from rhino_gym.controller import CHANNELS


def degrees_moved(rig, command, seconds=1.5):
    rig.run(0.5)
    before = rig.world.arm_q()
    rig.send(command)
    rig.run(seconds)
    return np.degrees(rig.world.arm_q() - before)


def count_of(rig, channel):
    return math.degrees(rig.robot.motor(channel).rad_per_count)


def test_E10_moves_shoulder_up_and_elbow_down_and_keeps_pitch(rig):
    moved = degrees_moved(rig, "E10")
    tol = count_of(rig, "E")
    assert moved[1] == pytest.approx(1.135, abs=tol)
    assert moved[2] == pytest.approx(-1.135, abs=tol)
    assert moved[3] == pytest.approx(0.0, abs=tol)
    assert rig.controller.error("E") == 0


def test_D_minus_45_moves_the_elbow_by_5_1075_degrees(rig):
    moved = degrees_moved(rig, "D-45")
    assert moved[2] == pytest.approx(-5.1075, abs=count_of(rig, "D"))
    assert moved[1] == pytest.approx(0.0, abs=count_of(rig, "E"))
    assert rig.controller.error("D") == 0


def test_limit_switches_close_inside_their_windows_at_hard_home(rig):
    rig.run(0.2)
    assert rig.send("IA") == bytes([32 + 16 + 32])  # C, D, E, F closed; G, H open
    assert rig.send("JA") == bytes([32 + 4 + 8 + 16 + 32])  # A, B closed; inputs open
    window = rig.robot.motor("F").switch_window[1]
    rig.send(f"F{window}")
    rig.run(1.0)
    assert rig.send("IA")[0] & 8 == 0  # still inside at the window's edge
    rig.send("F1")
    rig.run(0.5)
    assert rig.send("IA")[0] & 8 == 8  # one count further: open
    rig.send("B-30")
    rig.run(1.0)
    assert rig.send("JA")[0] & 2 == 2


def test_pushed_joint_changes_its_encoder_and_the_controller_pushes_back(rig):
    rig.run(0.3)
    d = CHANNELS.index("D")
    start = rig.servo.counts[d]
    # 120 N down at the wrist is a little more than the elbow motor can hold (25 N m).
    rig.servo.pushes.append(("link4", (0.0, 0.0, -120.0)))
    errors = []
    for _ in range(6):  # 50 ms
        rig.run(rig.world.time_step)
        errors.append(rig.controller.error("D"))
    assert rig.servo.counts[d] != start  # the encoder saw the push
    assert abs(errors[-1]) > 3  # and the error grew
    assert rig.servo.targets[d] == start  # the motor still aims at where it was
    rig.servo.pushes.clear()
    rig.run(2.0)
    assert abs(rig.servo.counts[d] - start) <= 1  # the servo brought it back
    assert abs(rig.controller.error("D")) <= 1


def test_a_push_past_8_bits_saturates_the_counter_and_loses_the_excess(rig):
    rig.run(0.3)
    d = CHANNELS.index("D")
    rig.servo.pushes.append(("link4", (0.0, 0.0, -120.0)))
    rig.run(0.1)
    rig.servo.pushes.clear()
    assert rig.controller.tally.get("overflow", 0) >= 1
    rig.run(2.0)
    assert rig.controller.error("D") == 0
    assert rig.servo.counts[d] > 10  # the counts beyond -128 were lost: it settles off home


@pytest.mark.parametrize("signs", list(itertools.product([1, -1], repeat=3)))
def test_tool_tip_never_exceeds_25_cm_per_s(rig, signs):
    """Every motor at full speed at once, in each combination of directions."""
    rig.run(0.2)
    for channel, sign in zip("FEDC", (1, *signs)):
        rig.send(f"{channel}{sign * 95:+d}")
    rig.send("B95")
    fastest = 0.0
    for _ in range(120):
        rig.run(rig.world.time_step)
        fastest = max(fastest, rig.world.tool_speed())
    assert 2.0 < fastest <= 25.0


def grasp_env(make_env, seed=3):
    env = make_env("RhinoGym/Grasp-v0")
    env.reset(seed=seed)
    return env


def poll(env, command="A?", steps=1):
    replies = []
    for _ in range(steps):
        _, _, _, _, info = env.step(command)
        replies.append(info["replies"][0] - 32 if info["replies"] else None)
    return replies, info


def test_gripper_closing_on_a_block_stalls_with_a_steady_nonzero_error(make_env):
    env = grasp_env(make_env)
    env.step("A60")
    replies, info = poll(env, steps=30)  # 1.5 s
    steady = replies[-10:]
    assert min(steady) > 0 and len(set(steady)) == 1
    assert info["faults"]["stalled"] == "A" and "STALL:A" in info["status"]
    assert env.unwrapped.judge.block_held()
    env.step("AX")
    replies, info = poll(env, steps=4)
    assert info["faults"]["stalled"] == "" and max(replies) < 5
    assert env.unwrapped.judge.block_held()


@pytest.mark.parametrize("clear", ["AX", "A5", "QA"])
def test_a_stall_held_too_long_is_a_thermal_fault_cleared_by_stop_move_or_reset(make_env, clear):
    env = grasp_env(make_env)
    robot = env.unwrapped.robot
    env.step("A60")
    limit = robot.servo.stall_detect + robot.servo.thermal_limit
    steps = int((limit + 1.5) / 0.05)
    for _ in range(steps):
        _, reward, terminated, _, info = env.step("")
        if info["faults"]["thermal"]:
            break
    assert info["faults"]["thermal"] == "A" and "THERMAL:A" in info["status"]
    assert terminated and info["failure"] and reward == -1.0
    assert 5.0 <= info["time"] <= limit + 1.5
    assert any(kind == "thermal" for _, kind, _, _ in info["events"])
    _, _, _, _, info = env.step(clear)
    assert info["faults"]["thermal"] == ""
    assert any(kind == "stall-cleared" for _, kind, _, _ in info["events"])
