"""Pick-v0's env: RhinoEnv with Pick's judge and view, on the pick workcell by default."""
from __future__ import annotations

from typing import Any

from rhino_gym.envs.base import RhinoEnv
from rhino_gym.envs.pick.judge import PickJudge
from rhino_gym.envs.pick.scene import WORKCELL
from rhino_gym.envs.pick.view import PickView


class PickEnv(RhinoEnv):
    """Pick-v0 (its documentation is rhino_gym.envs.pick's docstring)."""

    judge_class = PickJudge
    view_class = PickView

    def __init__(self, *args: Any, workcell: Any = WORKCELL, **kwargs: Any) -> None:
        super().__init__(*args, workcell=workcell, **kwargs)
