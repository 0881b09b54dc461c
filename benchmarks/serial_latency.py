"""Round trip of `A?` over TCP to `rhino-gym serve --mode fast`, beside the server before its hardening, in one run.

Each server is a process of its own on loopback, as a student's would be
(`serve --mode fast --tcp 0`: TCP only, no pty), the current one and the peer; the
client is a plain socket (TCP_NODELAY, as the server sets on its side) that
writes `A?` CR and reads the one reply byte, one command at a time. Figures
per server: commands per second sent back to back, p50, p99 and max of the
round trip, and the server's CPU time per command (from /proc: it leaves out
the time the server waited for a core, so it tells how the servers compare on
a machine shared with others).

The peer is the server as it was before the hardening (back-pressure, input
limits, fairness between clients, commit HARDENING): that commit's parent's
rhino_gym/serial/server.py and transports.py, taken from git into a temporary
folder and run with today's SimDevice, Rig and sim under them, so the two
differ in the server's loop alone. Without git history it is left out and
the figure measured before the hardening is quoted instead.

The servers are measured in turn, `--repeats` times; each figure is the median
over the repeats and the ratio is the median of the ratios within a repeat;
the load average is recorded beside them. A pyserial client on a current
server's pty (`serve --mode fast --pty`) is measured once after, for reference. The real Mark III line at 9600
baud, 7 data bits, even parity and 2 stop bits takes 11 bits a character, so
`A?` CR and its reply byte occupy it for 4 x 11 / 9600 s = 4.58 ms.

Targets: over TCP at least 15,000 commands per second with p99 at most 0.3 ms.
The device alone (SimDevice in this process, no server, no socket) is measured first: no
server can beat its commands per second on one core, so it shows what a machine allows.
Beside the servers runs a floor: an echo server of a dozen lines, a process with one
selector loop as the real server has (it serves a pty, a listener and many clients at
once), answering each `A?` with one byte and doing nothing else. What it takes a round
trip is what any Python server pays before it runs a command; the echo's and the device's
costs added give the best a Python server over this device could reach.

    python benchmarks/serial_latency.py [--count 20000] [--repeats 5]
    python benchmarks/serial_latency.py --serve-peer DIR   (what the peer process runs)
    python benchmarks/serial_latency.py --serve-echo       (what the floor process runs)
"""
from __future__ import annotations

import argparse
import importlib.util
import os
import re
import shutil
import signal
import socket
import statistics
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import serial

from _results import write_results
from rhino_gym.serial.linetime import char_time

RESULTS = Path(__file__).parent / "results" / "serial_latency.json"
REPO = Path(__file__).resolve().parents[1]
HARDENING = "2e4ca002aa44fdb4a46f4d52ec2194b9d6de0020"  # the server's hardening, first commit
PEER_FILES = ("server.py", "transports.py")
MEASURED_BEFORE_HARDENING = {"commands_per_second": 19_399, "p50_ms": 0.020, "p99_ms": 0.238,
                             "measured": "2026-12-22, the same plain-TCP client"}


def start(command: list[str]) -> tuple[subprocess.Popen, str | None, int]:
    """A server process and the pty path and TCP port it prints."""
    process = subprocess.Popen(command, stdout=subprocess.PIPE, text=True)
    pty, port = None, None
    while port is None:
        line = process.stdout.readline()
        if not line:
            raise RuntimeError(f"the server {command} exited before printing its port")
        if match := re.match(r"pty: (\S+)", line):
            pty = match.group(1)
        if match := re.match(r"tcp: socket://[\d.]+:(\d+)", line):
            port = int(match.group(1))
    return process, pty, port


def start_current(*lines: str) -> tuple[subprocess.Popen, str | None, int]:
    return start([sys.executable, "-m", "rhino_gym.cli", "serve", "--mode", "fast", *lines,
                  "--tcp", "0", "--quiet"])


def peer_folder() -> Path | None:
    """The pre-hardening server's files in a temporary folder, or None without git history."""
    folder = Path(tempfile.mkdtemp(prefix="rhino-pre-hardening-"))
    for name in PEER_FILES:
        shown = subprocess.run(["git", "-C", str(REPO), "show",
                                f"{HARDENING}^:rhino_gym/serial/{name}"],
                               capture_output=True, text=True)
        if shown.returncode != 0:
            return None
        (folder / name).write_text(shown.stdout)
    return folder


def serve_peer(folder: Path) -> None:
    """Run the pre-hardening server from `folder` on TCP (as `rhino-gym serve --mode fast`
    would: Home-v0, seed 0) until SIGTERM. Its own transports module stands in for today's
    while its server module is loaded, in this process only."""
    from rhino_gym.serial import SimDevice

    def load(name: str, path: Path):
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module

    today = sys.modules["rhino_gym.serial.transports"]
    sys.modules["rhino_gym.serial.transports"] = load("pre_hardening_transports",
                                                      folder / "transports.py")
    try:
        server_module = load("pre_hardening_server", folder / "server.py")
    finally:
        sys.modules["rhino_gym.serial.transports"] = today
    device = SimDevice.for_env("RhinoGym/Home-v0", seed=0, mode="fast")
    server = server_module.Server(device, pty=False, tcp_port=0)
    signal.signal(signal.SIGTERM, lambda *_: server.stop())
    for line in server.describe():
        print(line, flush=True)
    try:
        server.serve()
    finally:
        device.close()


