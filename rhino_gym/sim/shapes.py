"""Extra bodies a task adds to a World, and what it asks of them, in the World's units.

A task that needs more than the workcell file's table, blocks and feeders
(THREAD's frames and rod) makes them here, so the tasks never call PyBullet
themselves. As with World, lengths are cm (PyBullet works in metres),
orientations rotation matrices or PyBullet's (x, y, z, w) quaternions.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pybullet as p

from rhino_gym.sim.world import CM, World

Vector = Sequence[float]


def quaternion_of(rotation: np.ndarray) -> list[float]:
    """The quaternion (x, y, z, w) of a rotation matrix (its columns the body's x, y, z)."""
    m = np.asarray(rotation, dtype=float)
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


def add_static_boxes(world: World, half_extents: Sequence[Vector], offsets: Sequence[Vector],
                     colour: Vector, position: Vector, rotation: np.ndarray) -> int:
    """One static (mass 0) body of boxes, each its half extents (cm) at its offset (cm, in the
    body's frame, unrotated), the body at `position` (cm) turned by `rotation`; its id."""
    cid = world.client
    shapes = dict(shapeTypes=[p.GEOM_BOX] * len(half_extents),
                  halfExtents=[[h * CM for h in half] for half in half_extents],
                  physicsClientId=cid)
    frames = [[c * CM for c in offset] for offset in offsets]
    collision = p.createCollisionShapeArray(collisionFramePositions=frames, **shapes)
    visual = p.createVisualShapeArray(visualFramePositions=frames,
                                      rgbaColors=[[*colour, 1]] * len(half_extents), **shapes)
    return p.createMultiBody(0, collision, visual, [c * CM for c in position],
                             quaternion_of(rotation), physicsClientId=cid)


def fix_cylinder_to_tool(world: World, radius: float, length: float, centre: float, mass: float,
                         colour: Vector, max_force: float) -> int:
    """A cylinder (cm) along the tool's approach, its centre `centre` cm past the tool tip, held
    there by a fixed constraint of at most `max_force` N and never colliding with the arm."""
    cid = world.client
    collision = p.createCollisionShape(p.GEOM_CYLINDER, radius=radius * CM, height=length * CM,
                                       physicsClientId=cid)
    visual = p.createVisualShape(p.GEOM_CYLINDER, radius=radius * CM, length=length * CM,
                                 rgbaColor=[*colour, 1], physicsClientId=cid)
    pose = world.tool_pose()
    orientation = p.getLinkState(world.arm, world.tool_link, computeForwardKinematics=1,
                                 physicsClientId=cid)[5]
    body = p.createMultiBody(mass, collision, visual, list((pose[:3, 3] + centre * pose[:3, 2]) * CM),
                             orientation, physicsClientId=cid)
    for link in range(-1, p.getNumJoints(world.arm, physicsClientId=cid)):
        p.setCollisionFilterPair(world.arm, body, link, -1, 0, physicsClientId=cid)
    constraint = p.createConstraint(world.arm, world.tool_link, body, -1, p.JOINT_FIXED, [0, 0, 0],
                                    [0, 0, centre * CM], [0, 0, 0], physicsClientId=cid)
    p.changeConstraint(constraint, maxForce=max_force, physicsClientId=cid)
    return body


def body_pose(world: World, body: int) -> np.ndarray:
    """A body's base pose as a 4x4 in cm, as PyBullet sees it."""
    position, orientation = p.getBasePositionAndOrientation(body, physicsClientId=world.client)
    pose = np.eye(4)
    pose[:3, :3] = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    pose[:3, 3] = np.array(position) / CM
    return pose


def contacts_of(world: World, body: int, within: float) -> list[tuple[int, int]]:
    """(other body, its link) of each of the body's contact points this step that are `within`
    cm or less apart (a negative distance is a penetration)."""
    return [(point[2], point[4])
            for point in p.getContactPoints(bodyA=body, physicsClientId=world.client)
            if point[8] <= within * CM]
