"""A non-editable install works from another folder: URDF and data files are package data."""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.slow  # builds and installs a wheel
def test_non_editable_install_makes_home_from_another_folder(tmp_path):
    # build from a copy: setuptools keeps build/ in the source tree, and stale files there
    # (a module since moved away) would land in the wheel
    source = tmp_path / "source"
    shutil.copytree(REPO, source, ignore=shutil.ignore_patterns(
        ".git", ".venv", ".venv-ray", "build", "out", "*.egg-info", "__pycache__", ".hypothesis"))
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--no-build-isolation", "--target", str(target), str(source)],
                   check=True, cwd=tmp_path, capture_output=True)
    assert not (target / "envs").exists()  # everything lives under rhino_gym
    assert (target / "rhino_gym" / "urdf" / "rhino_xr3.urdf").is_file()
    shipped = [p.relative_to(target).as_posix() for p in (target / "rhino_gym").rglob("*")]
    assert "rhino_gym/projects/grasp/checker.py" in shipped
    # the reference solutions stay in the repo: a student cannot import the answers
    assert not [p for p in shipped if "reference" in p or p.endswith("solution.py")
                or p.endswith(".c")]
    # what the demos replay instead: the references' recorded runs, every one
    recordings = sorted(p.name for p in (REPO / "rhino_gym" / "demos" / "recordings").glob("*"))
    assert recordings and all(f"rhino_gym/demos/recordings/{name}" in shipped
                              for name in recordings)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()

    def run_installed(script: str) -> subprocess.CompletedProcess:
        """The script in a fresh interpreter in another folder, the installed copy first on
        sys.path; it fails unless rhino_gym comes from there."""
        check = ("import rhino_gym\n"
                 "assert rhino_gym.__file__.startswith(sys.argv[1]), rhino_gym.__file__\n")
        return subprocess.run([sys.executable, "-I", "-c",
                               f"import sys; sys.path.insert(0, {str(target)!r}); " +
                               "exec(compile(sys.argv[2], 'check', 'exec'))", str(target),
                               "import sys\n" + script + check],
                              cwd=elsewhere, capture_output=True, text=True)

    out = run_installed(
        "import gymnasium\n"
        "env = gymnasium.make('rhino_gym:RhinoGym/Home-v0')  # imports the package itself\n"
        "obs, info = env.reset(seed=0)\n"
        "obs, *_ = env.step('IA')\n"
        "assert len(obs) == 1\n"
        "print('ok')\n"
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().endswith("ok")
    # a demo runs from the installed copy alone (no reference solution there to fall back on)
    out = run_installed("from rhino_gym.cli import main\n"
                        "assert main(['demo', 'home', '--out', 'home.gif', '--quiet']) == 0\n")
    assert out.returncode == 0, out.stderr
    assert "HOME seed 7: homed" in out.stdout and "warning" not in out.stderr
    assert (elsewhere / "home.gif").stat().st_size > 10_000

def test_every_package_folder_is_in_the_wheel():
    """A package left out of setup.cfg's list works in an editable install and vanishes from
    the wheel: every folder with an __init__.py must be named there."""
    import configparser

    config = configparser.ConfigParser()
    config.read(REPO / "setup.cfg")
    listed = set(config["options"]["packages"].split())
    roots = {"rhino_gym": REPO / "rhino_gym", "rhino_gym.envs": REPO / "envs",
             "rhino_gym.projects": REPO / "projects", "rhino_gym.urdf": REPO / "urdf"}
    found = set()
    for package, folder in roots.items():
        for init in folder.rglob("__init__.py"):
            parts = init.parent.relative_to(folder).parts
            found.add(".".join([package, *parts]))
    assert sorted(found - listed) == []


def test_every_project_handout_is_in_the_wheel():
    """The grader and `rhino-gym autograder` ship each project's README.md (the handout)."""
    import configparser

    config = configparser.ConfigParser()
    config.read(REPO / "setup.cfg")
    data = config["options.package_data"]
    missing = [folder.name for folder in sorted((REPO / "projects").iterdir())
               if (folder / "README.md").is_file()
               and "*.md" not in data.get(f"rhino_gym.projects.{folder.name}", "")]
    assert missing == []
