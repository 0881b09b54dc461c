"""RATE and STIFF: the references on 50 seeds, wrong submissions scored down with the fault
named, and the job a RATE program reads matching the env's hidden path."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rhino_gym.grading.inprocess import grade_in_process
from rhino_gym.grading.report import load_submission
from rhino_gym.projects.rate import checker as rate_checker
from rhino_gym.projects.stiff import checker as stiff_checker
from conftest import module_of, seed_sweep

REPO = Path(__file__).resolve().parents[1]
SUBMISSIONS = Path(__file__).parent / "submissions"


def with_tail(tmp_path: Path, project: str, tail: str) -> Path:
    reference = (REPO / "projects" / project / "reference" / "solution.py").read_text()
    body, main, entry = reference.partition('\nif __name__ == "__main__":')
    path = tmp_path / tail.replace(".tail", "")
    path.write_text(body + (SUBMISSIONS / tail).read_text() + main + entry)
    return path


def grade_rate_in_process(program, seed: int):
    """RATE on the grader's own device, in this process (line time counts, as graded)."""
    return grade_in_process("rate", program, seed)


@pytest.mark.parametrize("seeds", seed_sweep())
def test_rate_reference_scores_full_marks_on_50_seeds(seeds):
    program = module_of(REPO / "projects/rate/reference/solution.py", "rate_reference")
    scores = {seed: grade_rate_in_process(program, seed).score for seed in seeds}
    assert all(score == 10 for score in scores.values()), scores


def test_rate_without_damping_or_speed_scaling_loses_the_singularity_marks(tmp_path):
    program = module_of(with_tail(tmp_path, "rate", "rate_ignores_singularity.tail.py"), "rate_wrong")
    report = grade_rate_in_process(program, 3)
    tests = {t.name: t for t in report.tests}
    assert report.score <= 7
    assert tests[rate_checker.TRACK].score == tests[rate_checker.TRACK].max_score  # fine elsewhere
    assert tests[rate_checker.WITHIN].score == 0
    assert "past the motors' speed" in tests[rate_checker.WITHIN].output
    assert tests[rate_checker.ON_LINE].score == 0 and tests[rate_checker.THROUGH].score == 0


def test_a_rate_program_that_does_nothing_scores_nothing():
    class Idle:
        @staticmethod
        def rate(line, job):
            line.wait(2.0)

    report = grade_rate_in_process(Idle, 0)
    assert report.score == 0
    assert "covered 0.0" in report.tests[0].output


def test_the_rate_job_is_the_envs_hidden_path(make_env):
    env = make_env("RhinoGym/Rate-v0")
    for seed in (0, 5, 9):
        _, info = env.reset(seed=seed)
        job, context = rate_checker.job(seed)
        assert context["paths"][0] == info["path"]
        assert f"path {info['path']}" in job.splitlines()
        start = np.radians([float(v) for v in job.splitlines()[1].split()[1:]])
        assert np.allclose(start, env.unwrapped.rig.world.arm_q(), atol=1e-4)


def test_the_singular_chord_passes_near_the_base_axis():
    for seed in range(10):
        _, context = rate_checker.job(seed)
        chord = rate_checker.parse_path(context["paths"][2])
        points = chord.point(np.linspace(0, chord.length, 2001))
        nearest = np.hypot(points[:, 0], points[:, 1]).min()
        assert rate_checker.CHORD_OFFSET[0] - 0.01 <= nearest <= rate_checker.CHORD_OFFSET[1] + 0.01


@pytest.mark.parametrize("seeds", seed_sweep())
def test_stiff_reference_scores_full_marks_on_50_seeds(seeds):
    module = load_submission(REPO / "projects/stiff/reference/solution.py")
    scores = {seed: stiff_checker.check(module, seed).score for seed in seeds}
    assert all(score == 10 for score in scores.values()), scores


