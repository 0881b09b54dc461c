"""A controller line as a program sees it: send commands, get reply bytes, let time pass.

Programs are written against two calls, `send(commands) -> reply bytes` and
`wait(seconds)`, so the same code drives the simulated controller over a serial
port (rhino_gym.client.RhinoClient), an env in-process (rhino_gym.envs.line.EnvLine)
or a bare Rig (RigLine). Pure Python, so graded programs may import it.
"""
from __future__ import annotations

from typing import Protocol

from rhino_gym.controller.protocol import decode_question


class Line(Protocol):
    """Anything a program can drive the controller through."""

    def send(self, commands: str) -> bytes: ...

    def wait(self, seconds: float) -> None: ...


class TimedLine(Line, Protocol):
    """A line that also tells the sim time, for programs that keep a schedule (RATE's rate
    controller): over the serial line `~TIME`, in-process the Rig's clock."""

    def time(self) -> float: ...


def drive_counts(line: Line, moves: dict[str, int], chunk: int = 40,
                 timeout: float = 60.0) -> bool:
    """Move each channel by its count, in chunks the error counter can hold, all at once.

    Each step sends at most `chunk` counts per channel and waits for the
    counters to drain below `chunk` before sending more, so nothing overflows.
    Returns False if the counters have not drained by `timeout` (a stall).
    """
    left = {channel: int(n) for channel, n in moves.items() if int(n)}
    channels = sorted(set(moves))
    if not channels:
        return True
    query = "\r".join(f"{c}?" for c in channels)
    steps, limit = 0, max(1, round(timeout / 0.05))
    pending = {c: 0 for c in channels}
    while steps < limit:
        sends = []
        for c in channels:
            if left.get(c) and pending[c] < chunk:
                n = max(-chunk, min(chunk, left[c]))
                left[c] -= n
                sends.append(f"{c}{n:+d}")
        reply = line.send("\r".join(sends + [query]))
        steps += 1
        if len(reply) < len(channels):
            return False
        pending = {c: decode_question(reply[k]) for k, c in enumerate(channels)}
        if not any(left.values()) and all(v == 0 for v in pending.values()):
            return True
    return False
