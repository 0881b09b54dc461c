"""The robot and workcell loaders validate their files and name the file and key on error."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from rhino_gym.datafile import DataFileError
from rhino_gym.robots import ROBOT_DIR, load_robot
from rhino_gym.workcells import WORKCELL_DIR, load_workcell


def test_shipped_robot_file_holds_the_books_numbers(robot):
    assert [row.d for row in robot.dh] == [26.04, 0, 0, 0, 16.83]
    assert [row.a for row in robot.dh] == [0, 22.86, 22.86, 0.95, 0]
    assert np.allclose(robot.q_home, [0, -math.pi / 2, math.pi / 2, 0, -math.pi / 2])
    degrees = {m.channel: math.degrees(m.rad_per_count) for m in robot.motors}
    assert degrees == pytest.approx({"F": 0.2269, "E": 0.1135, "D": 0.1135, "C": 0.1135,
                                     "B": 0.3125})
    assert robot.coupling.tolist() == [[1, 0, 0, 0, 0], [0, 1, 0, 0, 0], [0, 1, 1, 0, 0],
                                       [0, 1, 1, 1, 0], [0, 0, 0, 0, 1]]


@pytest.mark.slow  # a 41^3 grid of arm poses, every direction
def test_motor_speeds_keep_the_tool_tip_under_25_cm_per_s(robot):
    """Every motor at full speed in every combination of directions, over a grid of the motor
    angles within the limits (base and roll angles do not change the speed): never over 25 cm/s,
    and the grid's worst case agrees with the search in rhino_gym.kinematics."""
    from rhino_gym.kinematics import max_tool_speed, motor_limit_box, tool_speeds

    low, high = motor_limit_box(robot)
    axes = [np.linspace(low[i], high[i], 41) for i in (1, 2, 3)]
    phi = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    phi = np.concatenate([np.zeros((len(phi), 1)), phi, np.zeros((len(phi), 1))], axis=1)
    grid_worst = tool_speeds(phi @ robot.coupling_inverse.T, robot).max()
    searched = max_tool_speed(robot)[0]
    assert grid_worst <= searched + 1e-9
    assert grid_worst >= searched - 0.2
    assert searched <= 25.0


def edited(tmp_path: Path, source: Path, old: str, new: str) -> Path:
    text = source.read_text()
    assert old in text
    path = tmp_path / source.name
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("old,new,key", [
    ("d = 26.04", 'd = "tall"', "dh[0].d"),
    ("deg_per_count = 0.2269", "deg_per_count = -1", "motors.F.deg_per_count"),
    ("  [0, 1, 1, 1, 0],", "  [0, 1, 1, 1],", "coupling.matrix"),
    ("switch_window = [-6, 6]", "switch_window = [2, 6]", "motors.F.switch_window"),
    ("limits = [-160.0, -20.0]", "limits = [-80.0, -20.0]", "motors.E.limits"),
    ("stiffness = 0.4", "stiffness = 0", "motors.E.stiffness"),
    ("stiffness = 0.4\n", "", "motors.E.stiffness"),
    ('channel = "A"', 'channel = "F"', "gripper.channel"),
    ("thermal_limit = 5.0", "", "servo.thermal_limit"),
])
def test_robot_file_errors_name_file_and_key(tmp_path, old, new, key):
    path = edited(tmp_path, ROBOT_DIR / "rhino_xr3.toml", old, new)
    with pytest.raises(DataFileError) as caught:
        load_robot(path)
    assert caught.value.key == key and str(path) in str(caught.value)


def test_robot_file_syntax_error_and_missing_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = [")
    with pytest.raises(DataFileError, match="not valid TOML"):
        load_robot(bad)
    with pytest.raises(DataFileError, match="file not found"):
        load_robot(tmp_path / "missing.toml")


def test_workcell_file_validation(tmp_path, workcell):
    assert [b.name for b in workcell.blocks] == ["red", "green", "blue"]
    path = edited(tmp_path, WORKCELL_DIR / "default.toml", "position = [30.0, 0.0]",
                  "position = [300.0, 0.0]")
    with pytest.raises(DataFileError) as caught:
        load_workcell(path)
    assert caught.value.key == "blocks[0].position" and "off the table" in str(caught.value)
