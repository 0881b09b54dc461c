"""Round-trip time of `A?` over the pty and over TCP in fast mode, beside the real line's time.

The server runs as its own process (`rhino-gym serve --mode fast`), as a
student's would; the client is pyserial. For each transport: p50 and p99 of
the `A?` round trip (write, read the one reply byte), and commands per second
sent back to back. The real Mark III line at 9600 baud, 7 data bits, even
parity and 2 stop bits takes 11 bits a character, so `A?` CR and its reply
byte occupy it for 4 x 11 / 9600 s = 4.58 ms. Targets: p99 at most 1 ms and at
least 5,000 commands per second on both transports.

    python benchmarks/serial_latency.py [--count 20000]
"""
from __future__ import annotations

import argparse
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import serial

from _results import write_results
from rhino_gym.serial.linetime import char_time

RESULTS = Path(__file__).parent / "results" / "serial_latency.json"


def start_server() -> tuple[subprocess.Popen, str, str]:
    process = subprocess.Popen(
        [sys.executable, "-m", "rhino_gym.cli", "serve", "--mode", "fast", "--pty", "--tcp", "0",
         "--quiet"], stdout=subprocess.PIPE, text=True)
    pty = url = None
    while pty is None or url is None:
        line = process.stdout.readline()
        if not line:
            raise RuntimeError("the server exited before printing its ports")
        if match := re.match(r"pty: (\S+)", line):
            pty = match.group(1)
        if match := re.match(r"tcp: (\S+)", line):
            url = match.group(1)
    return process, pty, url


def measure(port: serial.SerialBase, count: int, warmup: int = 500) -> dict:
    for _ in range(warmup):
        port.write(b"A?\r")
        port.read(1)
    times = np.empty(count)
    replies = 0
    start = time.perf_counter()
    for i in range(count):
        t0 = time.perf_counter()
        port.write(b"A?\r")
        replies += len(port.read(1))
        times[i] = time.perf_counter() - t0
    wall = time.perf_counter() - start
    if replies != count:
        raise RuntimeError(f"{count - replies} replies missing")
    return {"count": count, "p50_ms": float(np.percentile(times, 50) * 1e3),
            "p99_ms": float(np.percentile(times, 99) * 1e3),
            "max_ms": float(times.max() * 1e3), "commands_per_second": count / wall}


def run(count: int = 20_000, out: Path = RESULTS) -> dict:
    process, pty, url = start_server()
    try:
        with serial.Serial(pty, 9600, bytesize=7, parity="E", stopbits=2, timeout=2) as port:
            pty_figures = measure(port, count)
        with serial.serial_for_url(url, timeout=2) as port:
            tcp_figures = measure(port, count)
    finally:
        process.terminate()
        process.wait(10)
    line_ms = 4 * char_time(9600, 7, "E", 2) * 1e3
    result = {
        "pty": pty_figures, "tcp": tcp_figures,
        "real_line_9600_7E2": {"round_trip_ms": line_ms, "commands_per_second": 1e3 / line_ms},
        "targets": {t: {"p99_at_most_1ms": f["p99_ms"] <= 1.0,
                        "at_least_5000_per_second": f["commands_per_second"] >= 5000}
                    for t, f in (("pty", pty_figures), ("tcp", tcp_figures))},
    }
    print(f"{'A? round trip':24}{'p50 ms':>10}{'p99 ms':>10}{'commands/s':>14}")
    for name, f in (("pty (fast mode)", pty_figures), ("tcp (fast mode)", tcp_figures)):
        print(f"{name:24}{f['p50_ms']:10.3f}{f['p99_ms']:10.3f}{f['commands_per_second']:14.0f}")
    print(f"{'real line 9600 7E2':24}{line_ms:10.3f}{line_ms:10.3f}{1e3 / line_ms:14.0f}")
    return write_results(result, out)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=20_000)
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    return run(args.count, args.out)


if __name__ == "__main__":
    main()
