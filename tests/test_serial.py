"""Real pyserial clients over a real pty and a real TCP socket, against the server in a thread."""
from __future__ import annotations

import random
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import serial

from rhino_gym.client import RhinoClient
from rhino_gym.controller import MarkIII, ProtocolError, ServoTiming, parse
from rhino_gym.serial import Server, SimDevice, serve_in_thread

HOME_IA, HOME_JA, HOME_KA = 32 + 16 + 32, 32 + 4 + 8 + 16 + 32, 32 + 15


@pytest.fixture
def server():
    device = SimDevice.for_env("RhinoGym/Manual-v0", seed=0, mode="fast")
    srv = Server(device, pty=True, tcp_port=0)
    thread = serve_in_thread(srv)
    yield srv
    srv.stop()
    thread.join(5)
    device.close()


def open_pty(srv, timeout=2.0):
    from rhino_gym.client import _open

    return _open(srv.pty.path, timeout)  # 7E2, or 8N1 where the kernel refuses 7E2 on a pty


def open_tcp(srv, timeout=2.0):
    return serial.serial_for_url(f"socket://127.0.0.1:{srv.listener.port}", timeout=timeout)


# every command form, with the reply the controller must send (b"" for none)
EXCHANGES = [
    (b"IA\r", bytes([HOME_IA])), (b"JA\r", bytes([HOME_JA])), (b"KA\r", bytes([HOME_KA])),
    (b"G-45\r", b""), (b"G?\r", bytes([32 + 45])), (b"G+5\r", b""), (b"G?\r", bytes([32 + 40])),
    (b"GX\r", b""), (b"G?\r", b" "), (b"H95\r", b""), (b"H30\r", b""), (b"H?\r", bytes([127])),
    (b"LA\r", b""), (b"MA\r", b""), (b"NA\r", b""), (b"OA\r", b""), (b"P3A\r", b""),
    (b"R3A\r", b""), (b"D-96\r", b""), (b"d-45\r", b""), (b"ZZ\r", b""), (b"H?\n", bytes([127])),
    (b"QA\r\n", b""), (b"H?\r", b" "), (b"A?\r", b" "),
]


@pytest.mark.parametrize("transport", ["pty", "tcp"])
def test_every_controller_command_byte_exact(server, transport):
    port = open_pty(server) if transport == "pty" else open_tcp(server)
    with port:
        for sent, expected in EXCHANGES:
            port.write(sent)
            if expected:
                assert port.read(len(expected)) == expected, sent
        port.write(b"KA\r")  # nothing stray arrived from the replyless commands
        assert port.read(2) == bytes([HOME_KA])
    assert server.device.rig.controller.outputs[2] is False


def test_pty_is_raw_no_echo_and_cr_passes_unchanged(server):
    import termios

    with open_pty(server, timeout=0.3) as port:
        port.write(b"LA\r")
        assert port.read(10) == b""  # no echo of what was sent
        attributes = termios.tcgetattr(port.fd)
    assert not attributes[3] & termios.ECHO


def test_close_and_reopen_carries_on_where_it_left_off(server):
    with open_pty(server) as port:
        port.write(b"G20\rP5A\r")
        port.write(b"G?\r")
        assert port.read(1) == bytes([52])
    with open_pty(server) as port:  # the same line, the same controller
        port.write(b"G?\r")
        assert port.read(1) == bytes([52])
    with open_tcp(server) as port:
        port.write(b"G-4\rG?\r")
        assert port.read(1) == bytes([48])
    with open_tcp(server) as port:
        port.write(b"G?\r")
        assert port.read(1) == bytes([48])
    assert server.device.rig.controller.outputs[4] is True


def flood_commands(count: int, seed: int = 7) -> list[bytes]:
    """Valid commands with predictable replies (spare channels, input lines) mixed with garbage."""
    rng = random.Random(seed)
    valid = ["G{:+d}", "H{:+d}", "G?", "H?", "GX", "HX", "KA", "P{}A", "R{}A", "LA", "MA", "NA",
             "OA"]
    out = []
    while len(out) < count:
        if rng.random() < 0.6:
            text = rng.choice(valid)
            text = text.format(rng.randint(-95, 95)) if "{:+d}" in text else text.format(
                rng.randint(1, 8)) if "{}" in text else text
        else:
            text = "".join(rng.choice("ABCDEFGHXYZ?+-0123456789 #$%q") for _ in range(rng.randint(1, 8)))
            try:
                parse(text)
                continue  # accidentally valid: leave it out, its reply may depend on physics
            except ProtocolError:
                pass
        out.append(text.encode("ascii") + rng.choice([b"\r", b"\n", b"\r\n"]))
    return out


@pytest.mark.slow
def test_flood_of_100000_commands_none_lost_or_reordered(server):
    commands = flood_commands(100_000)
    model = MarkIII("ABCDEF", ServoTiming())
    expected = b"".join(model.execute(c.rstrip(b"\r\n").decode()).reply for c in commands)
    received = bytearray()
    with open_pty(server, timeout=5) as port:
        def write_all():
            for i in range(0, len(commands), 500):
                port.write(b"".join(commands[i:i + 500]))

        writer = threading.Thread(target=write_all)
        writer.start()
        while len(received) < len(expected):
            chunk = port.read(min(65536, len(expected) - len(received)))
            if not chunk:
                break
            received += chunk
        writer.join()
        assert bytes(received) == expected
        port.write(b"KA\r")  # the server is alive after it
        assert port.read(1) == bytes([HOME_KA])
    sent = sum(1 for c in commands if c.strip(b" \t\r\n"))  # blank lines are not commands
    assert server.device.commands >= sent


