"""`rhino-gym workcell FILE`: the book's WORKCELL, run as a real command in a subprocess."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from rhino_gym.workcells import WORKCELL_DIR, load_workcell

REPO = Path(__file__).resolve().parents[1]


def rhino_gym(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    script = Path(sys.executable).with_name("rhino-gym")
    command = [str(script)] if script.exists() else [sys.executable, "-m", "rhino_gym.cli"]
    return subprocess.run(command + list(args), cwd=cwd, capture_output=True, text=True,
                          timeout=120)


@pytest.mark.parametrize("name", ["default", "vision"])
def test_a_shipped_workcell_is_printed_and_drawn(tmp_path, name):
    cell = load_workcell(name)
    run = rhino_gym("workcell", name, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    out = run.stdout
    assert f"workcell {name!r} from {WORKCELL_DIR / f'{name}.toml'}: valid" in out
    assert "table: 120 x 90 cm" in out
    for block in cell.blocks:
        assert f"  {block.name} " in out
    cam = cell.camera
    assert f"image: {cam.width} x {cam.height} px, {cam.grey_levels} grey levels" in out
    pixel = cam.position[2] * cam.pixel_size[0] / cam.focal_length  # cm on the table
    assert f"one pixel is {pixel:.3f} x {pixel:.3f} cm" in out
    assert f"focal length {cam.focal_length:g} mm" in out and "light: towards the lamp" in out
    folder = tmp_path / "out" / "workcell" / name  # the default folder, under the working one
    for png in ("overhead.png", "view.png"):
        assert str(Path("out") / "workcell" / name / png) in out
    with Image.open(folder / "overhead.png") as image:
        assert image.mode == "L" and image.size == (cam.width, cam.height)
        overhead = np.asarray(image)
    assert (overhead > 210).mean() > 0.5 and (overhead < 120).sum() > 20  # table, dark blocks
    with Image.open(folder / "view.png") as image:
        assert image.mode == "RGB" and image.size == (480, 360)
    assert "Traceback" not in run.stderr


def test_out_names_the_folder(tmp_path):
    run = rhino_gym("workcell", str(WORKCELL_DIR / "vision.toml"), "--out", "pictures",
                    cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    with Image.open(tmp_path / "pictures" / "overhead.png") as image:
        assert image.size == (320, 240)
    assert f"{Path('pictures') / 'view.png'}" in run.stdout


@pytest.mark.parametrize("old,new,key", [
    ("focal_length = 9.0 ", 'focal_length = "nine" ', "camera.focal_length"),
    ("position = [22.0, -6.0]", "position = [22.0, -60.0]", "blocks[3].position"),
    ("[camera]\n", "[camera\n", "-"),
])
def test_a_broken_copy_is_refused_naming_file_and_key(tmp_path, old, new, key):
    text = (WORKCELL_DIR / "vision.toml").read_text()
    assert old in text
    broken = tmp_path / "broken.toml"
    broken.write_text(text.replace(old, new, 1))
    run = rhino_gym("workcell", str(broken), cwd=tmp_path)
    assert run.returncode != 0
    assert f"rhino-gym workcell: {broken}: [{key}]" in run.stderr
    assert "Traceback" not in run.stderr and "valid" not in run.stdout
    assert not (tmp_path / "out").exists()


def test_a_missing_file_is_refused(tmp_path):
    run = rhino_gym("workcell", "no_such_cell", cwd=tmp_path)
    assert run.returncode != 0 and "file not found" in run.stderr
    assert "Traceback" not in run.stderr


def test_the_command_is_listed_in_the_help(tmp_path):
    run = rhino_gym("--help", cwd=tmp_path)
    assert run.returncode == 0
    assert ",workcell," in run.stdout and "check a workcell file" in run.stdout
