"""The threading board's bodies in the World: the frames, the rod on the tool, and the touches
between them and the arm (made and asked through rhino_gym.sim.shapes)."""
from __future__ import annotations

import numpy as np

from rhino_gym.envs.thread.geometry import (BAR, FRAME_DEPTH, HOLE, ROD_GRIP, ROD_LENGTH,
                                            ROD_RADIUS, Opening)
from rhino_gym.sim import World
from rhino_gym.sim.shapes import add_static_boxes, body_pose, contacts_of, fix_cylinder_to_tool

ROD_MASS = 0.02  # kg: light beside the arm, so it changes nothing of the servo's motion
ROD_HOLD = 500.0  # N the rod's fixed constraint may use to stay on the tool
TOUCH = 0.05  # cm: a contact point this near (or penetrating) is a touch
FRAME_COLOURS = ((0.95, 0.55, 0.10), (0.55, 0.25, 0.80), (0.10, 0.60, 0.60), (0.85, 0.20, 0.45))
ROD_COLOUR = (0.80, 0.80, 0.85)


def build_frame(world: World, opening: Opening, colour: tuple[float, float, float]) -> int:
    """One static body of four boxes framing the hole, its z along the opening's axis."""
    mid, depth = HOLE / 2 + BAR / 2, FRAME_DEPTH / 2
    extents = [[HOLE / 2 + BAR, BAR / 2, depth]] * 2 + [[BAR / 2, HOLE / 2, depth]] * 2
    offsets = [[0, -mid, 0], [0, mid, 0], [-mid, 0, 0], [mid, 0, 0]]
    u, v = opening.plane_axes()
    return add_static_boxes(world, extents, offsets, colour, opening.c,
                            np.column_stack([u, v, opening.a]))


def attach_rod(world: World, rod_length: float = ROD_LENGTH) -> int:
    """The rod, fixed to the tool tip by a fixed constraint and never colliding with the arm."""
    return fix_cylinder_to_tool(world, ROD_RADIUS, rod_length + ROD_GRIP, (rod_length - ROD_GRIP) / 2,
                                ROD_MASS, ROD_COLOUR, ROD_HOLD)


def rod_tip(world: World, rod: int, rod_length: float = ROD_LENGTH) -> tuple[np.ndarray, np.ndarray]:
    """(the rod's tip in cm, its unit axis) from the rod body's pose in the physics."""
    pose = body_pose(world, rod)
    axis = pose[:3, 2].copy()
    return pose[:3, 3] + (rod_length + ROD_GRIP) / 2 * axis, axis


def frame_contacts(world: World, frames: list[int], rod: int,
                   parts: dict[int, str]) -> set[tuple[int, str]]:
    """(opening, part) of every touch now between the frames and the rod or arm: the rod, or
    the arm link's name from `parts` (link index -> name; the base when not in it)."""
    found = set()
    for k, body in enumerate(frames):
        for other, link in contacts_of(world, body, TOUCH):
            if other == rod:
                found.add((k, "rod"))
            elif other == world.arm:
                found.add((k, parts.get(link, "base_link")))
    return found
