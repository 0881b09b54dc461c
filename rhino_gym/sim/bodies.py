"""Bodies beyond the workcell file's, and what a task asks of any body: pose, speed, contacts.

The World builds the workcell from its data files; a task that needs more in
the scene (a board of frames, a rod in the gripper) makes it here, and a task
that watches bodies (blocks carried, frames touched) reads them here. So no
task calls PyBullet itself. Every function takes the World's client; lengths
are in cm and speeds in cm/s, as everything the World hands out.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as p

CM = 0.01  # PyBullet works in metres

Vector = Sequence[float]
Colour = tuple[float, float, float]


@dataclass(frozen=True)
class Contact:
    """One contact point of a body with another: which links touch, how near (cm; negative
    is penetration)."""

    link: int  # the body's own link (-1: its base)
    other: int  # the other body
    other_link: int
    distance: float  # cm


def add_boxes(client: int, boxes: Sequence[tuple[Vector, Vector]], colour: Colour,
              position: Vector, orientation: Vector, mass: float = 0.0) -> int:
    """One body of boxes, each (centre, half extents) in cm in the body's frame, the frame at
    `position` (cm) turned by the quaternion `orientation`; mass 0 makes it static."""
    offsets = [[c * CM for c in centre] for centre, _ in boxes]
    shapes = dict(shapeTypes=[p.GEOM_BOX] * len(boxes),
                  halfExtents=[[h * CM for h in half] for _, half in boxes], physicsClientId=client)
    collision = p.createCollisionShapeArray(collisionFramePositions=offsets, **shapes)
    visual = p.createVisualShapeArray(visualFramePositions=offsets,
                                      rgbaColors=[[*colour, 1]] * len(boxes), **shapes)
    return p.createMultiBody(mass, collision, visual, [c * CM for c in position], list(orientation),
                             physicsClientId=client)


def add_cylinder(client: int, radius: float, length: float, colour: Colour, position: Vector,
                 orientation: Vector, mass: float) -> int:
    """A solid cylinder (cm) along its own z axis, centred at `position` (cm)."""
    collision = p.createCollisionShape(p.GEOM_CYLINDER, radius=radius * CM, height=length * CM,
                                       physicsClientId=client)
    visual = p.createVisualShape(p.GEOM_CYLINDER, radius=radius * CM, length=length * CM,
                                 rgbaColor=[*colour, 1], physicsClientId=client)
    return p.createMultiBody(mass, collision, visual, [c * CM for c in position], list(orientation),
                             physicsClientId=client)


def never_collide(client: int, body: int, other: int) -> None:
    """No link of `body` collides with any link of `other` (a part held in the gripper)."""
    for link in range(-1, p.getNumJoints(body, physicsClientId=client)):
        for other_link in range(-1, p.getNumJoints(other, physicsClientId=client)):
            p.setCollisionFilterPair(body, other, link, other_link, 0, physicsClientId=client)


def fix_to_link(client: int, parent: int, link: int, child: int, at: Vector,
                max_force: float) -> int:
    """Hold `child`'s base at `at` (cm, in the parent link's frame), turned as the link is, by a
    fixed constraint that may use at most `max_force` newtons. Returns the constraint."""
    constraint = p.createConstraint(parent, link, child, -1, p.JOINT_FIXED, [0, 0, 0],
                                    [c * CM for c in at], [0, 0, 0], physicsClientId=client)
    p.changeConstraint(constraint, maxForce=max_force, physicsClientId=client)
    return constraint


def pose(client: int, body: int) -> tuple[np.ndarray, np.ndarray]:
    """(the base's position in cm, its orientation as a quaternion x, y, z, w)."""
    position, orientation = p.getBasePositionAndOrientation(body, physicsClientId=client)
    return np.array(position) / CM, np.array(orientation)


def link_pose(client: int, body: int, link: int) -> tuple[np.ndarray, np.ndarray]:
    """(a link's frame position in cm, its orientation as a quaternion), forward kinematics
    computed now."""
    state = p.getLinkState(body, link, computeForwardKinematics=1, physicsClientId=client)
    return np.array(state[4]) / CM, np.array(state[5])


def speed(client: int, body: int) -> float:
    """cm/s: how fast the base moves."""
    velocity, _ = p.getBaseVelocity(body, physicsClientId=client)
    return float(np.linalg.norm(velocity)) / CM


def rotation(orientation: Vector) -> np.ndarray:
    """The 3 x 3 rotation matrix of a quaternion (x, y, z, w): its columns are the frame's axes."""
    return np.array(p.getMatrixFromQuaternion(list(orientation))).reshape(3, 3)


def contacts(client: int, body: int, within: float) -> list[Contact]:
    """Every contact point of `body` with any other body no farther apart than `within` cm."""
    limit = within * CM
    return [Contact(c[3], c[2], c[4], c[8] / CM)
            for c in p.getContactPoints(bodyA=body, physicsClientId=client) if c[8] <= limit]
