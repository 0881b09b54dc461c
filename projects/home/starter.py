"""HOME starter: search for each limit switch and stop at the middle of its window (README.md)."""


def home(line):
    """`line.send(commands)` returns the reply bytes; `line.wait(seconds)` lets time pass."""
    raise NotImplementedError
