"""A judge: what one lab project asks of the arm and whether it was done, read off a Rig.

The Rig is the robot (world, controller, servo); a judge adds the project:
the layout drawn from the seed, what it watches as the controller's events
happen, and the success and failure tests. It is all the serial line
(rhino_gym.serial.SimDevice), the grader (Outcome.judge) and each project's
checker see, so it knows nothing of Gymnasium: an agent's view of the same
project (features, spaces, goal points, reward) is rhino_gym.envs.view.AgentView,
built on a judge. RhinoEnv joins a Rig, a judge and a view into a Gymnasium
env; the line, the grader and the env then judge alike.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from rhino_gym.controller import Event
from rhino_gym.sim import Layout, Rig


class Judge:
    """The free workcell: the arm at hard home, nothing asked. Projects subclass it.

    A subclass takes its own keyword options after the Rig (Reach's
    `distance_threshold`, Pick's `arrangement`). A project with a goal sets
    `goal_threshold`: the cm within which each of its goal's points is at its
    place, the success test's tolerance (its view's goal points are those
    points).
    """

    goal_threshold = 0.0  # cm

    def __init__(self, rig: Rig) -> None:
        self.rig = rig

    def layout(self, rng: np.random.Generator) -> Layout:
        """The world at reset, drawn from the seeded generator."""
        return Layout(self.rig.robot.q_home.copy())

    def on_reset(self) -> None:
        """Forget the last episode's bookkeeping (called after the Rig is reset)."""

    def observe(self, events: list[Event]) -> None:
        """Watch the controller's events as they happen (stalls, faults) and the world."""

    def is_success(self) -> bool:
        return False

    def failure(self) -> str | None:
        """A reason the episode cannot succeed any more, or None."""
        return None

    def info(self) -> dict[str, Any]:
        """The project's entries in the env's info dict."""
        return {}
