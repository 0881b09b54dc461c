"""The one-line status text of the original simulator, shown in the rendered view and the terminal.

Fields can be switched on and off (the command mode's status-line options):
time, error counters, closed switches, faults and the last command or error.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import compress
from operator import attrgetter

from rhino_gym.controller import CHANNELS, MarkIII


class _Signed(dict):
    """Counts as signed text ("+40", "-3", "+0"): the 8-bit counters' range made once (a
    lookup is a third of the cost of `%+d`), anything else formatted when asked."""

    def __missing__(self, value: int) -> str:
        return "%+d" % value


_SIGNED = _Signed({value: "%+d" % value for value in range(-128, 128)})
_ERRORS_FORMAT = " ".join(f"{c}%s" for c in CHANNELS)
_HEAD_FORMAT = f"t=%7.2f  {_ERRORS_FORMAT}  sw:%s"  # time, errors and switches in one go
_ERROR, _STALLED, _THERMAL = attrgetter("error"), attrgetter("stalled"), attrgetter("thermal")


@dataclass
class StatusOptions:
    time: bool = True
    errors: bool = True
    switches: bool = True
    faults: bool = True
    last: bool = True


def fault_channels(controller: MarkIII) -> tuple[str, str]:
    """The channels now stalled, and those in thermal fault, as strings like "A"."""
    states = controller.channels
    if not (any(map(_STALLED, states)) or any(map(_THERMAL, states))):
        return "", ""  # as almost always: looked over without a Python loop
    stalled = thermal = ""
    for channel, state in zip(CHANNELS, states):
        if state.stalled:
            stalled += channel
        elif state.thermal:
            thermal += channel
    return stalled, thermal


def status_text(controller: MarkIII, options: StatusOptions = StatusOptions(),
                last_command: str = "", last_error: str = "") -> str:
    """Format the status line, e.g. `t=  1.25  A+40 B+0 ...  sw:BCDEF  STALL:A  > A?`.

    Built every step (it is in every env step's info), so it is one %-format fed by C-level
    iteration (map, attrgetter, compress), with no Python loop over the channels.
    """
    errors = map(_SIGNED.__getitem__, map(_ERROR, controller.channels))  # no Python loop
    if options.time and options.errors and options.switches:  # as shown unless switched off
        parts = [_HEAD_FORMAT % (controller.time, *errors,
                                 "".join(compress(CHANNELS, controller.switch_closed)) or "-")]
    else:
        parts = []
        if options.time:
            parts.append("t=%7.2f" % controller.time)
        if options.errors:
            parts.append(_ERRORS_FORMAT % tuple(errors))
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