def serve_echo() -> None:
    """The floor: one byte back for every CR, from a selector loop on a TCP port, until
    SIGTERM. Prints its port as the real server does."""
    import selectors

    listener = socket.create_server(("127.0.0.1", 0))
    print(f"tcp: socket://127.0.0.1:{listener.getsockname()[1]}", flush=True)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    client, _ = listener.accept()
    client.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    client.setblocking(False)
    selector = selectors.DefaultSelector()
    selector.register(client, selectors.EVENT_READ)
    while True:
        for _key, _mask in selector.select():
            data = client.recv(4096)
            if not data:
                return
            client.send(b"0" * data.count(b"\r"))


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process so far."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def round_trips(send, receive, count: int, warmup: int = 500) -> dict:
    for _ in range(warmup):
        send(b"A?\r")
        receive(1)
    times = np.empty(count)
    replies = 0
    clock = time.perf_counter
    start = clock()
    for i in range(count):
        t0 = clock()
        send(b"A?\r")
        replies += len(receive(1))
        times[i] = clock() - t0
    wall = clock() - start
    if replies != count:
        raise RuntimeError(f"{count - replies} replies missing")
    return {"count": count, "p50_ms": float(np.percentile(times, 50) * 1e3),
            "p99_ms": float(np.percentile(times, 99) * 1e3),
            "max_ms": float(times.max() * 1e3), "commands_per_second": count / wall}


def measure_tcp(sock: socket.socket, pid: int, count: int) -> dict:
    before = cpu_seconds(pid)
    figures = round_trips(sock.sendall, sock.recv, count)
    figures["server_cpu_us_per_command"] = (cpu_seconds(pid) - before) / (count + 500) * 1e6
    return figures


def connect(port: int) -> socket.socket:
    """A blocking socket whose reads give up after 5 s in the kernel (a Python timeout would
    poll before every read)."""
    sock = socket.create_connection(("127.0.0.1", port), timeout=5)
    sock.settimeout(None)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVTIMEO, struct.pack("ll", 5, 0))
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    return sock


def medians_plain(runs: list[dict]) -> dict:
    return {key: statistics.median(run[key] for run in runs) for key in runs[0]}


def medians(runs: list[dict]) -> dict:
    out = {key: statistics.median(run[key] for run in runs) for key in runs[0] if key != "count"}
    out["count"] = runs[0]["count"]
    out["commands_per_second_each_repeat"] = [run["commands_per_second"] for run in runs]
    return out


def measure_device_alone(count: int) -> dict:
    """`A?` through today's SimDevice in this process, no server and no socket: what the
    controller, servo and physics of each command cost (each `A?` CR and its reply byte is
    4.58 ms of sim time, about half a 120 Hz physics substep). No server can answer faster
    than this on one core, whatever its loop."""
    from rhino_gym.serial.device import Connection, SimDevice

    device = SimDevice.for_env("RhinoGym/Home-v0", seed=0, mode="fast")
    connection = Connection()
    try:
        for _ in range(500):
            connection.inbox += b"A?\r"
            device.run(connection)
            device.ready(connection)
        wall, cpu = time.perf_counter(), time.process_time()
        for _ in range(count):
            connection.inbox += b"A?\r"
            device.run(connection)
            device.ready(connection)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    finally:
        device.close()
    return {"commands_per_second": count / wall, "cpu_us_per_command": cpu / count * 1e6,
            "count": count}


