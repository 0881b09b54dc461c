"""A buggy or hostile client against the real server: real pyserial clients over the real pty and
real TCP, and `rhino-gym serve` as a real subprocess where it concerns the command line."""
from __future__ import annotations

import os
import random
import re
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest
import serial

from rhino_gym.client import ControllerTimeout, LineBusy, RhinoClient, _open
from rhino_gym.serial import Server, SimDevice, serve_in_thread
from rhino_gym.serial import device as device_module
from rhino_gym.serial.envcommands import CommandProfile, encode_pgm
from rhino_gym.serial.server import INBOX_LIMIT, OUTPUT_LIMIT
from rhino_gym.serial.transports import READ_SIZE

HOME_KA = bytes([32 + 15])
GRADING = frozenset({"HELP", "TIME", "WAIT", "STATUS"})


def start(device: SimDevice, **options) -> tuple[Server, threading.Thread]:
    server = Server(device, **options)
    return server, serve_in_thread(server)


@pytest.fixture
def served(tmp_path):
    """A fast-mode server on a pty and TCP, with a picture folder; stopped and closed after."""
    made = []

    def make(mode: str = "fast", baud: int = 9600, pty: bool = True, **device_options):
        device = SimDevice.for_env("RhinoGym/Manual-v0", seed=0, mode=mode, baud=baud,
                                   **device_options)
        server, thread = start(device, pty=pty, tcp_port=0)
        made.append((device, server, thread))
        return server

    yield make
    for device, server, thread in made:
        server.stop()
        thread.join(5)
        device.close()


def tcp(server: Server, timeout: float = 5.0) -> serial.SerialBase:
    return serial.serial_for_url(f"socket://127.0.0.1:{server.listener.port}", timeout=timeout)


def pty(server: Server, timeout: float = 5.0) -> serial.SerialBase:
    return _open(server.pty.path, timeout)


def read_through_marker(port: serial.SerialBase, write: bytes = b"") -> bytes:
    """Write `write`, then end any partial line and ask for a marker no fuzz can produce; read
    (in a thread, so long replies never block the writes) until its answer comes back."""
    marker = b"ZMARKER%d" % random.randrange(10**9)
    answer = b"~ERR unknown environment command '" + marker + b"'; try ~HELP\r\n"
    seen = bytearray()

    def read() -> None:
        deadline = time.monotonic() + 120
        while not seen.endswith(answer) and time.monotonic() < deadline:
            seen.extend(port.read(65536))

    reader = threading.Thread(target=read)
    reader.start()
    for i in range(0, len(write), 4096):
        port.write(write[i:i + 4096])
    port.write(b"\r~" + marker + b"\r")
    reader.join()
    assert seen.endswith(answer), f"the server stopped answering; last bytes {bytes(seen[-200:])!r}"
    return bytes(seen)


# -- 1. no environment command stops the server ------------------------------------------------
NAMES = ["HELP", "RESET", "BLOCKS", "PICTURE", "STATUS", "SPEED", "WAIT", "TIME", "reset",
         "wait", "FOO", "", "PICTUREX", "~", "RESET RESET"]
ARGS = ["-1", "1e999", "nan", "inf", "-inf", "abc", "99999999999999999999999999", "0", "5",
        "../escape.pgm", "/etc/escape.pgm", "a.pgm", "sub/../b.pgm", "\x00", "x" * 200, "on",
        "off", "time", "errors", "1e-300", "0x10", "+3", "²", "\xff\xfe", "60001", "-0", "1 2 3"]


def fuzz_lines(count: int, seed: int) -> list[bytes]:
    rng = random.Random(seed)
    out = []
    for _ in range(count):
        if rng.random() < 0.25:  # raw bytes, terminators and all
            out.append(rng.randbytes(rng.randint(1, 40)))
            continue
        words = [rng.choice(NAMES)] + [rng.choice(ARGS) for _ in range(rng.randint(0, 3))]
        line = "~" + " ".join(words)
        if line.upper().startswith("~WAIT"):  # keep the run short: no long valid waits
            line = "~WAIT " + rng.choice(["0", "10", "-5", "nan", "1e9", "abc", "60001", ""])
        out.append(line.encode("latin-1") + rng.choice([b"\r", b"\n", b"\r\n"]))
    return out


