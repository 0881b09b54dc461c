"""Command mode: keys jog motors and toggle status fields, in a real terminal (a pty)."""
from __future__ import annotations

import os
import pty
import re
import select
import subprocess
import sys
import time

import gymnasium

from rhino_gym.teach import handle_key, key_command


def test_key_map_matches_the_manual_project():
    assert key_command("1") == "F+10" and key_command("q") == "F-10"
    assert key_command("6") == "A+10" and key_command("y") == "A-10"
    assert key_command("z") == "QA" and key_command("?") is None
    env = gymnasium.make("RhinoGym/Manual-v0")
    env.reset(seed=0)
    assert handle_key(env, "T") == ("", True)
    assert env.unwrapped.status_options.time is False
    assert handle_key(env, "x")[1] is False
    env.close()


def read_until(fd, needle: bytes, timeout: float = 20.0) -> bytes:
    seen = bytearray()
    deadline = time.monotonic() + timeout
    while needle not in seen and time.monotonic() < deadline:
        if select.select([fd], [], [], 0.1)[0]:
            try:
                seen += os.read(fd, 65536)
            except OSError:
                break
    return bytes(seen)


def test_teach_in_a_terminal_jogs_and_toggles(tmp_path):
    master, slave = pty.openpty()
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    process = subprocess.Popen([sys.executable, "-m", "rhino_gym.cli", "teach", "--terminal"],
                               stdin=slave, stdout=slave, stderr=slave, env=env)
    os.close(slave)
    try:
        assert b"1/q F (base)" in read_until(master, b"1/q F (base)")
        read_until(master, b"t=")
        os.write(master, b"111")  # three jogs of F: its error counter shows them draining
        jogged = read_until(master, b"F+0 G", timeout=10)
        assert re.search(rb"F\+[1-9]\d? G", jogged), jogged[-400:]
        os.write(master, b"T")  # time off
        time.sleep(0.3)
        later = read_until(master, b"never", timeout=0.5)
        assert later and b"t=" not in later.split(b"\r")[-1]
        os.write(master, b"x")
        process.wait(10)
    finally:
        if process.poll() is None:
            process.kill()
        os.close(master)
    assert process.returncode == 0


def test_the_gui_keys_jog_and_quit(monkeypatch):
    """run_gui's loop without a display: the keys come from rhino_gym.sim.gui, stubbed."""
    import pybullet as p

    from rhino_gym import teach
    from rhino_gym.sim import gui

    env = gymnasium.make("RhinoGym/Manual-v0")
    env.reset(seed=0)
    client = env.unwrapped.rig.world.client
    keys_pressed = gui.keys_pressed
    assert keys_pressed(client) == []  # a DIRECT client has no keyboard: nothing pressed
    presses = iter([["1", "1"], [], ["x", "1"]])
    monkeypatch.setattr(gui, "keys_pressed", lambda cid: next(presses))
    monkeypatch.setattr(teach.time, "sleep", lambda seconds: None)
    sent = []
    step = env.step
    monkeypatch.setattr(env, "step", lambda commands: sent.append(commands) or step(commands))
    assert teach.run_gui(env) == 0
    assert sent == ["F+10\rF+10", ""]  # the x quits before the 1 after it is sent
    env.close()
    assert keys_pressed(client) is None and not p.isConnected(client)  # the window closed
