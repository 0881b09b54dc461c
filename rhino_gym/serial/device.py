"""The simulated controller behind a serial line: bytes in, reply bytes out, sim time kept.

One SimDevice owns one env (its workcell, arm and Mark III). Transports hand it
the bytes they read, per connection, and send back what it answers.

Time:
* mode "fast": the sim advances only by the time the bytes take on the line
  (each character's time at the baud rate, for the command and its reply), so a
  run is deterministic and as fast as the machine allows. A program that wants
  time to pass without talking polls, as the book's programs do, or sends ~WAIT.
* mode "realtime": the sim follows the wall clock (times `speed`); each reply
  appears only after the controller's latency and its characters' time on the
  line, so a program that reads too early gets nothing, as with the real one.
"""
from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass

import gymnasium

from rhino_gym.controller import LineAssembler, ProtocolError
from rhino_gym.serial.envcommands import PREFIX, run_env_command
from rhino_gym.serial.linetime import char_time

CONTROLLER_LATENCY = 0.002  # s from a command's terminator to its reply starting (realtime)
SERVO_SUBSTEPS = 2  # the servo period on the line: 2 physics substeps, 1/60 s
HISTORY_LIMIT = 200_000


@dataclass
class Pending:
    """A reply waiting for its time on the line (realtime mode)."""

    due: float  # wall-clock time it may be sent
    data: bytes


class Connection:
    """One client's side of the line: its partial command and its replies in waiting."""

    def __init__(self) -> None:
        self.assembler = LineAssembler(max_line=256)
        self.pending: deque[Pending] = deque()


class SimDevice:
    """An env made to behave like a Mark III on a serial line."""

    def __init__(self, env_id: str = "RhinoGym/Home-v0", seed: int | None = 0,
                 mode: str = "fast", baud: int = 9600, env=None, **env_kwargs) -> None:
        if mode not in ("fast", "realtime"):
            raise ValueError(f"mode must be 'fast' or 'realtime', got {mode!r}")
        import rhino_gym  # noqa: F401  (registers the envs)

        self.env = env if env is not None else gymnasium.make(env_id, **env_kwargs).unwrapped
        self.mode = mode
        self.baud = baud
        self.char_time = char_time(baud)
        self.speed = 1.0
        self.seed = seed
        self.protocol_errors = 0
        self.commands = 0
        self.history: list[tuple[float, tuple[int, ...]]] = []  # (sim time, encoder counts)
        self._owed = 0.0  # sim seconds not yet stepped (less than one servo period)
        self._hold = 0.0  # realtime: wall seconds to hold the next reply back (~WAIT)
        self._wall = time.monotonic()
        self.reset(seed)

    # -- time ----------------------------------------------------------------------------------
    @property
    def servo_period(self) -> float:
        return SERVO_SUBSTEPS * self.env.world.time_step

    def wait(self, seconds: float) -> None:
        """Let sim time pass, whole servo periods at a time (in realtime mode the clock
        does that; the reply of a ~WAIT is held back instead)."""
        if self.mode == "realtime":
            self._hold = seconds / self.speed
            return
        self._advance(seconds)

    def _advance(self, seconds: float) -> None:
        self._owed += seconds
        periods = int(self._owed / self.servo_period + 1e-9)
        if periods:
            self._owed -= periods * self.servo_period
            for _ in range(periods):
                self.env.advance(SERVO_SUBSTEPS)
                self._record()
                if self.first_success is None and self.env.is_success():
                    self.first_success = self.env.controller.time

    def _record(self) -> None:
        """Every servo period's encoder counts (graders look for where the arm rested)."""
        if len(self.history) < HISTORY_LIMIT:
            self.history.append((self.env.controller.time, tuple(self.env.encoder_counts())))

    def tick(self, now: float | None = None) -> None:
        """Realtime mode: catch the sim up with the wall clock."""
        now = time.monotonic() if now is None else now
        elapsed, self._wall = now - self._wall, now
        if self.mode == "realtime":
            self._advance(min(elapsed, 0.5) * self.speed)  # a stalled host never makes it leap

    def reset(self, seed: int | None = None) -> int | None:
        """A fresh workcell (the grader's hidden seed, or a client's ~RESET)."""
        self.seed = seed if seed is not None else self.seed
        self.env.reset(seed=self.seed)
        self._owed = 0.0
        self.history = [(0.0, tuple(self.env.encoder_counts()))]
        self.first_success: float | None = None  # sim time the task first succeeded
        return self.seed

    # -- bytes ---------------------------------------------------------------------------------
    def receive(self, connection: Connection, data: bytes) -> None:
        """Take bytes from a client; replies go to connection.pending."""
        for item in connection.assembler.feed(data):
            if isinstance(item, ProtocolError):
                self.protocol_errors += 1
                self.env.controller.report_line_error(str(item))
                continue
            self.commands += 1
            if item.startswith(PREFIX):
                reply = run_env_command(self, item)
            else:
                result = self.env.execute(item)
                reply = result.reply
                if result.error:
                    self.protocol_errors += 1
            line_time = (len(item) + 1 + len(reply)) * self.char_time
            if self.mode == "fast":
                self._advance(line_time)
                due = 0.0
            else:
                due = (time.monotonic() + CONTROLLER_LATENCY + len(reply) * self.char_time
                       + self._hold)
                self._hold = 0.0
            if reply:
                connection.pending.append(Pending(due, reply))

    def ready(self, connection: Connection, now: float | None = None) -> bytes:
        """Reply bytes whose time has come."""
        now = time.monotonic() if now is None else now
        out = bytearray()
        while connection.pending and connection.pending[0].due <= now:
            out += connection.pending.popleft().data
        return bytes(out)

    def next_due(self, connection: Connection) -> float | None:
        return connection.pending[0].due if connection.pending else None

    def close(self) -> None:
        self.env.close()
