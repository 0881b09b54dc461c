"""Controller lines in-process (rhino_gym.controller.line.Line): over an env, or over a bare Rig.

EnvLine makes each send one env step (the demo, the tests); RigLine runs a
send's commands on a Rig and one period passes (checkers).
"""
from __future__ import annotations

import gymnasium as gym

from rhino_gym.controller import split_commands
from rhino_gym.sim import Rig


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

    def time(self) -> float:
        """Sim seconds since the env's reset."""
        return float(self.env.unwrapped.rig.time)


class RigLine:
    """Each send runs its commands on a Rig, then one `period` of sim time passes."""

    def __init__(self, rig: Rig, period: float = 0.05) -> None:
        self.rig = rig
        self.period = period

    def send(self, commands: str) -> bytes:
        replies = b"".join(self.rig.execute(c).reply for c in split_commands(commands))
        self.rig.advance(self.period)
        return replies

    def wait(self, seconds: float) -> None:
        self.rig.advance(seconds)

    def time(self) -> float:
        """Sim seconds since the Rig's reset."""
        return self.rig.time
