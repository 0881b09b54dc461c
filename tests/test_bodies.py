"""rhino_gym.sim.bodies: what a task adds to the world and reads of a body, in cm, without PyBullet."""
from __future__ import annotations

import numpy as np
import pytest

from rhino_gym.sim import Rig, bodies

GREY = (0.5, 0.5, 0.5)
QUARTER_TURN_Z = (0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4))


@pytest.fixture
def rig():
    rig = Rig()
    yield rig
    rig.close()


def test_a_body_of_boxes_stands_where_it_was_put_turned_as_it_was_turned(rig):
    client = rig.world.client
    frame = bodies.add_boxes(client, [((0.0, -1.5, 0.0), (2.0, 0.5, 0.5)),
                                      ((0.0, 1.5, 0.0), (2.0, 0.5, 0.5))],
                             GREY, (30.0, 5.0, 20.0), QUARTER_TURN_Z)
    rig.advance(0.2)  # static: gravity does not move it
    position, orientation = bodies.pose(client, frame)
    np.testing.assert_allclose(position, (30.0, 5.0, 20.0), atol=1e-9)
    np.testing.assert_allclose(bodies.rotation(orientation) @ (1.0, 0.0, 0.0), (0.0, 1.0, 0.0),
                               atol=1e-9)
    assert bodies.speed(client, frame) == 0.0


def test_a_dropped_cylinder_comes_to_rest_on_the_table_and_touches_it(rig):
    client, table = rig.world.client, rig.world.table
    rod = bodies.add_cylinder(client, 1.0, 6.0, GREY, (40.0, -20.0, 8.0), (0, 0, 0, 1), mass=0.05)
    rig.advance(0.1)
    assert bodies.speed(client, rod) > 50.0  # falling: about 98 cm/s after 0.1 s
    assert all(c.other != table for c in bodies.contacts(client, rod, 0.05))
    rig.advance(1.5)
    position, _ = bodies.pose(client, rod)
    assert position[2] == pytest.approx(3.0, abs=0.05) and bodies.speed(client, rod) < 0.5
    touching = bodies.contacts(client, rod, 0.05)
    assert touching and {c.other for c in touching} == {table}
    assert all(c.link == -1 and c.distance <= 0.05 for c in touching)


def test_a_part_fixed_to_the_tool_moves_with_it_and_never_collides_with_the_arm(rig):
    world = rig.world
    client = world.client
    tip, orientation = bodies.link_pose(client, world.arm, world.tool_link)
    np.testing.assert_allclose(tip, world.tool_pose()[:3, 3], atol=1e-9)
    axis = bodies.rotation(orientation)[:, 2]
    rod = bodies.add_cylinder(client, 0.4, 11.0, GREY, tip + 2.5 * axis, orientation, mass=0.02)
    bodies.never_collide(client, world.arm, rod)
    bodies.fix_to_link(client, world.arm, world.tool_link, rod, (0.0, 0.0, 2.5), max_force=500.0)
    rig.execute("D-60")  # the elbow moves; the rod goes with the tool
    rig.advance(1.5)
    tip, orientation = bodies.link_pose(client, world.arm, world.tool_link)
    assert np.linalg.norm(tip - world.tool_pose()[:3, 3]) < 1e-9 and rig.encoder_counts()[3] < -40
    centre, _ = bodies.pose(client, rod)
    np.testing.assert_allclose(centre, tip + 2.5 * bodies.rotation(orientation)[:, 2], atol=0.05)
    assert all(c.other != world.arm for c in bodies.contacts(client, rod, 0.05))
