"""Cartesian paths: points at arc length, nearest points, and the one-line form programs read."""
from __future__ import annotations

import numpy as np
import pytest

from rhino_gym.trajectory import CirclePath, LinePath, parse_path


def test_a_line_is_walked_at_unit_speed_and_its_nearest_points_are_right():
    line = LinePath((0.0, 0.0, 0.0), (3.0, 4.0, 0.0))
    assert line.length == pytest.approx(5.0)
    assert np.allclose(line.point([0.0, 2.5, 5.0, 9.0]), [[0, 0, 0], [1.5, 2, 0], [3, 4, 0], [3, 4, 0]])
    s, distance = line.closest([[1.5, 2.0, 2.0], [-1.0, 0.0, 0.0]])
    assert np.allclose(s, [2.5, 0.0]) and np.allclose(distance, [2.0, 1.0])
    assert np.allclose(line.tangent(1.0), [0.6, 0.8, 0.0])


@pytest.mark.parametrize("normal", [(0, 0, 1), (1, 0, 0), (0.3, -0.5, 0.8)])
def test_a_circle_is_walked_once_counter_clockwise_about_its_normal(normal):
    circle = CirclePath((10.0, -2.0, 5.0), 3.0, normal, 0.7)
    s = np.linspace(0.0, circle.length, 101)
    points = circle.point(s)
    assert np.allclose(np.linalg.norm(points - circle.centre, axis=1), 3.0)
    assert np.allclose(points[0], points[-1])
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    assert np.allclose((points - circle.centre) @ n, 0.0)
    turning = np.cross(points[1] - circle.centre, points[2] - circle.centre) @ n
    assert turning > 0  # counter-clockwise seen from the normal's tip
    found, distance = circle.closest(points[:-1])
    gap = (found - s[:-1] + circle.length / 2) % circle.length - circle.length / 2  # 0 and L: one point
    assert np.allclose(gap, 0.0, atol=1e-9) and np.allclose(distance, 0.0, atol=1e-9)
    assert ((found >= 0) & (found <= circle.length)).all()
    steps = np.diff(points, axis=0)
    assert np.allclose(circle.tangent(s[:-1] + circle.length / 200), steps / np.linalg.norm(steps, axis=1)[:, None],
                       atol=1e-3)


def test_the_one_line_form_round_trips_and_bad_lines_are_refused():
    for path in (LinePath((1.0, 2.0, 3.0), (4.0, 5.0, 6.5)), CirclePath((1.0, 2.0, 3.0), 2.5, (0, 1, 1), 1.0)):
        again = parse_path(path.describe())
        assert np.allclose(again.point(np.linspace(0, path.length, 7)),
                           path.point(np.linspace(0, path.length, 7)), atol=1e-3)
    for bad in ("", "spiral 1 2 3", "line 1 2 3", "circle 0 0 0 1 0 0 1"):
        with pytest.raises(ValueError):
            parse_path(bad)
    with pytest.raises(ValueError):
        CirclePath((0, 0, 0), -1.0, (0, 0, 1))
    with pytest.raises(ValueError):
        LinePath((0, 0, 0), (0, 0, 0)).point(0.0)
