"""The demos: `rhino-gym demo NAME` (`make demo` is HOME's), one module a demo, one signature.

Every demo is `run(out, seed, quiet) -> [paths written]` and replays a recorded run of a
reference solution (rhino_gym.demos.recording): the references stay in the source checkout,
so a demo needs nothing the wheel does not ship.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from rhino_gym.demos import home, pick, thread, torque


@dataclass(frozen=True)
class Demo:
    name: str
    description: str  # one line, for `rhino-gym demo --help`
    run: Callable[[Path, int, bool], list[Path]]
    seed: int  # the recording the docs show
    out: Path  # where it writes by default (a GIF, or torque's folder)


DEMOS: dict[str, Demo] = {demo.name: demo for demo in (
    Demo("home", home.DESCRIPTION, home.run, home.SEED, Path("out/home_demo.gif")),
    Demo("pick", pick.DESCRIPTION, pick.run, pick.SEED, Path("out/pick_demo.gif")),
    Demo("thread", thread.DESCRIPTION, thread.run, thread.SEED, Path("out/thread_demo.gif")),
    Demo("torque", torque.DESCRIPTION, torque.run, torque.SEED, Path("out/torque")),
)}

__all__ = ["Demo", "DEMOS"]