@pytest.mark.parametrize("transport", ["pty", pytest.param("tcp", marks=pytest.mark.slow)])
def test_random_environment_commands_and_bytes_never_stop_the_server(served, tmp_path, transport):
    pictures = tmp_path / "pictures"
    (pictures / "sub").mkdir(parents=True)
    server = served(picture_dir=pictures)
    lines = fuzz_lines(3000, seed=11 if transport == "pty" else 12)
    with (pty if transport == "pty" else tcp)(server) as port:
        received = read_through_marker(port, b"".join(lines))
        assert received.count(b"~ERR") > 1000  # the bad ones were answered, each of them
        port.write(b"KA\r")
        assert port.read(1) == HOME_KA  # and the controller still answers
    errors = [e for e in server.device.env_log if e.verdict == "error"]
    assert len(errors) > 500 and any(e.command.startswith("~RESET -1") for e in errors)
    assert not (tmp_path / "escape.pgm").exists()  # nothing written outside the folder


def serve_process(*args: str, env: dict | None = None) -> tuple[subprocess.Popen, dict[str, str]]:
    """`rhino-gym serve` as a real subprocess; returns it and its printed pty/tcp lines."""
    process = subprocess.Popen([sys.executable, "-m", "rhino_gym.cli", "serve", "--mode", "fast",
                                "--quiet", *args], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, env=env)
    printed = {}
    while True:
        line = process.stdout.readline()
        assert line, f"serve exited: {process.wait(10)} {process.stderr.read()}"
        if match := re.match(r"(pty|tcp|pictures): (.*)", line):
            printed[match.group(1)] = match.group(2).strip()
        if line.startswith("replies are single bytes"):
            return process, printed


def test_reset_with_a_negative_seed_is_refused_and_serve_goes_on(tmp_path):
    link = tmp_path / "rhino"
    process, _ = serve_process("--link", str(link))
    try:
        with _open(str(link), 5) as port:
            for bad in (b"~RESET -1", b"~RESET 1.5", b"~RESET x", b"~RESET 1 2"):
                port.write(bad + b"\r")
                assert port.readline().startswith(b"~ERR RESET: "), bad
            port.write(b"KA\r")
            assert port.read(1) == HOME_KA
        assert process.poll() is None
    finally:
        process.terminate()
        process.wait(10)


# -- 2. ~PICTURE path only inside --picture-dir --------------------------------------------------
def test_picture_files_are_written_only_inside_the_picture_folder(served, tmp_path):
    folder, outside = tmp_path / "pictures", tmp_path / "outside"
    (folder / "sub").mkdir(parents=True)
    outside.mkdir()
    (folder / "out").symlink_to(outside)  # a folder link leading out
    (folder / "evil.pgm").symlink_to(outside / "target.pgm")  # a file link leading out
    server = served(picture_dir=folder)
    with RhinoClient(pty(server)) as rhino:
        assert rhino.env_command("~PICTURE a.pgm") == f"~OK {folder.resolve() / 'a.pgm'}"
        assert rhino.env_command(f"~PICTURE {folder / 'sub' / 'b.pgm'}").startswith("~OK ")
        assert rhino.env_command("~PICTURE sub/../c.pgm").startswith("~OK ")
        for bad in ("../escape.pgm", f"{outside / 'abs.pgm'}", "out/link.pgm", "evil.pgm", ".",
                    "sub/../../escape.pgm", "/etc/passwd"):
            answer = rhino.env_command(f"~PICTURE {bad}")
            assert answer.startswith("~ERR PICTURE: ") and "outside the picture folder" in answer, bad
    assert (folder / "a.pgm").read_bytes().startswith(b"P5\n")
    assert (folder / "sub" / "b.pgm").exists() and (folder / "c.pgm").exists()
    assert list(outside.iterdir()) == [] and not (tmp_path / "escape.pgm").exists()


