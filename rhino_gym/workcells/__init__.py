"""Workcell data files (TOML): table, blocks, overhead camera, input lines.

`load_workcell("default")` reads the shipped file; a path loads an
instructor's own. Lengths stay in cm here; the sim converts to metres.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from rhino_gym.datafile import Reader, read_toml, resolve

WORKCELL_DIR = Path(__file__).parent


@dataclass(frozen=True)
class Table:
    size: tuple[float, float, float]
    centre: tuple[float, float]
    colour: tuple[float, float, float]
    friction: float


@dataclass(frozen=True)
class Block:
    name: str
    size: tuple[float, float, float]
    position: tuple[float, float]  # x, y of the block's centre on the table
    yaw: float  # rad
    mass: float
    colour: tuple[float, float, float]


@dataclass(frozen=True)
class Camera:
    position: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float]
    fov: float  # degrees, vertical
    width: int
    height: int
    near: float
    far: float


@dataclass(frozen=True)
class WorkcellSpec:
    name: str
    path: Path
    table: Table
    blocks: tuple[Block, ...]
    camera: Camera
    inputs: tuple[int, ...]


def _triple(r: Reader, key: str) -> tuple[float, float, float]:
    x, y, z = r.numbers(key, 3)
    return (x, y, z)


def load_workcell(name_or_path: str | Path = "default") -> WorkcellSpec:
    """Load and validate a workcell data file; errors name the file and the key."""
    path = resolve(name_or_path, WORKCELL_DIR)
    top = Reader(path, read_toml(path))
    t = top.sub("table")
    cx, cy = t.numbers("centre", 2)
    size = _triple(t, "size")
    if min(size) <= 0:
        raise t.error("size", "every edge must be positive")
    table = Table(size, (cx, cy), _triple(t, "colour"), t.number("friction", low=0.0))
    blocks = []
    names = set()
    for index, raw in enumerate(top.table.get("blocks", [])):
        b = Reader(path, raw, f"blocks[{index}]")
        name = b.string("name")
        if name in names:
            raise b.error("name", f"duplicate block name {name!r}")
        names.add(name)
        bsize = _triple(b, "size")
        if min(bsize) <= 0:
            raise b.error("size", "every edge must be positive")
        x, y = b.numbers("position", 2)
        if abs(x - cx) > size[0] / 2 or abs(y - cy) > size[1] / 2:
            raise b.error("position", f"({x}, {y}) is off the table")
        blocks.append(Block(name, bsize, (x, y), math.radians(b.number("yaw", default=0.0)),
                            b.number("mass", low=1e-4), _triple(b, "colour")))
    c = top.sub("camera")
    camera = Camera(_triple(c, "position"), _triple(c, "target"), _triple(c, "up"),
                    c.number("fov", low=1.0, high=170.0), int(c.number("width", low=8)),
                    int(c.number("height", low=8)), c.number("near", low=1e-3),
                    c.number("far", low=1e-2))
    levels = [1] * 8
    if "inputs" in top.table:
        i = top.sub("inputs")
        levels = [int(v) for v in i.numbers("levels", 8)]
        if any(v not in (0, 1) for v in levels):
            raise i.error("levels", "each input level must be 0 or 1")
    return WorkcellSpec(top.string("name"), path, table, tuple(blocks), camera, tuple(levels))


__all__ = ["Table", "Block", "Camera", "WorkcellSpec", "load_workcell"]
