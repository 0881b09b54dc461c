"""Gymnasium registration of every rhino-gym environment, in two tables, and each env's judge.

`ENVS` are the lab's ids: each project's env with its own defaults (text
actions, the controller's replies, the lab's thresholds), what the serial line
and the grader run. `SETUPS` are the learning setups: one id for each way an
agent is trained and judged (the baselines' rows), so `gymnasium.make(id)` with
no keywords is exactly that row. Their names follow panda-gym's convention
(PandaReach-v3, PandaReachDense-v3, PandaReachJoints-v3) for the Rhino: the
task, then what the agent sees and sends when it is not goal mode with tool
velocities, then "Dense" for the dense reward; docs/envs.md tables them.

The serial line and the grader need an env's judge (its layout and success
test) without a Gymnasium env around it: `judge_class(env_id)` finds it here.
"""
from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import gymnasium

ENVS = {
    "RhinoGym/ConveyorPick-v0": ("rhino_gym.envs.conveyor:ConveyorPickEnv", 2400),
    "RhinoGym/Grasp-v0": ("rhino_gym.envs.grasp:GraspEnv", 200),
    "RhinoGym/Home-v0": ("rhino_gym.envs.home:HomeEnv", 1200),
    "RhinoGym/Manual-v0": ("rhino_gym.envs.manual:ManualEnv", 2400),
    "RhinoGym/Pick-v0": ("rhino_gym.envs.pick:PickEnv", 2400),
    "RhinoGym/Reach-v0": ("rhino_gym.envs.reach:ReachEnv", 400),
    "RhinoGym/ReachAdeptOne-v0": ("rhino_gym.envs.reach_position:AdeptOneReachEnv", 400),
    "RhinoGym/ReachIntelledex660-v0": ("rhino_gym.envs.reach_position:Intelledex660ReachEnv", 400),
    "RhinoGym/Rate-v0": ("rhino_gym.envs.rate:RateEnv", 300),
    "RhinoGym/Stiff-v0": ("rhino_gym.envs.stiff:StiffEnv", 100),
    "RhinoGym/Thread-v0": ("rhino_gym.envs.thread:ThreadEnv", 1200),
    "RhinoGym/Torque-v0": ("rhino_gym.envs.torque:TorqueEnv", 600),
    "RhinoGym/VPick-v0": ("rhino_gym.envs.vpick:VPickEnv", 1200),
}


@dataclass(frozen=True)
class Setup:
    """A learning setup: a lab env, the keywords that make it the setup, its horizon."""

    lab_id: str
    max_steps: int
    kwargs: dict[str, Any] = field(default_factory=dict)
    entry_point: str | None = None  # default: the lab env's own class


# The goal points in decimetres (goal_unit 10 cm): a 1 cm threshold is 0.1 of a unit, as
# PandaReach's 5 cm is 0.05 of its metre. Over the arm's reach (89.5 cm a unit) SB3's
# SAC + HER with default settings reached 1 of 20 fresh seeds in 15k steps; in decimetres,
# 20 of 20 (docs/envs.md, "SB3's defaults").
_GOAL = {"obs_mode": "goal", "action_mode": "tool", "control_period": 0.2, "goal_unit": 10.0}
_REACH = {**_GOAL, "tool_axes": ("vx", "vy", "vz"), "distance_threshold": 1.0}
_STATE = {"obs_mode": "state", "normalize": True}

