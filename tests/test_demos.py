"""The demos: one registry, one signature, and each a replay of a recorded run of a reference
solution, which needs nothing the wheel leaves out (the references themselves)."""
from __future__ import annotations

import ast
import importlib.abc
import inspect
import math
import re
import sys
from pathlib import Path

import imageio.v2 as imageio
import pytest

from conftest import module_of
from rhino_gym.cli import main
from rhino_gym.demos import DEMOS, home, pick, thread, torque
from rhino_gym.demos.recording import dumps, load, recorded_seeds

REPO = Path(__file__).resolve().parents[1]
MODULES = {"home": home, "pick": pick, "thread": thread, "torque": torque}
REFERENCE = re.compile(r"rhino_gym\.projects\.\w+\.reference(\.|$)")


class NoAnswers(importlib.abc.MetaPathFinder):
    """Refuses the reference solutions, as an installed wheel (which has none) would."""

    def find_spec(self, name, path, target=None):
        if REFERENCE.match(name):
            raise ModuleNotFoundError(f"No module named {name!r} (not in the wheel)", name=name)
        return None


@pytest.fixture
def no_answers(monkeypatch):
    for name in [name for name in sys.modules if REFERENCE.match(name)]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setattr(sys, "meta_path", [NoAnswers(), *sys.meta_path])


@pytest.fixture(scope="module")
def recorder():
    return module_of(REPO / "scripts" / "record_demos.py", "record_demos")


def test_the_registry_names_one_module_a_demo_with_one_signature():
    assert list(DEMOS) == ["home", "pick", "thread", "torque"]
    for name, demo in DEMOS.items():
        signature = inspect.signature(MODULES[name].run)
        assert list(signature.parameters) == ["out", "seed", "quiet"], name
        assert signature == inspect.signature(demo.run)
        assert demo.seed in recorded_seeds(name)


def test_demo_help_lists_every_demo_with_its_line(capsys):
    with pytest.raises(SystemExit) as done:
        main(["demo", "--help"])
    assert done.value.code == 0
    out = capsys.readouterr().out
    for name, demo in DEMOS.items():
        assert re.search(rf"^  {name} +{re.escape(demo.description)}$", out, re.MULTILINE), name


def test_the_fixture_keeps_the_answers_out_of_reach(no_answers):
    with pytest.raises(ModuleNotFoundError):
        import rhino_gym.projects.home.reference.solution  # noqa: F401


@pytest.mark.parametrize("name", list(DEMOS))
def test_a_demo_replays_its_recording_to_the_references_outcome(name, no_answers, tmp_path,
                                                                 capsys):
    """With the references out of reach, through the CLI: the replay ends as the reference's
    run did (the demo warns if not), and writes its pictures."""
    demo, module = DEMOS[name], MODULES[name]
    recording = load(name, demo.seed)
    out = tmp_path / ("torque" if name == "torque" else f"{name}.gif")
    assert main(["demo", name, "--out", str(out), "--quiet"]) == 0
    printed = capsys.readouterr()
    assert "warning" not in printed.err
    assert module.verdict(demo.seed, recording["outcome"]) in printed.out
    written = [Path(line.split(" ", 1)[1]) for line in printed.out.splitlines()
               if line.startswith("wrote ")]
    assert written and all(path.is_file() for path in written)
    gifs = [path for path in written if path.suffix == ".gif"]
    frames = imageio.mimread(gifs[0])
    assert len(gifs) == 1 and len(frames) > 5 and (frames[0] != frames[-1]).any()


@pytest.mark.parametrize("name", ["home", "pick", "thread"])
def test_the_recorded_reference_succeeded(name):
    outcome = load(name, DEMOS[name].seed)["outcome"]
    assert outcome["success"] is True


def test_the_recorded_torque_controllers_reach_the_goal():
    for name, q in load("torque", DEMOS["torque"].seed)["outcome"].items():
        assert max(abs(g - v) for v, g in zip(q, torque.GOAL)) < math.radians(0.1), name


def first_difference(fresh: dict, shipped: dict) -> str:
    """Where a recording made now first differs from the shipped one (for the message)."""
    for key in sorted(set(fresh) | set(shipped)):
        a, b = fresh.get(key), shipped.get(key)
        if a != b and isinstance(a, dict) and isinstance(b, dict):
            return f"{key}.{first_difference(a, b)}"
        if a != b and isinstance(a, list) and isinstance(b, list):
            index = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
            return f"{key}[{index}]: {a[index:index + 1]} now, {b[index:index + 1]} shipped"
        if a != b:
            return f"{key}: {str(a)[:300]} now, {str(b)[:300]} shipped"
    return "none"


@pytest.mark.parametrize("name", list(DEMOS))
def test_recording_the_reference_today_gives_the_shipped_recording(name, recorder):
    """The shipped recording is what the reference does today, exactly: if the physics or
    the line changed, record again (python scripts/record_demos.py NAME)."""
    seed = DEMOS[name].seed
    fresh, shipped = recorder.record(name, seed), load(name, seed)
    assert fresh == shipped, first_difference(fresh, shipped)


def test_the_recording_file_is_its_own_text():
    path = REPO / "rhino_gym" / "demos" / "recordings" / "home_seed7.json"
    assert dumps(load("home", 7)) == path.read_text()


def test_a_seed_without_a_recording_is_a_clear_error(capsys):
    assert main(["demo", "home", "--seed", "3", "--out", "unused.gif"]) == 2
    err = capsys.readouterr().err
    assert "no recording of seed 3 (recorded seeds: 7)" in err
    assert "scripts/record_demos.py home --seed 3" in err


def test_the_demos_import_no_reference_solution():
    """Read from the source: no import of a reference, and no import by name at run time
    that could hide one."""
    found = []
    for path in sorted((REPO / "rhino_gym" / "demos").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            names = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""] + [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Call) and ast.unparse(node.func).split(".")[-1] in (
                    "import_module", "__import__"):
                own = node.args and ast.unparse(node.args[0]).startswith("f'{__name__}.")
                names = [] if own else [ast.unparse(node)]  # a demo of its own package only
            found += [f"{path.name}:{node.lineno} {name}" for name in names
                      if "reference" in name or "(" in name]
    assert found == []
