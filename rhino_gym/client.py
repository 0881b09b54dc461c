"""A small client for the Mark III over pyserial: the simulator's, or a real one.

    from rhino_gym.client import RhinoClient
    with RhinoClient("/dev/pts/3") as rhino:          # or "socket://127.0.0.1:5000"
        rhino.move("D", -45)
        print(rhino.question("D"), rhino.switches())

Replies are single bytes with no terminator, so every call that expects an
answer reads exactly one byte. RhinoClient also implements the `Line`
protocol (`send`, `wait`) of rhino_gym.controller.line, so the reference solutions
run over a serial port unchanged. A simulator line that already has a TCP
client says so, and the first call raises `LineBusy` with its message.
"""
from __future__ import annotations

import termios
import time
from dataclasses import dataclass

import serial

from rhino_gym.controller.protocol import (
    CHANNELS, MAX_MOVE, aux_command, decode_inquiry, decode_question, reply_length,
)


BITS_PER_CHAR = 11  # 7E2 with its start bit: how long each byte occupies the line
BUSY = b"~ERR busy"  # what rhino-gym serve sends a second TCP client before closing


class ControllerTimeout(TimeoutError):
    """The controller did not answer in time (wrong port, or nothing listening)."""


class LineBusy(ConnectionError):
    """The simulator's line already has a client: the server said so and closed this one."""


@dataclass(frozen=True)
class Inputs:
    """Limit switches (True = closed, at hard home) and inputs 1-8 (True = high/open)."""

    switches: dict[str, bool]
    inputs: dict[int, bool]


def _open(port: str, timeout: float) -> serial.SerialBase:
    """9600 baud 7E2, the Mark III's usual setting; a pty that refuses 7E2 gets 8N1.

    A pseudo-terminal carries bytes whatever the framing, and some kernels refuse
    7 data bits or parity on one (seen on reopening a pty), so the fallback loses
    nothing there; on a real port 7E2 is what the controller needs.
    """
    if "://" in port:
        return serial.serial_for_url(port, timeout=timeout)
    try:
        return serial.Serial(port, 9600, bytesize=serial.SEVENBITS, parity=serial.PARITY_EVEN,
                             stopbits=serial.STOPBITS_TWO, timeout=timeout)
    except (serial.SerialException, termios.error) as exc:
        if "Invalid argument" not in str(exc):
            raise
        return serial.Serial(port, 9600, timeout=timeout)