def test_picture_files_are_off_unless_serve_is_given_a_folder(served, tmp_path):
    server = served()
    with RhinoClient(tcp(server)) as rhino:
        answer = rhino.env_command(f"~PICTURE {tmp_path / 'x.pgm'}")
        assert answer.startswith("~ERR PICTURE: ") and "--picture-dir" in answer
        assert rhino.picture().ndim == 2  # over the line it still works
    assert not (tmp_path / "x.pgm").exists()


def test_serve_picture_dir_flag(tmp_path):
    link = tmp_path / "rhino"
    process, printed = serve_process("--link", str(link), "--picture-dir", str(tmp_path))
    try:
        assert printed["pictures"].endswith(str(tmp_path.resolve()))
        with RhinoClient(str(link), timeout=5) as rhino:
            assert rhino.env_command("~PICTURE shot.pgm").startswith("~OK ")
            assert rhino.env_command("~PICTURE ../shot.pgm").startswith("~ERR PICTURE")
    finally:
        process.terminate()
        process.wait(10)
    assert (tmp_path / "shot.pgm").read_bytes().startswith(b"P5\n")
    missing = subprocess.run([sys.executable, "-m", "rhino_gym.cli", "serve", "--picture-dir",
                              str(tmp_path / "nope")], capture_output=True, text=True, timeout=60)
    assert missing.returncode != 0 and "not a directory" in missing.stderr


# -- 3. bounded debt, back-pressure, slices -------------------------------------------------------
def test_a_wait_holds_only_its_own_connection_and_later_commands_run_after_it(served):
    server = served()
    # The waiter's timeout only bounds a hang: three minutes of sim take seconds of a loaded CPU.
    with pty(server, timeout=60.0) as waiter, tcp(server) as other:
        waiter.write(b"~WAIT 60000\r" * 3 + b"~TIME\r")  # one write: ~TIME must still come last
        other.write(b"KA\r")
        assert other.read(1) == HOME_KA  # answered although three minutes of waits were queued
        for n in (1, 2, 3):
            assert waiter.readline().startswith(b"~OK t=%d." % (60 * n))
        assert float(waiter.readline().split()[1]) == pytest.approx(180.0, abs=0.05)
        waiter.write(b"~WAIT 60001\r")
        assert waiter.readline().startswith(b"~ERR WAIT: milliseconds must be between 0 and 60000")


def test_a_client_that_never_reads_pictures_is_held_back_not_dropped(served):
    server = served()
    count = 300
    raw = socket.socket()
    raw.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8192)  # the kernel holds little for it
    raw.connect(("127.0.0.1", server.listener.port))
    raw.sendall(b"~PICTURE\r" * count)
    device = server.device
    with pty(server) as other:
        deadline, last = time.monotonic() + 20, -1
        while device.commands != last and time.monotonic() < deadline:  # until it is held back
            last = device.commands
            time.sleep(0.5)
        endpoint = server.tcp_client
        picture = len(encode_pgm(device.rig.world.overhead_image()))
        assert device.commands < count  # it stopped running the reader's commands
        assert len(endpoint.outgoing) + endpoint.connection.queued <= OUTPUT_LIMIT + picture
        assert len(endpoint.connection.inbox) <= INBOX_LIMIT
        other.write(b"KA\r")  # and the line still serves everybody else
        assert other.read(1) == HOME_KA
    raw.settimeout(10)
    one = len(b"~PGM %d\r\n" % picture) + picture
    received = bytearray()
    while len(received) < count * one:
        chunk = raw.recv(1 << 20)
        assert chunk, f"{len(received) // one} pictures of {count}"
        received += chunk
    raw.close()
    assert len(received) == count * one  # every reply, none dropped
    assert all(received[i * one:].startswith(b"~PGM %d\r\nP5\n" % picture) for i in range(count))


