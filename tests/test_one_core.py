"""One simulator core: a program's commands move the arm count for count alike in-process and
over the serial line, because the env, the line and the grader all drive one Rig at one servo rate."""
from __future__ import annotations

import itertools

import gymnasium
import pytest
import serial

from rhino_gym.client import RhinoClient
from rhino_gym.controller import split_commands
from rhino_gym.controller.protocol import expects_reply
from rhino_gym.projects.grasp.reference.solution import grasp
from rhino_gym.projects.home.reference.solution import home
from rhino_gym.serial import Server, SimDevice, serve_in_thread

REFERENCES = [("RhinoGym/Grasp-v0", grasp, 5), ("RhinoGym/Home-v0", home, 8)]


def serve(env_id: str, seed: int):
    device = SimDevice.for_env(env_id, seed=seed, mode="fast")
    server = Server(device, pty=True)
    return device, server, serve_in_thread(server)


def run_over_the_pty(env_id: str, solve, seed: int):
    """The reference solution as a graded program runs it: a pyserial client on the pty."""
    device, server, thread = serve(env_id, seed)
    try:
        with RhinoClient(server.pty.path, timeout=5) as client:
            solve(client)
            client.env_command("~WAIT 500")  # the world after the program, as a grader sees it
            client.env_command("~TIME")  # every byte has been handled when this answers
    finally:
        server.stop()
        thread.join(5)
    record = device.rig.record
    schedule = [(time, [e.command for e in entries]) for time, entries in
                itertools.groupby(record.journal, key=lambda e: e.time)]
    result = (schedule, list(record.history), device.judge.is_success())
    device.close()
    return result


def replay_in_process(env_id: str, seed: int, schedule, end: float):
    """The same commands at the same sim times through gymnasium.make and env.step."""
    env = gymnasium.make(env_id, control_period=1 / 60, max_episode_steps=None)
    env.reset(seed=seed)
    rig = env.unwrapped.rig
    history = [(rig.time, tuple(rig.encoder_counts()))]
    pending = iter(schedule)
    upcoming = next(pending, None)
    while rig.time < end - 1e-9:
        commands = ""
        if upcoming is not None and abs(upcoming[0] - rig.time) < 1e-9:
            commands = "\r".join(upcoming[1])
            upcoming = next(pending, None)
        env.step(commands)
        history.append((rig.time, tuple(rig.encoder_counts())))
    assert upcoming is None, "every scheduled command was sent"
    success = env.unwrapped.judge.is_success()
    env.close()
    return history, success


def replay_over_the_pty(env_id: str, seed: int, schedule, end: float):
    """The same schedule as raw bytes on the pty, ~WAIT filling the gaps between commands."""
    device, server, thread = serve(env_id, seed)
    period = device.servo_period
    try:
        with serial.Serial(server.pty.path, timeout=5) as port:
            def now() -> float:
                port.write(b"~TIME\r")
                return float(port.readline().split()[1])

            def wait_until(time: float) -> None:
                periods = round((time - now()) / period)
                if periods > 0:
                    port.write(f"~WAIT {periods * period * 1000!r}\r".encode())
                    assert port.readline().startswith(b"~OK")

            for time, commands in schedule:
                wait_until(time)
                port.write(b"".join(c.encode("latin-1") + b"\r" for c in commands))
                replies = sum(expects_reply(c) for c in commands)
                assert len(port.read(replies)) == replies
            wait_until(end)
    finally:
        server.stop()
        thread.join(5)
    history, success = list(device.rig.record.history), device.judge.is_success()
    device.close()
    return history, success


@pytest.mark.parametrize("env_id,solve,seed", REFERENCES)
def test_the_same_schedule_gives_the_same_encoder_history_in_process_and_over_the_line(
        env_id, solve, seed):
    schedule, history, success = run_over_the_pty(env_id, solve, seed)
    assert success and len(schedule) > 15
    assert len({counts for _, counts in history}) > 10  # the arm really moved
    end = history[-1][0]
    in_process, success_in_process = replay_in_process(env_id, seed, schedule, end)
    assert in_process == history  # the same counts at the same sim times, every servo period
    again, success_again = replay_over_the_pty(env_id, seed, schedule, end)
    assert again == history
    assert success_in_process and success_again


def test_the_env_line_and_grader_share_the_robot_files_one_servo_rate(make_env):
    env = make_env("RhinoGym/Home-v0")
    device = SimDevice.for_env("RhinoGym/Home-v0")
    try:
        rate = env.unwrapped.robot.servo.rate
        assert env.unwrapped.rig.servo_period == device.servo_period == pytest.approx(1 / rate)
        assert env.unwrapped.control_period / device.servo_period == pytest.approx(3)
    finally:
        device.close()


def test_a_control_period_that_is_not_whole_servo_periods_is_refused():
    with pytest.raises(ValueError, match="whole number of servo periods"):
        gymnasium.make("RhinoGym/Home-v0", control_period=0.025)


def test_a_step_splits_its_commands_exactly_as_the_line_does():
    text = "D-45\rD?\n\r\nIA\r\nQA"
    assert split_commands(text) == ["D-45", "D?", "IA", "QA"]


def test_a_rig_refuses_a_robot_without_a_mark3_and_says_where_to_go():
    from rhino_gym.sim import Rig

    with pytest.raises(ValueError, match="Torque-v0"):
        Rig("planar2")


def test_an_environment_command_in_env_step_is_refused_with_a_pointer(make_env):
    env = make_env("RhinoGym/Home-v0")
    env.reset(seed=0)
    _, _, _, _, info = env.step("~RESET 3")
    assert "environment command" in info["protocol_errors"][0]
    assert "reset(seed=...)" in info["protocol_errors"][0]
