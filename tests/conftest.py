"""Shared fixtures: the robot file, a bare sim (world + controller + servo), envs."""
from __future__ import annotations

import gymnasium
import pytest

import rhino_gym  # noqa: F401  (registers the envs)
from rhino_gym.controller import MarkIII, ServoTiming
from rhino_gym.robots import load_robot
from rhino_gym.sim import ServoLoop, World
from rhino_gym.workcells import load_workcell


@pytest.fixture(scope="session")
def robot():
    return load_robot()


@pytest.fixture(scope="session")
def workcell():
    return load_workcell()


class Rig:
    """World, controller and servo loop without an env: for physics tests."""

    def __init__(self, robot, workcell) -> None:
        self.robot = robot
        self.world = World(robot, workcell)
        s = robot.servo
        self.controller = MarkIII("ABCDEF", ServoTiming(s.stall_min_error, s.stall_detect,
                                                        s.thermal_limit))
        self.world.set_arm(robot.q_home)
        self.servo = ServoLoop(self.world, self.controller)

    def run(self, seconds: float) -> None:
        self.servo.run(max(1, round(seconds / self.world.time_step)))

    def send(self, command: str) -> bytes:
        result = self.controller.execute(command)
        assert result.error is None, result.error
        return result.reply


@pytest.fixture
def rig(robot, workcell):
    r = Rig(robot, workcell)
    yield r
    r.world.close()


@pytest.fixture
def make_env():
    made = []

    def factory(env_id: str, **kwargs):
        env = gymnasium.make(env_id, **kwargs)
        made.append(env)
        return env

    yield factory
    for env in made:
        env.close()