def test_a_flood_of_questions_that_is_never_read_stays_bounded_and_loses_nothing(served):
    # realtime at a fast baud: replies leave at the line's rate, so an unread flood backs up
    server = served(mode="realtime", baud=2_000_000)
    server.output_limit = 4096
    stream = b"A?\r" * 8192
    sent = 0
    raw = socket.socket()
    for option in (socket.SO_SNDBUF, socket.SO_RCVBUF):  # the kernels hold little for it
        raw.setsockopt(socket.SOL_SOCKET, option, 4096)
    raw.connect(("127.0.0.1", server.listener.port))
    raw.setblocking(False)
    deadline = time.monotonic() + 20
    blocked_since = None
    while time.monotonic() < deadline:
        try:
            sent += raw.send(stream[sent % 3:sent % 3 + 12288])
            blocked_since = None
        except BlockingIOError:
            blocked_since = blocked_since or time.monotonic()
            if time.monotonic() - blocked_since > 1.0:
                break  # the server stopped reading: back-pressure reached this client
            time.sleep(0.01)
    assert blocked_since is not None, "the server never pushed back"
    endpoint = server.tcp_client
    assert len(endpoint.outgoing) + endpoint.connection.queued <= 4096 + 1
    assert len(endpoint.connection.inbox) <= INBOX_LIMIT + READ_SIZE
    raw.setblocking(True)
    raw.settimeout(5)
    expected = sent // 3  # a last partial command has no terminator, so no reply
    received = bytearray()
    while len(received) < expected:
        chunk = raw.recv(1 << 16)
        assert chunk, f"{len(received)} replies of {expected}"
        received += chunk
    raw.close()
    assert len(received) == expected and set(received) == {32}  # none lost, none invented


def test_sigterm_and_sigint_end_serve_within_a_second_whatever_is_queued(tmp_path):
    for signum in (signal.SIGTERM, signal.SIGINT):
        link = tmp_path / f"rhino{signum}"
        process, printed = serve_process("--tcp", "0", "--link", str(link))
        url = printed["tcp"]
        flooder = serial.serial_for_url(url, timeout=5)
        flooder.write(b"~WAIT 60000\r" * 2000)  # 33 hours of sim time asked for
        with _open(str(link), 5) as port:  # the flood is being run off, and others are served
            port.write(b"~TIME\r")
            first = float(port.readline().split()[1])
            time.sleep(0.5)
            port.write(b"KA\r~TIME\r")
            assert port.read(1) == HOME_KA
            assert float(port.readline().split()[1]) > first + 1  # the waits are being run off
        with socket.create_connection(("127.0.0.1", int(url.rsplit(":", 1)[1])), timeout=5) as raw:
            assert raw.recv(200).startswith(b"~ERR busy")  # new clients are still seen
        started = time.monotonic()
        process.send_signal(signum)
        assert process.wait(10) == 0
        assert time.monotonic() - started < 3
        assert not link.exists() and not link.is_symlink()
        flooder.close()


# -- 5. reconnecting at once ----------------------------------------------------------------------
def test_a_tcp_client_that_closes_and_reconnects_at_once_is_accepted(served):
    server = served(pty=False)
    address = ("127.0.0.1", server.listener.port)
    for i in range(200):
        with socket.create_connection(address, timeout=5) as first:
            first.sendall(b"GX\rG+%d\r" % (i % 90))
        with socket.create_connection(address, timeout=5) as second:  # at once
            second.sendall(b"G?\r")
            assert second.recv(100) == bytes([32 + i % 90]), i  # the first's commands ran first
    assert server.refused == 0


# -- 6, 7. --link implies a pty; a port in use ----------------------------------------------------
def test_link_implies_a_pty_even_with_tcp(tmp_path):
    link = tmp_path / "rhino"
    process, printed = serve_process("--tcp", "0", "--link", str(link))
    try:
        assert printed["pty"].startswith(f"{link} -> /dev/pts/") and "tcp" in printed
        with _open(str(link), 5) as port:
            port.write(b"KA\r")
            assert port.read(1) == HOME_KA
    finally:
        process.terminate()
        process.wait(10)
    assert not link.is_symlink()


