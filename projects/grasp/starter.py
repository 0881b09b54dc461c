"""GRASP starter: close on the block, poll A? until the stall shows, clear it (see README.md)."""


def grasp(line):
    """`line.send(commands)` returns the reply bytes; `line.wait(seconds)` lets time pass."""
    raise NotImplementedError
