"""A controller line over an env: what a reference solution talks to.

Solutions are written against two calls, `send(commands) -> reply bytes` and
`wait(seconds)`, so the same code drives an env in-process (EnvLine, one env
step per send) or the simulated controller over a serial port.
"""
from __future__ import annotations

from typing import Protocol

import gymnasium as gym


class Line(Protocol):
    def send(self, commands: str) -> bytes: ...

    def wait(self, seconds: float) -> None: ...


class EnvLine:
    """Each send is one env step; records the last info and whether the episode ended."""

    def __init__(self, env: gym.Env) -> None:
        self.env = env
        self.info: dict = {}
        self.done = False
        self.steps = 0

    def send(self, commands: str) -> bytes:
        _, _, terminated, truncated, self.info = self.env.step(commands)
        self.steps += 1
        self.done = bool(terminated or truncated)
        return self.info["replies"]

    def wait(self, seconds: float) -> None:
        period = self.env.unwrapped.control_period
        for _ in range(max(1, round(seconds / period))):
            if self.done:
                return
            self.send("")
