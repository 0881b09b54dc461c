"""The workcell file's input levels are what JA and KA read, in an env and over a real pty.

The input lines are the workcell's wiring, not the controller's state: an env's
reset (or `~RESET`) lays them out from the file, and `QA` leaves them alone.
"""
from __future__ import annotations

from pathlib import Path

import pytest
import serial

from rhino_gym.client import RhinoClient
from rhino_gym.controller import INQUIRY_LAYOUT, MarkIII, decode_inquiry
from rhino_gym.serial import Server, SimDevice, serve_in_thread
from rhino_gym.workcells import WORKCELL_DIR, load_workcell

LEVELS = (1, 0, 1, 1, 0, 1, 1, 0)  # inputs 2, 5 and 8 closed (low)
SHIPPED = "levels = [1, 1, 1, 1, 1, 1, 1, 1]"


def _cell_file(folder: Path, levels: str) -> Path:
    text = (WORKCELL_DIR / "default.toml").read_text()
    assert SHIPPED in text
    path = folder / "wired.toml"
    path.write_text(text.replace(SHIPPED, f"levels = {levels}"))
    return path


@pytest.fixture
def wired(tmp_path):
    """The default workcell with some input lines low, from a file of its own."""
    return _cell_file(tmp_path, str(list(LEVELS)))


def _inputs_read(reply: bytes) -> tuple[int, ...]:
    """Input levels 1..8 from the JA and KA reply bytes, by the protocol's bit layout."""
    bits = {**decode_inquiry("J", reply[0]), **decode_inquiry("K", reply[1])}
    return tuple(bits[number] for number in range(1, 9))


def _switches_read(reply: bytes) -> dict:
    ja = decode_inquiry("J", reply[0])
    return {name: ja[name] for name in INQUIRY_LAYOUT["J"] if isinstance(name, str)}


def _env_reply(env, action: str) -> bytes:
    obs, *_ = env.step(action)
    return obs.encode("latin-1")


def test_the_file_levels_are_loaded(wired):
    assert load_workcell(wired).inputs == LEVELS
    assert load_workcell("default").inputs == (1,) * 8


@pytest.mark.parametrize("levels, says", [
    ("[1, 0.5, 1, 1, 1, 1, 1, 1]", "0 or 1"), ("[1, 2, 1, 1, 1, 1, 1, 1]", "0 or 1"),
    ("[1, 1, 1]", "8 entries"), ('["open", 1, 1, 1, 1, 1, 1, 1]', "list of numbers"),
])
def test_bad_levels_are_refused_naming_the_key(tmp_path, levels, says):
    with pytest.raises(ValueError, match=rf"\[inputs\.levels\].*{says}"):
        load_workcell(_cell_file(tmp_path, levels))


def test_the_controller_refuses_bad_levels():
    controller = MarkIII()
    for bad in ([1] * 7, [1, 0, 1, 1, 1, 1, 1, 2]):
        with pytest.raises(ValueError, match="8 values of 0 or 1"):
            controller.wire_inputs(bad)
    assert controller.inputs == [1] * 8


def test_ja_and_ka_read_the_workcell_inputs_in_the_env(make_env, wired):
    env = make_env("RhinoGym/Manual-v0", workcell=str(wired))
    plain = make_env("RhinoGym/Manual-v0")
    env.reset(seed=0)
    plain.reset(seed=0)
    reply = _env_reply(env, "JA\rKA")
    open_reply = _env_reply(plain, "JA\rKA")
    assert len(reply) == 2 and _inputs_read(reply) == LEVELS
    assert _inputs_read(open_reply) == (1,) * 8
    assert _switches_read(reply) == _switches_read(open_reply)  # only the input bits differ
    assert reply != open_reply
    assert _env_reply(env, "QA\rJA\rKA") == reply  # a controller reset leaves the wiring
    env.reset(seed=3)
    assert _env_reply(env, "JA\rKA") == reply  # and so does a new episode


def test_ja_and_ka_read_the_workcell_inputs_over_a_pty(make_env, wired):
    env = make_env("RhinoGym/Manual-v0", workcell=str(wired))
    env.reset(seed=0)
    expected = _env_reply(env, "JA\rKA")
    device = SimDevice.for_env("RhinoGym/Manual-v0", seed=0, mode="fast")
    device.rig.use_workcell(load_workcell(wired))
    device.reset(0)
    srv = Server(device, pty=True)
    thread = serve_in_thread(srv)
    try:
        with serial.Serial(srv.pty.path, 9600, timeout=2.0) as port:
            port.write(b"JA\rKA\r")
            assert port.read(2) == expected
            port.write(b"QA\rJA\rKA\r")
            assert port.read(2) == expected
            rhino = RhinoClient(port)
            assert rhino.env_command("~RESET 5") == "~OK reset seed=5"
            inputs = rhino.inquire().inputs
            assert tuple(int(inputs[number]) for number in range(1, 9)) == LEVELS
            port.write(b"JA\rKA\r")
            assert port.read(2) == expected
    finally:
        srv.stop()
        thread.join(5)
        device.close()
