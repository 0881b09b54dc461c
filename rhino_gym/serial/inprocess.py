"""A program's line to a SimDevice in this process: the grader's device without the pty.

The references' 50-seed runs, the benchmarks and the demos drive the very
SimDevice the grader serves, byte for byte as the server hands it a pty
client's bytes (fast mode: sim time passes only by each character's time on
the line and by ~WAITs; whatever profile of environment commands the device
was given), with no server, pty or sandbox between. So what they measure is
what a graded program meets; only the process boundary is missing.
"""
from __future__ import annotations

import numpy as np

from rhino_gym.serial.device import Connection, SimDevice
from rhino_gym.serial.server import SLICE_SIM


class DeviceLine:
    """The Line protocol (send, wait, time) and env_command and picture(), as RhinoClient's,
    over one connection to a fast-mode SimDevice in this process."""

    def __init__(self, device: SimDevice) -> None:
        if device.mode != "fast":
            raise ValueError("a DeviceLine runs the device's clock itself: it needs mode 'fast'")
        self.device, self.connection = device, Connection()

    def _exchange(self, text: str) -> bytes:
        """One line to the device; every reply it made by the time the line (and a ~WAIT it
        started) has run. Time passes as on the grader's line: characters and ~WAITs only."""
        device, connection = self.device, self.connection
        connection.inbox += text.encode("latin-1") + b"\r"
        while connection.runnable() or connection.waiting:
            device.run(connection)
            while device.owes_time():  # a ~WAIT, run off in the server's slices
                device.pay(SLICE_SIM)
        return device.ready(connection)

    def send(self, commands: str) -> bytes:
        """CR- (or LF-) separated controller commands; the reply bytes of those that have one."""
        replies = b""
        for piece in commands.replace("\n", "\r").split("\r"):
            if piece:
                replies += self._exchange(piece)
        return replies

    def env_command(self, text: str) -> str:
        """An environment command (~...); its first reply line, as RhinoClient.env_command."""
        return self._exchange(text).decode("latin-1").split("\r\n")[0]

    def wait(self, seconds: float) -> None:
        self.env_command(f"~WAIT {max(0.0, seconds) * 1000:.3f}")

    def time(self) -> float:
        """Sim seconds since reset, from ~TIME (its 4 decimals, as a client reads it)."""
        reply = self.env_command("~TIME")
        if not reply.startswith("~TIME "):
            raise RuntimeError(f"~TIME answered {reply!r}")
        return float(reply.split()[1])

    def picture(self) -> np.ndarray:
        """The overhead picture from ~PICTURE: height x width uint8, as RhinoClient.picture()."""
        reply = self._exchange("~PICTURE")
        head, _, pgm = reply.partition(b"\r\n")
        if not head.startswith(b"~PGM"):
            raise RuntimeError(f"~PICTURE answered {head!r}")
        header, _, data = pgm.partition(b"\n255\n")
        width, height = map(int, header.split()[1:3])
        return np.frombuffer(data, np.uint8).reshape(height, width)


__all__ = ["DeviceLine"]