def test_stiff_without_the_coupling_is_told_so(tmp_path):
    module = load_submission(with_tail(tmp_path, "stiff", "stiff_no_coupling.tail.py"))
    report = stiff_checker.check(module, 0)
    tests = {t.name: t for t in report.tests}
    assert report.score <= 3
    assert tests[stiff_checker.STIFFNESS].score == 0
    assert "K_q = C^T K_phi C" in tests[stiff_checker.STIFFNESS].output
    assert tests[stiff_checker.MEASURED].score < tests[stiff_checker.MEASURED].max_score / 2


def test_stiff_with_lengths_in_cm_is_pointed_at_the_units(tmp_path):
    path = tmp_path / "stiff_cm.py"
    path.write_text((REPO / "projects/stiff/reference/solution.py").read_text() + '''

def tool_compliance(q):
    J = position_jacobian(q) * 100.0  # cm per rad: torques come out in N cm
    return 100.0 * J @ np.linalg.solve(joint_stiffness(), J.T)
''')
    report = stiff_checker.check(load_submission(path), 1)
    compliance = next(t for t in report.tests if t.name == stiff_checker.COMPLIANCE)
    assert compliance.score == 0 and "metres per radian" in compliance.output


def test_stiff_checker_survives_answers_of_the_wrong_shape(tmp_path):
    path = tmp_path / "stiff_shapes.py"
    path.write_text("def joint_stiffness():\n    return [[1, 2], [3, 4]]\n\n"
                    "def tool_compliance(q):\n    raise RuntimeError('not yet')\n\n"
                    "def deflection(q, force):\n    return 'far'\n\n"
                    "def motor_deflection(q, force):\n    return [0] * 5\n")
    report = stiff_checker.check(load_submission(path), 2)
    assert report.score == 0
    assert "must be 5x5" in report.tests[0].output
    assert "not yet" in report.tests[1].output


def test_moves_written_any_valid_way_count_against_the_motors_speed():
    """`F3`, ` F+3 ` and `F+03` are all moves: none may hide from the speed check."""
    from rhino_gym.robots import load_robot
    from rhino_gym.sim.rig import JournalEntry

    robot = load_robot()
    journal = [JournalEntry(k * 0.05, form, b"", None) for k in range(10)
               for form in ("F30", " F+30 ", "F+030"[:4])]
    worst = rate_checker.commanded_excess(journal, 0.0, 1.0, robot)
    assert worst is not None and worst[0] == "F" and worst[1] > worst[2]
    refused = [JournalEntry(k * 0.05, "F30", b"", "refused") for k in range(10)]
    assert rate_checker.commanded_excess(refused, 0.0, 1.0, robot) is None  # never ran


@pytest.mark.parametrize("tail,lost", [
    ("rate_skips_the_chord.tail.py", "never got past the chord's point nearest the base axis"),
    ("rate_swings_the_base.tail.py", "left it by more than"),
])
def test_going_round_the_singularity_earns_nothing_for_it(tmp_path, tail, lost):
    """A reviewer's attacks: parking before the chord, or swinging the base round the
    singularity onto the chord's end, once scored 9/10."""
    program = module_of(with_tail(tmp_path, "rate", tail), tail.split(".")[0])
    report = grade_rate_in_process(program, 1)
    tests = {t.name: t for t in report.tests}
    assert report.score <= 7
    assert tests[rate_checker.THROUGH].score == 0
    assert lost in "\n".join(t.output for t in report.tests)


def test_a_speed_that_wobbles_at_the_window_period_is_seen(tmp_path):
    program = module_of(with_tail(tmp_path, "rate", "rate_wobbles.tail.py"), "rate_wobbles")
    report = grade_rate_in_process(program, 2)
    speed = next(t for t in report.tests if t.name == rate_checker.SPEED)
    assert speed.score <= speed.max_score / 2
    assert "over any 0.3 s" in speed.output


def test_an_infinite_count_does_not_widen_its_own_tolerance(tmp_path):
    module = load_submission(with_tail(tmp_path, "stiff", "stiff_infinite_counts.tail.py"))
    report = stiff_checker.check(module, 3)
    counts = next(t for t in report.tests if t.name == stiff_checker.COUNTS)
    assert counts.score == 0 and report.score == 9