def test_a_tcp_port_in_use_is_one_clear_line_and_leaves_nothing_behind(tmp_path):
    link = tmp_path / "rhino"
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        done = subprocess.run([sys.executable, "-m", "rhino_gym.cli", "serve", "--tcp", str(port),
                               "--link", str(link)], capture_output=True, text=True, timeout=60)
    assert done.returncode != 0
    lines = [line for line in done.stderr.splitlines() if line.startswith("rhino-gym serve:")]
    assert lines == [lines[0]] and lines[0].startswith(f"rhino-gym serve: TCP port {port} is in use")
    assert "Traceback" not in done.stderr
    assert not link.exists() and not link.is_symlink()


# -- 8. the grading profile and the log -----------------------------------------------------------
def test_a_grading_profile_refuses_other_commands_exactly_and_changes_nothing(served, tmp_path):
    server = served(profile=CommandProfile(GRADING), picture_dir=tmp_path)
    device = server.device
    with RhinoClient(tcp(server)) as rhino:
        rhino.command("G+20")
        assert rhino.env_command("~WAIT 100").startswith("~OK t=")
        before = rhino.env_command("~TIME")
        for name, text in [("RESET", "~RESET 3"), ("RESET", "~reset"), ("BLOCKS", "~BLOCKS"),
                           ("PICTURE", "~PICTURE"), ("PICTURE", "~PICTURE p.pgm"),
                           ("SPEED", "~SPEED 2")]:
            assert rhino.env_command(text) == f"~ERR not allowed while grading: ~{name}"
        assert rhino.env_command("~TIME") == before  # no reset, no time taken
        assert rhino.question("G") == 20 and device.seed == 0 and device.speed == 1.0
        assert rhino.env_command("~HELP") == "~OK HELP | STATUS [field on|off] | WAIT ms | TIME"
        assert rhino.env_command("~STATUS").startswith("~STATUS t=")
        assert rhino.env_command("~NOPE").startswith("~ERR unknown")
        assert rhino.env_command("~WAIT abc").startswith("~ERR WAIT")
    assert list(tmp_path.iterdir()) == []
    log = device.env_log
    assert [(e.command, e.verdict) for e in log] == [
        ("~WAIT 100", "ok"), ("~TIME", "ok"), ("~RESET 3", "refused"), ("~reset", "refused"),
        ("~BLOCKS", "refused"), ("~PICTURE", "refused"), ("~PICTURE p.pgm", "refused"),
        ("~SPEED 2", "refused"), ("~TIME", "ok"), ("~HELP", "ok"), ("~STATUS", "ok"),
        ("~NOPE", "error"), ("~WAIT abc", "error")]
    assert log[0].time == 0.0 and log[1].time == pytest.approx(0.1)  # the sim time each came at
    assert {e.time for e in log[1:9]} == {log[1].time}  # the refused ones took no time


def test_the_profile_names_real_commands_and_the_log_is_bounded(served, monkeypatch):
    with pytest.raises(ValueError, match="RESTART"):
        CommandProfile(frozenset({"TIME", "RESTART"}))
    assert CommandProfile(frozenset({"~time"})).allowed == {"TIME"}
    monkeypatch.setattr(device_module, "RECORD_LIMIT", 5)
    server = served()
    with RhinoClient(pty(server)) as rhino:
        for _ in range(8):
            rhino.env_command("~TIME")
    assert len(server.device.env_log) == 5 and server.device.env_log_dropped == 3


# -- 9, 10. the client ----------------------------------------------------------------------------
def test_picture_waits_as_long_as_the_line_takes_at_the_clients_baud(served):
    baud = 57_600  # 19 KB at 11 bits a character: 3.7 s, far past the 0.5 s read timeout
    server = served(mode="realtime", baud=baud)
    camera = server.device.rig.workcell.camera
    with RhinoClient(tcp(server, timeout=0.5), baud=baud) as rhino:
        started = time.monotonic()
        image = rhino.picture()
        size = len(encode_pgm(server.device.rig.world.overhead_image()))
        assert time.monotonic() - started > size * 11 / baud * 0.9  # it really took the line's time
        assert image.shape == (camera.height, camera.width)
    with RhinoClient(tcp(server, timeout=0.5), baud=baud * 10) as hasty:  # told the wrong baud
        with pytest.raises(ControllerTimeout, match="picture stopped after"):
            hasty.picture()


