"""The one-line status text of the original simulator, shown in the rendered view and the terminal.

Fields can be switched on and off (the command mode's status-line options):
time, error counters, closed switches, faults and the last command or error.
"""
from __future__ import annotations

from dataclasses import dataclass

from rhino_gym.controller import CHANNELS, MarkIII


_ERRORS_FORMAT = " ".join(f"{c}%+d" for c in CHANNELS)


@dataclass
class StatusOptions:
    time: bool = True
    errors: bool = True
    switches: bool = True
    faults: bool = True
    last: bool = True


def fault_channels(controller: MarkIII) -> tuple[str, str]:
    """The channels now stalled, and those in thermal fault, as strings like "A"."""
    stalled = thermal = ""
    for channel, state in zip(CHANNELS, controller.channels):
        if state.stalled:
            stalled += channel
        elif state.thermal:
            thermal += channel
    return stalled, thermal


def status_text(controller: MarkIII, options: StatusOptions = StatusOptions(),
                last_command: str = "", last_error: str = "") -> str:
    """Format the status line, e.g. `t=  1.25  A+40 B+0 ...  sw:BCDEF  STALL:A  > A?`.

    Built every step, so it is plain %-formatting rather than anything clever.
    """
    parts = []
    if options.time:
        parts.append("t=%7.2f" % controller.time)
    if options.errors:
        parts.append(_ERRORS_FORMAT % tuple(state.error for state in controller.channels))
    if options.switches:
        closed = "".join([c for c, shut in zip(CHANNELS, controller.switch_closed) if shut])
        parts.append("sw:" + (closed or "-"))
    if options.faults:
        stalled, thermal = fault_channels(controller)
        if stalled:
            parts.append("STALL:" + stalled)
        if thermal:
            parts.append("THERMAL:" + thermal)
    if options.last:
        if last_error:
            parts.append("ERR " + last_error)
        elif last_command:
            parts.append("> " + last_command)
    return "  ".join(parts)
