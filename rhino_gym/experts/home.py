"""Home's expert: the HOME project's search, scan and centre, as a function of what it is shown.

HomeCounts-v0's observation carries SwitchEdges' memory (whether each switch has
closed, and its window's upper and lower edges once seen); with the clock and the
encoder counts that is all the expert reads, so its action is a function of the
observation (DAgger's labeller may ask it anywhere). Each arm motor, in counts
actions:

1. search, until its switch has closed: follow a zig-zag in time (legs to +60,
   -130, +200, -280 and +360 counts from the start, at SEARCH_SHARE of the
   motor's full speed), so home, 30 to 120 counts either way, is passed;
2. scan up one count a step until the switch opens above (the upper edge), then
   down one count a step until it opens below (the lower edge);
3. centre: to halfway between the edges, and hold.

The counts still in a motor's error counter are on their way: a target is sent
less them. The gripper stays still.
"""
from __future__ import annotations

import gymnasium
import numpy as np

from rhino_gym.controller import CHANNELS
from rhino_gym.envs.base import COUNTS_CHANNELS
from rhino_gym.envs.observation import ERROR_SCALE
from rhino_gym.envs.wrappers import EDGE_SCALE
from rhino_gym.experts.base import Expert

LEGS = (60, -130, 200, -280, 360)  # the search's turning points, counts from the start
SEARCH_SHARE = 0.36  # of a motor's full-speed counts a step, searching
SCAN = 1.0  # counts a step, scanning for an edge


def search_target(steps: float, rate: float) -> float:
    """Counts from the start the zig-zag has reached after `steps` steps at `rate` a step."""
    here, travel = 0.0, steps * rate
    for turn in LEGS:
        length = abs(turn - here)
        if travel <= length:
            return here + np.sign(turn - here) * travel
        travel -= length
        here = float(turn)
    return here


class HomeExpert(Expert):
    """Reads the observation (its `edges`, encoder counts, errors and clock) only."""

    def __call__(self, observation, env: gymnasium.Env) -> np.ndarray:
        unwrapped = env.unwrapped
        wrapper = _edges_wrapper(env)
        scale = unwrapped._counts_per_step  # full-speed counts a step, by COUNTS_CHANNELS
        position = wrapper.counts(observation)
        normalized = unwrapped.normalize
        errors = np.asarray(observation["error"], float) * (ERROR_SCALE if normalized else 1.0)
        seconds = float(observation["task"][0]) * (unwrapped.view.feature_scale() if normalized else 1.0)
        steps = seconds / unwrapped.control_period
        edges = np.asarray(observation["edges"], float).reshape(-1, 5)
        action = np.zeros(len(COUNTS_CHANNELS), np.float32)
        for k, motor in enumerate(unwrapped.robot.motors):
            entered, upper_seen, upper, lower_seen, lower = edges[k]
            column = COUNTS_CHANNELS.index(motor.channel)
            pending = errors[CHANNELS.index(motor.channel)]
            if upper_seen and lower_seen:  # centre
                move = (upper + lower) / 2 * EDGE_SCALE - pending
            elif entered:  # scan: up to the upper edge, then down to the lower
                move = -SCAN if upper_seen else SCAN
            else:  # search
                rate = SEARCH_SHARE * scale[column]
                move = search_target(steps + 1, rate) - position[k] - pending
            action[column] = move / scale[column]
        return np.clip(action, -1.0, 1.0)

    def act(self, env: gymnasium.Env) -> np.ndarray:
        raise TypeError("HomeExpert reads the observation: call expert(observation, env)")


def _edges_wrapper(env: gymnasium.Env):
    """The SwitchEdges wrapper in `env`'s stack (what the expert reads the counts with)."""
    from rhino_gym.envs.wrappers import SwitchEdges

    layer = env
    while isinstance(layer, gymnasium.Wrapper):
        if isinstance(layer, SwitchEdges):
            return layer
        layer = layer.env
    raise ValueError("HomeExpert needs RhinoGym/HomeCounts-v0 (its SwitchEdges memory): "
                     "make the env with gymnasium.make('RhinoGym/HomeCounts-v0')")
