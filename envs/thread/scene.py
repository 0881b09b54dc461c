"""The threading board's bodies in PyBullet: the frames, the rod on the tool, and the touches
between them and the arm.
"""
from __future__ import annotations

import math

import numpy as np
import pybullet as p

from rhino_gym.envs.thread.geometry import (BAR, FRAME_DEPTH, HOLE, ROD_GRIP, ROD_LENGTH,
                                            ROD_RADIUS, Opening)

CM = 0.01  # PyBullet works in metres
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


def build_frame(client: int, opening: Opening, colour: tuple[float, float, float]) -> int:
    """One static body of four boxes framing the hole, its z along the opening's axis."""
    half_long = (HOLE / 2 + BAR) * CM
    half_short = HOLE / 2 * CM
    mid = (HOLE / 2 + BAR / 2) * CM
    depth = FRAME_DEPTH / 2 * CM
    extents = [[half_long, BAR / 2 * CM, depth]] * 2 + [[BAR / 2 * CM, half_short, depth]] * 2
    offsets = [[0, -mid, 0], [0, mid, 0], [-mid, 0, 0], [mid, 0, 0]]
    shapes = dict(shapeTypes=[p.GEOM_BOX] * 4, halfExtents=extents, physicsClientId=client)
    collision = p.createCollisionShapeArray(collisionFramePositions=offsets, **shapes)
    visual = p.createVisualShapeArray(visualFramePositions=offsets, rgbaColors=[[*colour, 1]] * 4,
                                      **shapes)
    u, v = opening.plane_axes()
    return p.createMultiBody(0, collision, visual, list(opening.c * CM),
                             _quaternion(u, v, opening.a), physicsClientId=client)


def attach_rod(world, rod_length: float = ROD_LENGTH) -> int:
    """The rod, fixed to the tool tip by a fixed constraint and never colliding with the arm."""
    cid = world.client
    total = rod_length + ROD_GRIP
    collision = p.createCollisionShape(p.GEOM_CYLINDER, radius=ROD_RADIUS * CM, height=total * CM,
                                       physicsClientId=cid)
    visual = p.createVisualShape(p.GEOM_CYLINDER, radius=ROD_RADIUS * CM, length=total * CM,
                                 rgbaColor=[*ROD_COLOUR, 1], physicsClientId=cid)
    pose = world.tool_pose()
    offset = (rod_length - ROD_GRIP) / 2  # the rod's centre along the approach from the tip
    orientation = p.getLinkState(world.arm, world.tool_link, computeForwardKinematics=1,
                                 physicsClientId=cid)[5]
    rod = p.createMultiBody(ROD_MASS, collision, visual, list((pose[:3, 3] + offset * pose[:3, 2]) * CM),
                            orientation, physicsClientId=cid)
    for link in range(-1, p.getNumJoints(world.arm, physicsClientId=cid)):
        p.setCollisionFilterPair(world.arm, rod, link, -1, 0, physicsClientId=cid)
    constraint = p.createConstraint(world.arm, world.tool_link, rod, -1, p.JOINT_FIXED, [0, 0, 0],
                                    [0, 0, offset * CM], [0, 0, 0], physicsClientId=cid)
    p.changeConstraint(constraint, maxForce=ROD_HOLD, physicsClientId=cid)
    return rod


def rod_tip(client: int, rod: int, rod_length: float = ROD_LENGTH) -> tuple[np.ndarray, np.ndarray]:
    """(the rod's tip in cm, its unit axis) from the rod body's pose in the physics."""
    position, orientation = p.getBasePositionAndOrientation(rod, physicsClientId=client)
    axis = np.array(p.getMatrixFromQuaternion(orientation)[2::3])
    centre = np.array(position) / CM
    return centre + (rod_length + ROD_GRIP) / 2 * axis, axis


def frame_contacts(world, frames: list[int], rod: int, parts: dict[int, str]) -> set[tuple[int, str]]:
    """(opening, part) of every touch now between the frames and the rod or arm: the rod, or
    the arm link's name from `parts` (link index -> name; the base when not in it)."""
    found = set()
    for k, body in enumerate(frames):
        for point in p.getContactPoints(bodyA=body, physicsClientId=world.client):
            if point[8] > TOUCH * CM:
                continue
            if point[2] == rod:
                found.add((k, "rod"))
            elif point[2] == world.arm:
                found.add((k, parts.get(point[4], "base_link")))
    return found
