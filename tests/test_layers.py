"""The house reads top-down: no module imports a layer above its own (read from the source)."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SOURCES = {"rhino_gym": REPO / "rhino_gym", "rhino_gym.envs": REPO / "envs",
           "rhino_gym.projects": REPO / "projects", "rhino_gym.urdf": REPO / "urdf"}

# Lowest first. A module belongs to the longest prefix that names it.
LAYERS = {
    "rhino_gym.datafile": 0, "rhino_gym.robots": 0, "rhino_gym.workcells": 0,
    "rhino_gym.controller": 1, "rhino_gym.kinematics": 1,
    "rhino_gym.trajectory": 1, "rhino_gym.dynamics": 1,
    "rhino_gym.vision": 1,
    "rhino_gym.render": 1, "rhino_gym.client": 1,
    "rhino_gym.sim": 2,
    "rhino_gym.envs": 3, "rhino_gym.registration": 3, "rhino_gym.projects": 3,
    "rhino_gym.grading.report": 3, "rhino_gym.grading.project": 3,
    "rhino_gym.serial": 4, "rhino_gym.grading": 4, "rhino_gym.cli": 4, "rhino_gym.teach": 4,
    "rhino_gym.demo_torque": 4,
    "rhino_gym.agents": 4,
    "rhino_gym": 4,
}
NAMES = {0: "data files", 1: "pure libraries", 2: "sim", 3: "tasks and projects",
         4: "ways in (serial, grading, CLI)"}


def layer_of(module: str) -> int | None:
    matches = [prefix for prefix in LAYERS if module == prefix or module.startswith(prefix + ".")]
    return LAYERS[max(matches, key=len)] if matches else None


def modules() -> list[tuple[str, Path]]:
    out = []
    for package, folder in SOURCES.items():
        for path in sorted(folder.rglob("*.py")):
            parts = list(path.relative_to(folder).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            name = ".".join([package, *parts])
            if package == "rhino_gym" and name.split(".")[1:2] in (["envs"], ["projects"]):
                continue
            out.append((name, path))
    return out


def imports_of(path: Path, module: str) -> list[tuple[int, str]]:
    """Every rhino_gym module this file imports at run time (TYPE_CHECKING blocks excluded)."""
    tree = ast.parse(path.read_text(), str(path))
    skipped = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skipped.update(id(child) for child in ast.walk(node))
    found = []
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.lineno, node.module))
    return [(line, name) for line, name in found if name.split(".")[0] == "rhino_gym"]


def test_every_module_has_a_layer():
    assert [name for name, _ in modules() if layer_of(name) is None] == []


@pytest.mark.parametrize("module,path", modules(), ids=[name for name, _ in modules()])
def test_no_module_imports_a_higher_layer(module, path):
    own = layer_of(module)
    upward = [f"{path.name}:{line} imports {name} ({NAMES[layer_of(name)]})"
              for line, name in imports_of(path, module)
              if name != "rhino_gym" and layer_of(name) is not None and layer_of(name) > own]
    assert upward == [], f"{module} is in the {NAMES[own]} layer"


def test_the_checker_catches_an_upward_import(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("from rhino_gym.serial import SimDevice\n")
    found = imports_of(bad, "rhino_gym.sim.bad")
    assert found and layer_of(found[0][1]) > layer_of("rhino_gym.sim.bad")
