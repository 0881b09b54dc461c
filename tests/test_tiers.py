"""The test tiers: `make test` runs the fast tier (nothing marked slow), `make test-all` all.

The tiers are pytest markers (registered in setup.cfg, `--strict-markers`); this
checks that the Makefile's targets select them as the README says, and that a
real collection with the fast target's expression holds no slow test.
"""
from __future__ import annotations

import ast
import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
FAST = "not slow"

# Collects the suite as pytest would run it and prints one JSON line per item: its id, whether
# the -m expression kept it, and whether it carries the slow marker (a decorator, a parametrize
# mark or pytestmark).
COLLECT = """
import json, sys
import pytest

class Report:
    def pytest_deselected(self, items):
        for item in items:
            print("ITEM " + json.dumps([item.nodeid, False, item.get_closest_marker("slow") is not None]))

    def pytest_collection_finish(self, session):
        for item in session.items:
            print("ITEM " + json.dumps([item.nodeid, True, item.get_closest_marker("slow") is not None]))

sys.exit(pytest.main(sys.argv[1:], plugins=[Report()]))
"""


def recipe(target: str) -> list[str]:
    """The command lines of one Makefile target."""
    lines = (REPO / "Makefile").read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if re.match(rf"{re.escape(target)}:", line))
    body = []
    for line in lines[start + 1:]:
        if not line.startswith("\t"):
            break
        body.append(line.strip())
    return body


def pytest_calls(target: str) -> list[tuple[str, list[str]]]:
    """(interpreter, pytest's arguments) of each pytest run in a target, variables expanded."""
    variables = dict(re.findall(r"^(\w+) \S*= (.*)$", (REPO / "Makefile").read_text(), re.M))
    calls = []
    for line in recipe(target):
        for _ in range(5):  # variables naming variables
            line = re.sub(r"\$\((\w+)\)", lambda m: variables.get(m.group(1), m.group(0)), line)
        words = shlex.split(line)
        if words[1:3] == ["-m", "pytest"]:
            calls.append((words[0], words[3:]))
    return calls


def marker_expression(arguments: list[str]) -> str | None:
    return arguments[arguments.index("-m") + 1] if "-m" in arguments else None


def collect(*arguments: str) -> list[tuple[str, bool, bool]]:
    """(node id, selected, marked slow) of every test a pytest run with `arguments` collects."""
    done = subprocess.run([sys.executable, "-c", COLLECT, "--collect-only", "-q",
                           "-p", "no:cacheprovider", "-p", "no:xdist", *arguments],
                          cwd=REPO, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    return [tuple(json.loads(line[5:])) for line in done.stdout.splitlines() if line.startswith("ITEM ")]


def test_the_fast_target_runs_only_the_fast_tier_in_the_venv():
    calls = pytest_calls("test")
    assert [python for python, _ in calls] == [".venv/bin/python"]
    assert all(marker_expression(c) == FAST and "--durations=15" in c for _, c in calls), calls


def test_the_full_target_runs_everything_and_the_fast_tier_in_the_ray_venv():
    calls = pytest_calls("test-all")
    assert [python for python, _ in calls] == [".venv/bin/python"] + [".venv-ray/bin/python"] * 2
    assert [marker_expression(c) for _, c in calls] == [None, FAST, None]
    assert not [a for a in calls[0][1] if a.startswith("tests")]  # the whole suite
    assert calls[2][1][-1] == "tests/test_ray.py"
    assert all("--durations=15" in c for _, c in calls)


def test_the_ray_test_is_left_to_its_own_run():
    """Collections here skip tests/test_ray.py (no ray in .venv), so its mark is read from the
    source: without it the Ray venv's fast-tier call would train RLlib too."""
    path = REPO / "tests" / "test_ray.py"
    marks = [ast.unparse(node.value) for node in ast.parse(path.read_text()).body
             if isinstance(node, ast.Assign) and ast.unparse(node.targets[0]) == "pytestmark"]
    assert marks == ["pytest.mark.slow"]


def test_ci_runs_the_full_tier_and_the_readme_names_both():
    assert re.search(r"^make test-all$", (REPO / ".ci" / "run").read_text(), re.M)
    readme = (REPO / "README.md").read_text()
    commands = re.search(r"## Two commands\n\n```sh\n(.*?)```", readme, re.S).group(1)
    assert re.findall(r"^make ([\w-]+)", commands, re.M) == ["demo", "test", "test-all"]


def test_a_collection_of_the_fast_tier_holds_no_slow_test():
    items = collect("-m", marker_expression(pytest_calls("test")[0][1]))
    kept = [node for node, selected, _ in items if selected]
    slow = {node for node, _, marked in items if marked}
    assert kept and slow, "no slow test collected: the check would prove nothing"
    assert not slow & set(kept)
    assert {node for node, selected, _ in items if not selected} == slow  # only the slow ones left out
    assert len(set(node for node, *_ in items)) == len(items)  # each test seen once


def test_the_slow_marker_is_registered_and_strict():
    import configparser

    config = configparser.ConfigParser()
    config.read(REPO / "setup.cfg")
    pytest_config = config["tool:pytest"]
    assert "--strict-markers" in pytest_config["addopts"]
    assert re.search(r"^slow:", pytest_config["markers"].strip(), re.M)


def test_an_unregistered_marker_is_refused(tmp_path):
    probe = tmp_path / "test_probe.py"
    probe.write_text("import pytest\n\n\n@pytest.mark.slow\ndef test_known():\n    pass\n\n\n"
                     "@pytest.mark.not_a_marker\ndef test_unknown():\n    pass\n")
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                           "-p", "no:xdist", "-c", str(REPO / "setup.cfg"), "--rootdir", str(tmp_path),
                           str(probe)], capture_output=True, text=True, timeout=120)
    said = done.stdout + done.stderr
    assert done.returncode != 0 and "'not_a_marker' not found in `markers`" in said, said
    assert "'slow' not found" not in said
