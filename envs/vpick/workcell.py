"""VPick's workcell: the vision workcell's blocks a task may name, and the calibration marks
added to it (as blocks, so every renderer draws them and `block_states` sees them pushed)."""
from __future__ import annotations

import dataclasses

from rhino_gym.workcells import Block, WorkcellSpec, load_workcell

PICKABLE = ("bar", "cube", "small")  # the blocks a task may name, in the one-hot's order
DESCRIPTIONS = {"bar": "the long bar", "cube": "the largest block the gripper can hold",
                "small": "the smallest block"}
MARK_SIZE = (3.0, 3.0, 0.2)  # cm: flat black squares
MARKS = ((2.0, 38.0), (2.0, -38.0), (56.0, 38.0), (56.0, -38.0))  # centres (x, y), cm
MARK_COLOUR = (0.1, 0.1, 0.1)
MARK_MASS = 0.05  # kg


def vpick_workcell(base: str | WorkcellSpec = "vision") -> WorkcellSpec:
    """The workcell with the calibration marks added (as blocks, so every renderer draws them
    and `block_states` sees them pushed); a workcell that has them already is kept."""
    spec = base if isinstance(base, WorkcellSpec) else load_workcell(base)
    names = {b.name for b in spec.blocks}
    missing = [n for n in PICKABLE if n not in names]
    if missing:
        raise ValueError(f"VPick needs a workcell with blocks named {', '.join(PICKABLE)}; "
                         f"{spec.name} has no {', '.join(missing)}")
    marks = tuple(Block(f"mark{k + 1}", MARK_SIZE, xy, 0.0, MARK_MASS, MARK_COLOUR)
                  for k, xy in enumerate(MARKS) if f"mark{k + 1}" not in names)
    return dataclasses.replace(spec, blocks=spec.blocks + marks) if marks else spec


def is_mark(name: str) -> bool:
    return name.startswith("mark")