def run(count: int = 20_000, out: Path = RESULTS, repeats: int = 5, peer: bool = True) -> dict:
    device_alone = medians_plain([measure_device_alone(count) for _ in range(max(1, repeats // 2))])
    folder = peer_folder() if peer else None
    servers = {"current": start_current()}
    if folder is not None:
        servers["pre_hardening"] = start([sys.executable, __file__, "--serve-peer", str(folder)])
    servers["echo_floor"] = start([sys.executable, __file__, "--serve-echo"])
    load_before = os.getloadavg()
    runs: dict[str, list[dict]] = {name: [] for name in servers}
    try:
        sockets = {name: connect(port) for name, (_, _, port) in servers.items()}  # TCP only
        for _ in range(repeats):
            for name, (process, _, _) in servers.items():
                runs[name].append(measure_tcp(sockets[name], process.pid, count))
        for sock in sockets.values():
            sock.close()
        servers["pty"] = start_current("--pty")
        _, pty, _ = servers["pty"]
        with serial.Serial(pty, 9600, bytesize=7, parity="E", stopbits=2, timeout=2) as port:
            pty_figures = round_trips(port.write, port.read, count)
    finally:
        for process, _, _ in servers.values():
            process.terminate()
            process.wait(10)
        if folder is not None:
            shutil.rmtree(folder, ignore_errors=True)
    load_after = os.getloadavg()
    tcp = medians(runs["current"])
    result = {
        "load_average": {"before": list(load_before), "after": list(load_after)},
        "statistic": f"median of {repeats} repeats, the servers in turn",
        "tcp": tcp,
        "pty_pyserial": pty_figures,
        "device_alone": device_alone,
        "real_line_9600_7E2": {"round_trip_ms": 4 * char_time(9600, 7, "E", 2) * 1e3,
                               "commands_per_second": 1 / (4 * char_time(9600, 7, "E", 2))},
    }
    if "pre_hardening" in runs:
        result["tcp_pre_hardening"] = medians(runs["pre_hardening"])
        result["tcp_pre_hardening"]["source"] = (f"git show {HARDENING[:7]}^:rhino_gym/serial/"
                                                 f"{{{','.join(PEER_FILES)}}} over today's device")
        result["ratio_to_pre_hardening"] = {
            key: statistics.median(now[key] / then[key]
                                   for now, then in zip(runs["current"], runs["pre_hardening"]))
            for key in ("commands_per_second", "p50_ms", "p99_ms", "server_cpu_us_per_command")}
    else:
        result["tcp_pre_hardening"] = {**MEASURED_BEFORE_HARDENING, "source": "quoted (no git)"}
    echo = medians(runs["echo_floor"])
    echo["source"] = "serve_echo(): a selector loop that answers one byte a CR, no device"
    result["tcp_echo_floor"] = echo
    floor_us = 1e6 / echo["commands_per_second"] + 1e6 / device_alone["commands_per_second"]
    result["best_python_server_over_this_device"] = {
        "round_trip_us": floor_us, "commands_per_second": 1e6 / floor_us,
        "how": "the echo floor's round trip plus the device alone's time a command"}
    result["targets"] = {"tcp_at_least_15000_per_second": tcp["commands_per_second"] >= 15_000,
                         "tcp_p99_at_most_0.3ms": tcp["p99_ms"] <= 0.3}
    report(result)
    return write_results(result, out)


def report(result: dict) -> None:
    print(f"load average {result['load_average']['before'][0]:.2f} before, "
          f"{result['load_average']['after'][0]:.2f} after; {result['statistic']}")
    print(f"{'A? round trip':30}{'commands/s':>12}{'p50 ms':>9}{'p99 ms':>9}{'server CPU us':>15}")
    rows = [("tcp, current server", result["tcp"]),
            ("tcp, pre-hardening server", result["tcp_pre_hardening"]),
            ("tcp, echo floor (no device)", result["tcp_echo_floor"]),
            ("pty (pyserial), current", result["pty_pyserial"])]
    for name, f in rows:
        cpu = f.get("server_cpu_us_per_command")
        print(f"{name:30}{f['commands_per_second']:12.0f}{f['p50_ms']:9.3f}{f['p99_ms']:9.3f}"
              f"{'' if cpu is None else f'{cpu:15.1f}'}")
    alone = result.get("device_alone")
    if alone:
        print(f"{'device alone (no server)':30}{alone['commands_per_second']:12.0f}"
              f"{'':18}{alone['cpu_us_per_command']:15.1f}")
    best = result["best_python_server_over_this_device"]
    print(f"{'echo floor + device alone':30}{best['commands_per_second']:12.0f}"
          f"{best['round_trip_us'] / 1e3:9.3f}")
    line = result["real_line_9600_7E2"]
    print(f"{'real line 9600 7E2':30}{line['commands_per_second']:12.0f}"
          f"{line['round_trip_ms']:9.3f}{line['round_trip_ms']:9.3f}")
    if "ratio_to_pre_hardening" in result:
        ratio = result["ratio_to_pre_hardening"]
        print(f"current / pre-hardening: {ratio['commands_per_second']:.2f}x the commands/s, "
              f"{ratio['p50_ms']:.2f}x the p50, {ratio['p99_ms']:.2f}x the p99, "
              f"{ratio['server_cpu_us_per_command']:.2f}x the server CPU per command")
    print(f"targets: {result['targets']}")


def main(argv: list[str] | None = None) -> dict | None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=20_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--no-peer", action="store_true", help="leave the pre-hardening server out")
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--serve-peer", type=Path, metavar="DIR", help=argparse.SUPPRESS)
    parser.add_argument("--serve-echo", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.serve_echo:
        serve_echo()
        return None
    if args.serve_peer:
        serve_peer(args.serve_peer)
        return None
    return run(args.count, args.out, args.repeats, not args.no_peer)


if __name__ == "__main__":
    main()
