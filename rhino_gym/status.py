"""The one-line status text of the original simulator, shown in the rendered view and the terminal.

Fields can be switched on and off (the command mode's status-line options):
time, error counters, closed switches, faults and the last command or error.
"""
from __future__ import annotations

from dataclasses import dataclass

from rhino_gym.controller import CHANNELS, MarkIII


_ERRORS_FORMAT = " ".join(f"{c}{{:+d}}" for c in CHANNELS)


@dataclass
class StatusOptions:
    time: bool = True
    errors: bool = True
    switches: bool = True
    faults: bool = True
    last: bool = True


def status_line(controller: MarkIII, options: StatusOptions = StatusOptions(),
                last_command: str = "", last_error: str = "") -> str:
    """Format the status line, e.g. `t=  1.25 A+40 B+0 ... sw:B-F stall:A  D-45`."""
    parts = []
    if options.time:
        parts.append(f"t={controller.time:7.2f}")
    if options.errors:
        parts.append(_ERRORS_FORMAT.format(*controller.errors()))
    if options.switches:
        closed = "".join(c for c, shut in zip(CHANNELS, controller.switch_closed) if shut)
        parts.append(f"sw:{closed or '-'}")
    if options.faults:
        stalled = "".join(c for c, s in zip(CHANNELS, controller.stalled()) if s)
        hot = "".join(c for c, s in zip(CHANNELS, controller.thermal()) if s)
        if stalled:
            parts.append(f"STALL:{stalled}")
        if hot:
            parts.append(f"THERMAL:{hot}")
    if options.last:
        if last_error:
            parts.append(f"ERR {last_error}")
        elif last_command:
            parts.append(f"> {last_command}")
    return "  ".join(parts)