def test_a_second_tcp_client_is_refused_clearly_and_the_first_goes_on(server):
    with open_tcp(server) as first:
        first.write(b"G7\rG?\r")
        assert first.read(1) == bytes([39])
        with socket.create_connection(("127.0.0.1", server.listener.port), timeout=2) as raw:
            assert b"busy" in raw.recv(200)  # told why, then closed
            assert raw.recv(200) == b""
        with open_tcp(server, timeout=0.5) as second:  # pyserial drains on open: just the close
            try:
                second.write(b"G?\r")
                answer = second.read(1)
            except serial.SerialException:
                answer = b""
            assert answer in (b"", b"~")  # never a controller reply
        first.write(b"G?\r")
        assert first.read(1) == bytes([39])
    assert server.refused == 2
    with open_tcp(server) as third:  # once the first has gone, the line is free
        third.write(b"G?\r")
        assert third.read(1) == bytes([39])


def test_environment_commands_over_the_line(server, tmp_path):
    server.device.picture_dir = tmp_path.resolve()  # `serve --picture-dir`: files only in there
    with RhinoClient(open_pty(server)) as rhino:
        assert rhino.env_command("~HELP").startswith("~OK")
        blocks = rhino.blocks()
        assert [b["name"] for b in blocks] == ["red", "green", "blue"]
        assert blocks[0]["position"][:2] == pytest.approx((30.0, 0.0), abs=0.05)
        image = rhino.picture()
        camera = server.device.rig.workcell.camera
        assert image.shape == (camera.height, camera.width) and image.std() > 5
        path = tmp_path.resolve() / "overhead.pgm"
        assert rhino.env_command(f"~PICTURE {path}") == f"~OK {path}"
        assert path.read_bytes().startswith(b"P5\n")
        assert rhino.env_command("~STATUS").startswith("~STATUS t=")
        assert rhino.env_command("~STATUS time off") == "~OK status time=off"
        assert not rhino.env_command("~STATUS").startswith("~STATUS t=")
        before = float(rhino.env_command("~TIME").split()[1])
        assert rhino.env_command("~WAIT 500").startswith("~OK t=")
        assert float(rhino.env_command("~TIME").split()[1]) == pytest.approx(before + 0.5, abs=0.06)
        assert rhino.env_command("~SPEED 2") == "~OK speed=2"
        for bad in ("~FOO", "~WAIT abc", "~WAIT -5", "~SPEED 1000", "~STATUS time maybe", "~"):
            assert rhino.env_command(bad).startswith("~ERR"), bad
        rhino.command("G12")
        assert rhino.env_command("~RESET 4") == "~OK reset seed=4"
        assert rhino.question("G") == 0  # a fresh workcell and controller
        assert rhino.question("A") == 0  # and the line still answers controller commands


def test_client_library_commands_and_long_moves(server):
    with RhinoClient(open_tcp(server)) as rhino:
        inputs = rhino.inquire()
        assert inputs.switches == {"A": True, "B": True, "C": True, "D": True, "E": True,
                                   "F": True, "G": False, "H": False}
        assert all(inputs.inputs.values())
        assert rhino.move_long("E", -300)
        assert server.device.rig.encoder_counts()[4] == pytest.approx(-300, abs=1)
        assert server.device.rig.controller.tally.get("overflow", 0) == 0
        assert not rhino.switches()["E"]
        rhino.output(2, True)
        rhino.aux(1, True)
        assert rhino.question("G") == 0
        assert server.device.rig.controller.outputs[1] and server.device.rig.controller.aux[0]
        rhino.reset()
        assert rhino.question("E") == 0
        with pytest.raises(ValueError, match="move_long"):
            rhino.move("E", 200)
        with pytest.raises(ValueError, match="A-H"):
            rhino.question("Z")


def test_realtime_mode_a_program_that_reads_too_early_gets_nothing():
    device = SimDevice.for_env("RhinoGym/Manual-v0", seed=0, mode="realtime")
    srv = Server(device, pty=False, tcp_port=0)
    thread = serve_in_thread(srv)
    try:
        with serial.serial_for_url(f"socket://127.0.0.1:{srv.listener.port}", timeout=0) as port:
            port.write(b"KA\r")
            assert port.read(1) == b""  # the reply is still on its way
            time.sleep(0.05)
            assert port.read(1) == bytes([HOME_KA])
            start, wall = device.rig.time, time.monotonic()
            time.sleep(0.4)
            sim_elapsed = device.rig.time - start
            wall_elapsed = time.monotonic() - wall
        assert sim_elapsed == pytest.approx(wall_elapsed, abs=0.1)  # the sim follows the clock
    finally:
        srv.stop()
        thread.join(5)
        device.close()


def test_serve_command_prints_the_port_makes_the_link_and_removes_it(tmp_path):
    link = tmp_path / "rhino"
    process = subprocess.Popen([sys.executable, "-m", "rhino_gym.cli", "serve", "--mode", "fast",
                                "--link", str(link), "--quiet"], stdout=subprocess.PIPE, text=True)
    try:
        lines = [process.stdout.readline() for _ in range(2)]
        assert "fast mode" in lines[0] and lines[1].startswith(f"pty: {link} -> /dev/pts/")
        with serial.Serial(str(link), timeout=2) as port:
            port.write(b"KA\r")
            assert port.read(1) == bytes([HOME_KA])
    finally:
        process.terminate()
        process.wait(10)
    assert process.returncode == 0 and not link.exists() and not link.is_symlink()