def test_a_busy_line_is_a_clear_line_busy_error_from_every_kind_of_call(served):
    server = served(pty=False)
    with RhinoClient(tcp(server)) as first:
        first.command("G+94")
        for call in (lambda c: c.ask("KA"), lambda c: c.env_command("~TIME"),
                     lambda c: c.send("A?\rKA"), lambda c: c.blocks(),
                     lambda c: (time.sleep(0.6), c.question("A"))):  # late: told anyway
            with RhinoClient(tcp(server)) as second:
                with pytest.raises(LineBusy, match="busy: another client is connected") as caught:
                    call(second)
            assert isinstance(caught.value, ConnectionError)
        assert first.question("G") == 94  # the first goes on; 94 is `~`, and not a refusal
    with RhinoClient(tcp(server)) as later:  # a first reply of `~` on a free line is a reply
        assert later.question("G") == 94 and later.question("G") == 94


# -- 11. teach needs a terminal -------------------------------------------------------------------
def test_teach_without_a_terminal_says_so_and_exits_non_zero():
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    for extra in ([], ["--terminal"]):
        done = subprocess.run([sys.executable, "-m", "rhino_gym.cli", "teach", *extra],
                              stdin=subprocess.DEVNULL, capture_output=True, text=True,
                              timeout=60, env=env)
        assert done.returncode != 0
        assert "needs a terminal" in done.stderr and "Traceback" not in done.stderr


def test_a_half_closed_tcp_client_still_gets_every_reply(served):
    server = served()
    with socket.create_connection(("127.0.0.1", server.listener.port), timeout=5) as client:
        client.sendall(b"A?\r~WAIT 100\r~TIME\r")
        client.shutdown(socket.SHUT_WR)  # `printf 'A?\r' | nc -N`: done sending, still reading
        received = b""
        while True:
            chunk = client.recv(4096)
            if not chunk:
                break
            received += chunk
    assert received.startswith(b" ") and b"~OK t=" in received and b"~TIME " in received
    with socket.create_connection(("127.0.0.1", server.listener.port), timeout=5) as again:
        again.sendall(b"KA\r")
        assert again.recv(1) == HOME_KA  # and the slot is free for the next client


def test_knocking_clients_do_not_pull_input_from_a_held_back_one(served):
    server = served()
    held = socket.create_connection(("127.0.0.1", server.listener.port))
    held.setblocking(False)
    held.sendall(b"~PICTURE\r" * 20)  # far more replies than it will read: held back
    time.sleep(1.0)
    for _ in range(200):
        try:
            held.send(b"A?\r" * 20000)
        except BlockingIOError:
            pass
        socket.create_connection(("127.0.0.1", server.listener.port)).close()
    time.sleep(0.5)
    # bounded by the limit and one read, however many knock (it grew 64 KB a knock before)
    assert len(server.tcp_client.connection.inbox) <= INBOX_LIMIT + READ_SIZE
    held.close()


def test_a_burst_of_connections_is_taken_without_backlog_stalls(served):
    server = served()
    start = time.monotonic()
    for _ in range(100):
        socket.create_connection(("127.0.0.1", server.listener.port), timeout=5).close()
    assert time.monotonic() - start < 20  # generous: a full backlog costs 1 s per retry


@pytest.mark.parametrize("line", [b"~WAIT 1_000\r", b"~WAIT\xa0100\r", b"~SPEED 0x10\r"])
def test_environment_command_numbers_are_plain_decimals(served, line):
    server = served()
    with socket.create_connection(("127.0.0.1", server.listener.port), timeout=5) as client:
        client.sendall(line)
        assert client.recv(200).startswith(b"~ERR")
