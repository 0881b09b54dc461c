"""MANUAL (chapter 2): the free workcell a teach program jogs the arm around in.

The arm starts at hard home with the workcell's blocks where the workcell
file puts them. The env has no goal of its own: a teach program is judged by
the MANUAL checker, which feeds it a key script and watches where the arm
rests (projects/manual). `is_success` is therefore always False here.

Version History:
* v0: initial release.
"""
from __future__ import annotations

from rhino_gym.envs.base import RhinoEnv


class ManualEnv(RhinoEnv):
    """The arm at hard home in the default workcell, for jogging and teaching."""