SETUPS = {
    # Goal mode, tool velocities, 0.2 s steps, sparse unless "Dense".
    "RhinoGym/ReachGoal-v0": Setup("RhinoGym/Reach-v0", 50, {**_REACH, "reward_type": "sparse"}),
    "RhinoGym/ReachGoalDense-v0": Setup("RhinoGym/Reach-v0", 50, {**_REACH, "reward_type": "dense"}),
    # 600 steps (120 s, the lab's own time): the expert needs 75-100 steps a block, and
    # 300 steps (60 s) left some seeds' third block unplaced.
    # The block the work is on shown (block_guidance: which, its offset from the tip, the turn
    # to its target's yaw): the targets' yaws are no part of the goal's points, and a clone
    # without them placed no block within the yaw tolerance (0 of 20 seeds).
    "RhinoGym/PickGoal-v0": Setup("RhinoGym/Pick-v0", 600, {**_GOAL, "reward_type": "sparse",
                                                         "block_guidance": True}),
    # The route's leg ends around the tool tip shown (route_guidance): a clone given only the
    # frames' poses did not learn the route's geometry from 500 episodes (0 of 20 seeds).
    "RhinoGym/ThreadGoal-v0": Setup("RhinoGym/Thread-v0", 150, {**_GOAL, "reward_type": "sparse",
                                                             "route_guidance": True}),
    "RhinoGym/RateGoal-v0": Setup("RhinoGym/Rate-v0", 75, {**_GOAL, "reward_type": "sparse"}),
    # The named block's offset from the tip and its misalignment with the fingers shown
    # (block_positions, grip_yaw): the expert closes across the block's narrow side, and a
    # clone without the block's yaw could not (0 of 20 seeds).
    "RhinoGym/VPickGoal-v0": Setup("RhinoGym/VPick-v0", 150, {**_GOAL, "reward_type": "sparse",
                                                           "block_positions": True,
                                                           "grip_yaw": True}),
    # The state Dict scaled to [-1, 1], with the action the setup's name says.
    # With the switch edges remembered (SwitchEdges): a policy shown one step at a time
    # cannot find a window's centre (its clone: 0 of 20 seeds).
    "RhinoGym/HomeCounts-v0": Setup("RhinoGym/Home-v0", 1200, {**_STATE, "action_mode": "counts"},
                                    "rhino_gym.envs.wrappers:home_edges"),
    # 0.4 s steps: an error counter may hold one period's travel, and F's deflection under
    # the push (up to 21 counts) is more than 0.05 s (3) or 0.2 s (12) of it: no tool action
    # could bring the tip back. 12 steps: the lab's 5 s less one 0.2 s.
    "RhinoGym/StiffTool-v0": Setup("RhinoGym/Stiff-v0", 12, {**_STATE, "action_mode": "tool",
                                                             "control_period": 0.4}),
    "RhinoGym/GraspChoice-v0": Setup("RhinoGym/Grasp-v0", 200, dict(_STATE),
                                     "rhino_gym.envs.wrappers:grasp_choice"),
    # The planar arm: joint torques, the observation scaled to [-1, 1].
    "RhinoGym/TorqueNorm-v0": Setup("RhinoGym/Torque-v0", 600, {"normalize": True}),
}


def register_envs() -> None:
    """Register each env and setup once; safe to call again."""
    for env_id, (entry_point, max_steps) in ENVS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point, max_episode_steps=max_steps)
    for env_id, setup in SETUPS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=setup.entry_point or ENVS[setup.lab_id][0],
                               max_episode_steps=setup.max_steps, kwargs=dict(setup.kwargs))


def lab_id(env_id: str) -> str:
    """The lab env behind an id: a setup's lab env, a lab id itself (`rhino_gym:` optional)."""
    name = env_id.split(":", 1)[-1]
    if name in SETUPS:
        return SETUPS[name].lab_id
    if name not in ENVS:
        raise ValueError(f"unknown env {env_id!r}: one of {', '.join([*ENVS, *SETUPS])}")
    return name


def judge_class(env_id: str):
    """The Judge class behind a registered env id (the `rhino_gym:` prefix is optional)."""
    name = lab_id(env_id)
    module, cls = ENVS[name][0].split(":")
    found = getattr(getattr(importlib.import_module(module), cls), "judge_class", None)
    if found is None:
        raise ValueError(f"{name} drives no Mark III: it has no controller judge for the serial line")
    return found


def goal_of(env_id: str, judge) -> Callable[[], Any] | None:
    """The desired goal's points (cm, flat) of the env's agent view on `judge`, as a callable
    (the live view's markers follow it), or None for an env whose view has no goal."""
    module, cls = ENVS[lab_id(env_id)][0].split(":")
    view_class = getattr(getattr(importlib.import_module(module), cls), "view_class", None)
    if view_class is None or not view_class.goal_points:
        return None
    return view_class(judge, reward_type=view_class.reward_types[0]).desired_goal


def drives_a_mark3(env_id: str) -> bool:
    """Whether an env drives a Mark III (it has a judge for the line): not Torque-v0, nor the
    position-controlled arms' Reach."""
    try:
        judge_class(env_id)
    except ValueError:
        return False
    return True
