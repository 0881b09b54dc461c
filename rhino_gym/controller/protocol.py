"""The Mark III command language: parsing text into typed commands.

Grammar (DESIGN.md section 4): `an` move (n signed, -95..95, at most two
digits, + optional), `a?` question, `aX` stop, `IA` `JA` `KA` inquiries,
`LA` `MA` `NA` `OA` aux ports, `PmA` `RmA` output lines, `QA` reset. Channels
are A-H. Commands are upper case: lower case is refused with a hint, since the
real controller ignores it.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

CHANNELS = "ABCDEFGH"
MAX_MOVE = 95


class ProtocolError(ValueError):
    """A command the controller does not accept; the message says why."""


@dataclass(frozen=True)
class Move:
    channel: str
    counts: int


@dataclass(frozen=True)
class Question:
    channel: str


@dataclass(frozen=True)
class Stop:
    channel: str


@dataclass(frozen=True)
class Inquiry:
    register: str  # "I", "J" or "K"


@dataclass(frozen=True)
class Aux:
    port: int  # 1 or 2
    on: bool


@dataclass(frozen=True)
class Output:
    line: int  # 1..8
    high: bool


@dataclass(frozen=True)
class Reset:
    pass


Command = Move | Question | Stop | Inquiry | Aux | Output | Reset

_MOVE = re.compile(r"([A-H])([+-]?)(\d+)")
_AUX = {"LA": Aux(1, True), "MA": Aux(1, False), "NA": Aux(2, True), "OA": Aux(2, False)}


def parse(text: str) -> Command:
    """One command (without its terminator) to a typed command, or ProtocolError."""
    command = text.strip(" \t")
    if not command:
        raise ProtocolError("empty command")
    if not command.isascii() or not command.isprintable():
        raise ProtocolError(f"command {text!r} holds a non-printable or non-ASCII character")
    if command != command.upper():
        raise ProtocolError(f"unknown command {command!r}: commands are upper case "
                            f"(did you mean {command.upper()!r}?)")
    if len(command) == 2 and command[0] in CHANNELS:
        if command[1] == "?":
            return Question(command[0])
        if command[1] == "X":
            return Stop(command[0])
    if command in ("IA", "JA", "KA"):
        return Inquiry(command[0])
    if command in _AUX:
        return _AUX[command]
    if command == "QA":
        return Reset()
    if len(command) == 3 and command[0] in "PR" and command[2] == "A":
        if command[1] in "12345678":
            return Output(int(command[1]), command[0] == "P")
        raise ProtocolError(f"output line in {command!r} must be 1-8")
    match = _MOVE.fullmatch(command)
    if match:
        channel, sign, digits = match.groups()
        if len(digits) > 2:
            raise ProtocolError(f"move {command!r} has more than two digits: the largest move "
                                f"is {MAX_MOVE} counts")
        counts = int(digits) * (-1 if sign == "-" else 1)
        if abs(counts) > MAX_MOVE:
            raise ProtocolError(f"move {command!r} is out of range: -{MAX_MOVE}..{MAX_MOVE}")
        return Move(channel, counts)
    if command[0].isalpha() and command[0] not in CHANNELS and re.fullmatch(r".[+-]?\d+", command):
        raise ProtocolError(f"malformed move {command!r}: channel {command[0]!r} is not one of A-H")
    if command[0] in CHANNELS and len(command) > 1 and command[1] in "+-0123456789":
        raise ProtocolError(f"malformed move {command!r}: expected a letter A-H and a signed "
                            f"integer -{MAX_MOVE}..{MAX_MOVE}, like 'D-45'")
    raise ProtocolError(f"unknown command {command!r}")


_PARSED: dict[str, Command | ProtocolError] = {}
_PARSED_LIMIT = 4096


def parse_cached(text: str) -> Command | ProtocolError:
    """parse() with a bounded memo: programs send the same few commands over and over.

    Returns the error instead of raising it, since the hot path only reports it.
    """
    found = _PARSED.get(text)
    if found is None:
        try:
            found = parse(text)
        except ProtocolError as exc:
            found = exc
        if len(_PARSED) >= _PARSED_LIMIT:
            _PARSED.clear()
        _PARSED[text] = found
    return found


def split_commands(text: str) -> list[str]:
    """Split a step's text into commands at CR, LF or CRLF; empty lines are dropped.

    A final piece without a terminator counts as a command: one env step is a
    complete unit. (A serial stream waits for the terminator instead: see
    LineAssembler.)
    """
    if "\n" in text:
        text = text.replace("\r\n", "\r").replace("\n", "\r")
    return [piece for piece in text.split("\r") if piece and piece.strip(" \t")]


class LineAssembler:
    """Turns a byte stream into complete commands, as the controller's input buffer does.

    A line longer than `max_line` is dropped whole and reported, so a flood of
    garbage cannot grow memory without bound.
    """

    def __init__(self, max_line: int = 64) -> None:
        self.max_line = max_line
        self._buffer = bytearray()
        self._overlong = False
        self._last_was_cr = False

    def feed(self, data: bytes) -> list[str | ProtocolError]:
        """Complete commands (or errors for overlong lines) found in `data`."""
        out: list[str | ProtocolError] = []
        if self._last_was_cr and data[:1] == b"\n":  # the LF of a CRLF split across reads
            data = data[1:]
        self._last_was_cr = data[-1:] == b"\r"
        pieces = _TERMINATOR.split(data)
        for piece in pieces[:-1]:  # each ended by a terminator
            self._buffer += piece
            if self._overlong or len(self._buffer) > self.max_line:
                out.append(ProtocolError(f"command longer than {self.max_line} bytes dropped"))
            elif self._buffer.strip(b" \t"):
                out.append(self._buffer.decode("latin-1"))
            self._buffer.clear()
            self._overlong = False
        self._buffer += pieces[-1]  # the unfinished rest
        if len(self._buffer) > self.max_line:
            self._overlong = True
            self._buffer.clear()
        return out


_TERMINATOR = re.compile(rb"\r\n|\r|\n")
