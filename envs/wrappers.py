"""CommandChoice: a text-mode env driven by a Discrete choice among a few controller strings.

Some projects are about commands a numeric action cannot say: GRASP is won by
`AX` (stop the gripper motor, which clears its stall), not by any move. An
agent that picks one of a handful of command strings each step learns such a
task with a plain Discrete policy (PPO, DQN), and what it sends is still the
controller's own protocol, visible in `info["commands"]`.

    env = CommandChoice(gymnasium.make("RhinoGym/Grasp-v0", obs_mode="state",
                                       normalize=True), ["", "A+5", "A-5", "AX"])
"""
from __future__ import annotations

from collections.abc import Sequence

import gymnasium
import numpy as np
from gymnasium import spaces

from rhino_gym.controller import split_commands

__all__ = ["CommandChoice", "GRASP_COMMANDS", "SwitchEdges", "EDGE_SCALE"]

GRASP_COMMANDS = ("", "A+5", "A-5", "AX")  # wait, close, open, stop the gripper


class CommandChoice(gymnasium.ActionWrapper):
    """Action k sends `commands[k]` (CR-separated controller commands; "" waits)."""

    def __init__(self, env: gymnasium.Env, commands: Sequence[str] = GRASP_COMMANDS) -> None:
        super().__init__(env)
        if getattr(env.unwrapped, "action_mode", None) != "text":
            raise ValueError("CommandChoice sends controller strings: make the env with "
                             "action_mode='text' (the default)")
        if isinstance(commands, (str, bytes)):
            raise ValueError(f"commands is a list of command strings, e.g. [{commands!r}], "
                             f"not one string (which would be split into its characters)")
        commands = [str(c) for c in commands]
        if not commands:
            raise ValueError("CommandChoice needs at least one command string")
        for text in commands:
            if not env.action_space.contains(text):
                raise ValueError(f"{text!r} is not a text action this env takes "
                                 f"(printable ASCII and CR/LF, at most 512 characters)")
            split_commands(text)  # a string the line splitter refuses fails here, not mid-episode
        self.commands = tuple(commands)
        self.action_space = spaces.Discrete(len(self.commands))

    def action(self, action) -> str:
        value = np.asarray(action).reshape(-1)
        if value.size != 1 or not np.isfinite(value[0]) or value[0] != int(value[0]):
            raise ValueError(f"a CommandChoice action is one whole number 0..{len(self.commands) - 1}, "
                             f"got {action!r}")
        index = int(value[0])
        if not 0 <= index < len(self.commands):
            raise ValueError(f"choice {index} is not one of 0..{len(self.commands) - 1} "
                             f"({', '.join(map(repr, self.commands))})")
        return self.commands[index]


def grasp_choice(**kwargs) -> CommandChoice:
    """RhinoGym/GraspChoice-v0: Grasp-v0 (keywords as given) driven by GRASP_COMMANDS."""
    from rhino_gym.envs.grasp import GraspEnv

    return CommandChoice(GraspEnv(**kwargs), GRASP_COMMANDS)


EDGE_SCALE = 32.0  # counts: an edge's offset from the motor reads as counts / 32 (clipped to 1)


class SwitchEdges(gymnasium.ObservationWrapper):
    """Adds `edges` to a state Dict: what a homing program remembers of the limit switches.

    HOME hides where home is; the switches show it only while a motor is inside its
    window, so a policy that sees one step at a time cannot find the window's centre.
    This wrapper keeps, from the observations alone (the encoder counts and the switch
    bits), for each arm motor: whether its switch has closed this episode, and the
    upper and lower edges of its window once seen (halfway between the last count that
    read closed and the first that read open, moving up or down), as offsets from the
    motor now. Five numbers a motor: entered, upper seen, upper - now, lower seen,
    lower - now (counts / EDGE_SCALE).
    """

    def __init__(self, env: gymnasium.Env) -> None:
        super().__init__(env)
        from rhino_gym.controller import CHANNELS
        from rhino_gym.envs.observation import encoder_scales

        unwrapped = env.unwrapped
        if getattr(unwrapped, "obs_mode", None) != "state":
            raise ValueError("SwitchEdges reads the state Dict: make the env with obs_mode='state'")
        self._channels = [CHANNELS.index(m.channel) for m in unwrapped.robot.motors]
        scales = encoder_scales(unwrapped.rig) if unwrapped.normalize else np.ones(len(CHANNELS))
        self._scales = np.asarray(scales, float)[self._channels]
        n = len(self._channels)
        self.observation_space = spaces.Dict({**env.observation_space.spaces,
                                              "edges": spaces.Box(-1.0, 1.0, (5 * n,), np.float32)})
        self._forget()

    def _forget(self) -> None:
        n = len(self._channels)
        self._entered = np.zeros(n, bool)
        self._upper: list[float | None] = [None] * n
        self._lower: list[float | None] = [None] * n
        self._last: tuple[np.ndarray, np.ndarray] | None = None

    def reset(self, **kwargs):
        self._forget()
        return super().reset(**kwargs)

    def counts(self, observation) -> np.ndarray:
        """The arm motors' encoder counts since reset, from an observation."""
        return np.asarray(observation["encoder"], float)[self._channels] * self._scales

    def observation(self, observation):
        position = self.counts(observation)
        closed = np.asarray(observation["switches"])[self._channels] < 0.5  # 0: closed
        if self._last is not None:
            was, was_closed = self._last
            for k in np.flatnonzero(was_closed & ~closed):  # just left the window
                edge = (was[k] + position[k]) / 2
                if position[k] > was[k]:
                    self._upper[k] = edge
                elif position[k] < was[k]:
                    self._lower[k] = edge
        self._entered |= closed
        self._last = (position, closed)
        edges = []
        for k, now in enumerate(position):
            edges.append(float(self._entered[k]))
            for edge in (self._upper[k], self._lower[k]):
                edges += [0.0, 0.0] if edge is None else \
                    [1.0, float(np.clip((edge - now) / EDGE_SCALE, -1.0, 1.0))]
        return {**observation, "edges": np.asarray(edges, np.float32)}


def home_edges(**kwargs) -> SwitchEdges:
    """RhinoGym/HomeCounts-v0: Home-v0 (keywords as given) with the switch edges remembered."""
    from rhino_gym.envs.home import HomeEnv

    return SwitchEdges(HomeEnv(**kwargs))
