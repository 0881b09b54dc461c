"""The one-line status text of the original simulator, shown in the rendered view and the terminal.

Fields can be switched on and off (the command mode's status-line options):
time, error counters, closed switches, faults and the last command or error.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import compress

from rhino_gym.controller import CHANNELS, MarkIII



class _Signed(dict):
    """Counts as signed text ("+40", "-3", "+0"): the 8-bit counters' range made once (a
    lookup is a third of the cost of `%+d`), anything else formatted when asked."""

    def __missing__(self, value: int) -> str:
        return "%+d" % value


_SIGNED = _Signed({value: "%+d" % value for value in range(-128, 128)})
_ERRORS_FORMAT = " ".join(f"{c}%s" for c in CHANNELS)
_HEAD_FORMAT = f"t=%7.2f  {_ERRORS_FORMAT}  sw:%s"  # time, errors and switches in one go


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

    Built every step (it is in every env step's info), so it is plain %-formatting and
    C-level filtering rather than anything clever.
    """
    signed = _SIGNED
    if options.time and options.errors and options.switches:  # as shown unless switched off
        parts = [_HEAD_FORMAT % (controller.time,
                                 *[signed[state.error] for state in controller.channels],
                                 "".join(compress(CHANNELS, controller.switch_closed)) or "-")]
    else:
        parts = []
        if options.time:
            parts.append("t=%7.2f" % controller.time)
        if options.errors:
            parts.append(_ERRORS_FORMAT % tuple([signed[state.error] for state in controller.channels]))
        if options.switches:
            parts.append("sw:" + ("".join(compress(CHANNELS, controller.switch_closed)) or "-"))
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
