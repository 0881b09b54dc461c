"""DIRKIN and INVKIN: the references score full marks, wrong solutions less with useful feedback."""
from __future__ import annotations

from pathlib import Path

import pytest

from rhino_gym.grading import load_submission
from rhino_gym.projects.dirkin import checker as dirkin
from rhino_gym.projects.invkin import checker as invkin

REPO = Path(__file__).resolve().parents[1]
SUBMISSIONS = Path(__file__).parent / "submissions"


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_reference_solutions_score_full_marks(seed):
    for checker, project in ((dirkin, "dirkin"), (invkin, "invkin")):
        report = checker.check(load_submission(REPO / "projects" / project / "solution.py"), seed)
        assert report.score == report.max_score == 10.0, report.summary()


def test_dirkin_without_coupling_loses_points_and_is_told_why():
    report = dirkin.check(load_submission(SUBMISSIONS / "dirkin_no_coupling.py"), seed=1)
    by_name = {t.name: t for t in report.tests}
    assert report.score < 7
    assert by_name["counts to joint angles"].score == 0
    assert "q = C^-1 phi" in by_name["counts to joint angles"].output
    assert by_name["joint angles to w"].score == 4.0  # that part is right
    assert by_name["the program's report against the sim"].status == "failed"


def test_invkin_that_never_refuses_loses_points_and_is_told_why():
    report = invkin.check(load_submission(SUBMISSIONS / "invkin_never_refuses.py"), seed=1)
    by_name = {t.name: t for t in report.tests}
    assert by_name["inverse solutions"].score < 4.0
    assert "cm off" in by_name["inverse solutions"].output
    assert by_name["refusals of unreachable targets"].score < 3.0
    assert "cannot be reached but got an answer" in by_name["refusals of unreachable targets"].output
    assert report.to_gradescope()["score"] == pytest.approx(report.score)


def test_starter_code_scores_zero_with_the_exception_shown():
    report = dirkin.check(load_submission(REPO / "projects" / "dirkin" / "starter.py"), seed=1)
    assert report.score == 0
    assert "NotImplementedError" in report.tests[0].output
