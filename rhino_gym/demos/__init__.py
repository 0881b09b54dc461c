"""The demos: `rhino-gym demo NAME` (`make demo` is HOME's), one module a demo, one signature.

Every demo is its module's `run(out, seed, quiet) -> [paths written]` and replays a
recorded run of a reference solution (rhino_gym.demos.recording): the references stay in
the source checkout, so a demo needs nothing the wheel does not ship. The registry is data
and imports no demo until one runs, so the CLI can list them without loading the sim.
"""
from __future__ import annotations

from dataclasses import dataclass
from importlib import import_module
from pathlib import Path


@dataclass(frozen=True)
class Demo:
    name: str  # its module, rhino_gym.demos.NAME
    description: str  # one line, for `rhino-gym demo --help`
    seed: int  # the recorded run the docs show
    out: Path  # where it writes by default (a GIF, or torque's folder)

    def run(self, out: Path, seed: int, quiet: bool) -> list[Path]:
        """Replay the recorded run on `seed` and write its pictures to `out`; the paths."""
        return import_module(f"{__name__}.{self.name}").run(out, seed, quiet)


DEMOS: dict[str, Demo] = {demo.name: demo for demo in (
    Demo("home", "HOME finding every limit switch from an unknown pose (a GIF)", 7,
         Path("out/home_demo.gif")),
    Demo("pick", "PICK taking three blocks from the gravity feeder to a row or a stack (a GIF)",
         0, Path("out/pick_demo.gif")),
    Demo("thread", "THREAD passing a rod through three openings along straight lines (a GIF)",
         0, Path("out/thread_demo.gif")),
    Demo("torque", "TORQUE: PID, PD-gravity and computed torque on the planar arm (plots and "
         "a GIF)", 0, Path("out/torque")),
)}

__all__ = ["Demo", "DEMOS"]