class RhinoClient:
    """The controller's commands as methods; long moves split to fit the 8-bit counter."""

    def __init__(self, port: str | serial.SerialBase, timeout: float = 2.0,
                 poll_interval: float = 0.0, simulator: bool = True, baud: int = 9600) -> None:
        self.port = _open(port, timeout) if isinstance(port, str) else port
        self.poll_interval = poll_interval  # pause between polls: 0 for fast mode
        self.simulator = simulator  # False on a real Mark III: no environment commands
        self.baud = baud  # the line's rate: how long a long reply (a picture) takes to arrive
        self._fresh = True  # nothing read yet: the first bytes may be the server's refusal
        self._held = b""  # bytes read ahead while looking for that refusal
        self._opened = time.monotonic()

    def __enter__(self) -> "RhinoClient":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self.port.close()

    # -- bytes -------------------------------------------------------------------------------
    def _read(self, size: int) -> bytes:
        """Up to `size` bytes (fewer on timeout); the first read looks for a busy refusal."""
        data, self._held = self._held[:size], self._held[size:]
        if len(data) < size:
            data += self.port.read(size - len(data))
        if self._fresh:
            self._fresh = False
            data = self._check_refusal(data, size)
        return data

    def _readline(self) -> bytes:
        if b"\n" in self._held:
            line, _, self._held = self._held.partition(b"\n")
            return line + b"\n"
        line, self._held = self._held + self.port.readline(), b""
        if self._fresh:
            self._fresh = False
            if line.startswith(BUSY):
                raise LineBusy(line.decode("ascii", "replace").strip())
        return line

    def _check_refusal(self, data: bytes, size: int) -> bytes:
        """A first reply starting `~` may be the refusal (or a question's answer of 94):
        read on just far enough to tell, keeping what was read for the next calls."""
        if not data.startswith(b"~"):
            return data
        # A short look, by polling: setting port.timeout would reconfigure a pty, which may
        # refuse 7E2 on a reopened one.
        seen, deadline = data, time.monotonic() + 0.2
        try:
            while len(seen) < len(BUSY) and BUSY.startswith(seen) and time.monotonic() < deadline:
                waiting = self.port.in_waiting
                if waiting:
                    seen += self.port.read(min(waiting, len(BUSY) - len(seen)))
                else:
                    time.sleep(0.002)
            if seen.startswith(BUSY):
                seen += b"" if b"\n" in seen else self.port.readline()
        except (serial.SerialException, OSError):  # the server closed: what came is all there is
            pass
        if seen.startswith(BUSY):
            raise LineBusy(seen.decode("ascii", "replace").strip())
        self._held = seen[size:] + self._held
        return seen[:size]

    def command(self, text: str) -> None:
        """Send one controller command that has no reply."""
        self.port.write(text.encode("ascii") + b"\r")

    def ask(self, text: str) -> int:
        """Send one command that has a reply and return the reply byte."""
        self.port.write(text.encode("ascii") + b"\r")
        reply = self._read(1)
        if not reply:
            raise ControllerTimeout(f"no reply to {text!r} within {self.port.timeout} s")
        return reply[0]

    def env_command(self, text: str) -> str:
        """An environment command (~...); returns its first reply line."""
        self.port.write(text.encode("ascii") + b"\r")
        line = self._readline()
        if not line:
            raise ControllerTimeout(f"no reply to {text!r}")
        return line.decode("ascii", "replace").rstrip("\r\n")

    # -- Line protocol -----------------------------------------------------------------------
    def send(self, commands: str) -> bytes:
        """Send CR-separated commands; return the reply bytes of those that have one."""
        expected = reply_length(commands)  # a refused command sends nothing back
        for piece in commands.replace("\n", "\r").split("\r"):
            if piece:
                self.port.write(piece.encode("latin-1") + b"\r")
        return self._read(expected) if expected else b""

    def wait(self, seconds: float) -> None:
        """Let time pass: ~WAIT on the simulator (fast mode has no clock but the line's),
        a plain sleep on a real controller."""
        if self.simulator:
            self.env_command(f"~WAIT {max(0.0, seconds) * 1000:.3f}")
        else:
            time.sleep(seconds)

    def time(self) -> float:
        """Sim seconds since reset (`~TIME`): the simulator's clock, which fast mode runs only
        as bytes and `~WAIT`s pass; on a real controller, the wall clock since connecting."""
        if not self.simulator:
            return time.monotonic() - self._opened
        reply = self.env_command("~TIME")
        if not reply.startswith("~TIME "):
            raise ControllerTimeout(f"~TIME answered {reply!r}")
        return float(reply.split()[1])

    # -- the commands ------------------------------------------------------------------------
    def move(self, channel: str, counts: int) -> None:
        _check_channel(channel)
        if not -MAX_MOVE <= counts <= MAX_MOVE:
            raise ValueError(f"a move is -{MAX_MOVE}..{MAX_MOVE} counts; use move_long for {counts}")
        self.command(f"{channel}{counts:+d}")

    def question(self, channel: str) -> int:
        """The magnitude of channel's error counter."""
        _check_channel(channel)
        return decode_question(self.ask(f"{channel}?"))

    def stop(self, channel: str) -> None:
        _check_channel(channel)
        self.command(f"{channel}X")

    def inquire(self) -> Inputs:
        """All switches and inputs, decoded from IA, JA and KA."""
        bits: dict[str | int, int] = {}
        for register in "IJK":
            bits.update(decode_inquiry(register, self.ask(f"{register}A")))
        return Inputs({c: not bits[c] for c in CHANNELS},
                      {n: bool(bits[n]) for n in range(1, 9)})

    def switches(self) -> dict[str, bool]:
        return self.inquire().switches

    def output(self, number: int, high: bool) -> None:
        if not 1 <= number <= 8:
            raise ValueError(f"outputs are 1-8, got {number}")
        self.command(f"{'P' if high else 'R'}{number}A")

    def aux(self, port: int, on: bool) -> None:
        self.command(aux_command(port, on))

    def reset(self) -> None:
        self.command("QA")

    def wait_idle(self, channels: str, timeout: float = 30.0, below: int = 1) -> bool:
        """Poll until every channel's error is below `below`; False on timeout (a stall)."""
        deadline = time.monotonic() + timeout
        polls = 0
        while True:
            if all(self.question(c) < below for c in channels):
                return True
            polls += 1
            if time.monotonic() > deadline or polls > 200_000:
                return False
            if self.poll_interval:
                time.sleep(self.poll_interval)

    def move_long(self, channel: str, counts: int, chunk: int = 60, timeout: float = 60.0) -> bool:
        """Move any distance: chunks the 8-bit counter can hold, each left to drain."""
        _check_channel(channel)
        if not 1 <= chunk <= MAX_MOVE:
            raise ValueError(f"chunk must be 1..{MAX_MOVE}")
        left = int(counts)
        while left:
            step = max(-chunk, min(chunk, left))
            self.move(channel, step)
            left -= step
            if not self.wait_idle(channel, timeout, below=max(1, chunk // 3) if left else 1):
                return False
        return True

    # -- environment commands ----------------------------------------------------------------
    def reset_workcell(self, seed: int | None = None) -> str:
        return self.env_command("~RESET" + (f" {seed}" if seed is not None else ""))

    def blocks(self) -> list[dict]:
        """The block configuration vector: name, position (cm), roll/pitch/yaw (deg), size (cm)."""
        head = self.env_command("~BLOCKS")
        count = int(head.split()[1])
        out = []
        for _ in range(count):
            name, *numbers = self._readline().decode("ascii").split()
            x, y, z, roll, pitch, yaw, sx, sy, sz = map(float, numbers)
            out.append({"name": name, "position": (x, y, z), "rpy": (roll, pitch, yaw),
                        "size": (sx, sy, sz)})
        return out

    def picture(self):
        """The overhead camera image as a numpy array (height x width, uint8).

        It is ~19 KB at 160 x 120 (77 KB at the vision workcell's 320 x 240), so on a
        realtime line it takes as long as the bytes take at `baud` (11 bits each: about
        22 s at 9600 for 160 x 120, 88 s for 320 x 240): the read's timeout is that time,
        worked out from the `~PGM nbytes` header, plus the client's own timeout.
        """
        import numpy as np

        head = self.env_command("~PICTURE")
        if not head.startswith("~PGM "):
            raise RuntimeError(f"~PICTURE answered {head!r}")
        size = int(head.split()[1])
        wait = (self.port.timeout or 0.0) + size * BITS_PER_CHAR / self.baud
        deadline, data = time.monotonic() + wait, b""
        while len(data) < size and (self.port.timeout is None or time.monotonic() < deadline):
            chunk = self._read(size - len(data))  # each read waits up to the port's timeout
            if not chunk and not self.port.timeout:
                time.sleep(0.001)  # a non-blocking port: do not spin
            data += chunk
        if len(data) < size:
            raise ControllerTimeout(f"the picture stopped after {len(data)} of {size} bytes")
        header, _, rest = data.partition(b"\n255\n")
        width, height = map(int, header.split()[1:3])
        return np.frombuffer(rest, np.uint8).reshape(height, width)


def _check_channel(channel: str) -> None:
    if channel not in CHANNELS or len(channel) != 1:
        raise ValueError(f"channel must be one of A-H, got {channel!r}")
