"""The Mark III controller model: protocol parsing and controller state (no physics, no I/O)."""
from rhino_gym.controller.mark3 import COUNTER_MAX, COUNTER_MIN, Event, MarkIII, Result, ServoTiming
from rhino_gym.controller.protocol import (
    CHANNELS, Aux, Command, Inquiry, LineAssembler, Move, Output, ProtocolError, Question, Reset,
    Stop, parse, split_commands,
)

__all__ = [
    "MarkIII", "Result", "Event", "ServoTiming", "COUNTER_MIN", "COUNTER_MAX", "CHANNELS",
    "Command", "Move", "Question", "Stop", "Inquiry", "Aux", "Output", "Reset",
    "ProtocolError", "parse", "split_commands", "LineAssembler",
]
