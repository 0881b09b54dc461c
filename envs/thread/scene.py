"""The threading board's bodies in the World: the frames, the rod on the tool, and the touches
between them and the arm (made and read through rhino_gym.sim.bodies: no PyBullet here)."""
from __future__ import annotations

import math

import numpy as np

from rhino_gym.envs.thread.geometry import (BAR, FRAME_DEPTH, HOLE, ROD_GRIP, ROD_LENGTH,
                                            ROD_RADIUS, Opening)
from rhino_gym.sim import World, bodies

ROD_MASS = 0.02  # kg: light beside the arm, so it changes nothing of the servo's motion
ROD_HOLD = 500.0  # N the rod's fixed constraint may use to stay on the tool
TOUCH = 0.05  # cm: a contact point this near (or penetrating) is a touch
FRAME_COLOURS = ((0.95, 0.55, 0.10), (0.55, 0.25, 0.80), (0.10, 0.60, 0.60), (0.85, 0.20, 0.45))
ROD_COLOUR = (0.80, 0.80, 0.85)


def _quaternion(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> list[float]:
    """The quaternion (x, y, z, w) of the rotation whose columns are x, y, z."""
    m = np.column_stack([x, y, z])
    w = math.sqrt(max(0.0, 1.0 + m[0, 0] + m[1, 1] + m[2, 2])) / 2
    if w > 1e-6:
        return [(m[2, 1] - m[1, 2]) / (4 * w), (m[0, 2] - m[2, 0]) / (4 * w),
                (m[1, 0] - m[0, 1]) / (4 * w), w]
    k = int(np.argmax(np.diag(m)))  # a half turn: go through the largest diagonal entry
    i, j = (k + 1) % 3, (k + 2) % 3
    s = math.sqrt(max(0.0, 1.0 + m[k, k] - m[i, i] - m[j, j])) * 2
    out = [0.0, 0.0, 0.0, (m[j, i] - m[i, j]) / s]
    out[k], out[i], out[j] = s / 4, (m[i, k] + m[k, i]) / s, (m[j, k] + m[k, j]) / s
    return out


def build_frame(world: World, opening: Opening, colour: tuple[float, float, float]) -> int:
    """One static body of four boxes framing the hole, its z along the opening's axis."""
    mid, long, depth = HOLE / 2 + BAR / 2, HOLE / 2 + BAR, FRAME_DEPTH / 2
    boxes = [((0, -mid, 0), (long, BAR / 2, depth)), ((0, mid, 0), (long, BAR / 2, depth)),
             ((-mid, 0, 0), (BAR / 2, HOLE / 2, depth)), ((mid, 0, 0), (BAR / 2, HOLE / 2, depth))]
    u, v = opening.plane_axes()
    return bodies.add_boxes(world.client, boxes, colour, opening.c, _quaternion(u, v, opening.a))


def attach_rod(world: World, rod_length: float = ROD_LENGTH) -> int:
    """The rod, fixed to the tool tip by a fixed constraint and never colliding with the arm."""
    pose = world.tool_pose()
    offset = (rod_length - ROD_GRIP) / 2  # the rod's centre along the approach from the tip
    _, orientation = bodies.link_pose(world.client, world.arm, world.tool_link)
    rod = bodies.add_cylinder(world.client, ROD_RADIUS, rod_length + ROD_GRIP, ROD_COLOUR,
                              pose[:3, 3] + offset * pose[:3, 2], orientation, ROD_MASS)
    bodies.never_collide(world.client, world.arm, rod)
    bodies.fix_to_link(world.client, world.arm, world.tool_link, rod, (0.0, 0.0, offset), ROD_HOLD)
    return rod


def rod_tip(world: World, rod: int, rod_length: float = ROD_LENGTH) -> tuple[np.ndarray, np.ndarray]:
    """(the rod's tip in cm, its unit axis) from the rod body's pose in the physics."""
    centre, orientation = bodies.pose(world.client, rod)
    axis = bodies.rotation(orientation)[:, 2]
    return centre + (rod_length + ROD_GRIP) / 2 * axis, axis


def frame_contacts(world: World, frames: list[int], rod: int,
                   parts: dict[int, str]) -> set[tuple[int, str]]:
    """(opening, part) of every touch now between the frames and the rod or arm: the rod, or
    the arm link's name from `parts` (link index -> name; the base when not in it)."""
    found = set()
    for k, body in enumerate(frames):
        for contact in bodies.contacts(world.client, body, TOUCH):
            if contact.other == rod:
                found.add((k, "rod"))
            elif contact.other == world.arm:
                found.add((k, parts.get(contact.other_link, "base_link")))
    return found
