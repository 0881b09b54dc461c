"""MANUAL (chapter 2): the free workcell a teach program jogs the arm around in.

## Description
The env has no goal of its own: a teach program is judged by the MANUAL
checker, which feeds it a key script and watches where the arm rests
(projects/manual). `is_success` is therefore always False here.

## Action Space
As every RhinoEnv: `Text(512)` of CR-separated controller commands, or with
`action_mode="counts"` a `Box(-1, 1, (6,))` for channels F, E, D, C, B, A.

## Observation Space
`obs_mode="controller"`: the reply bytes of the step's commands. `obs_mode="state"`:
the RhinoEnv Dict with an empty `task` entry.

## Rewards
0 every step.

## Starting State
The arm at hard home, the workcell's blocks where the workcell file puts them.

## Episode End
Never terminated; truncated after 2400 steps (120 s).

## Arguments
Only RhinoEnv's: `obs_mode`, `action_mode`, `render_mode`, `control_period`,
`robot`, `workcell`.

## Version History
* v0: initial release.
"""
from __future__ import annotations

from rhino_gym.envs.base import RhinoEnv
from rhino_gym.envs.judge import Judge
from rhino_gym.envs.view import AgentView


class ManualEnv(RhinoEnv):
    """The arm at hard home in the default workcell, for jogging and teaching."""

    judge_class = Judge
    view_class = AgentView
