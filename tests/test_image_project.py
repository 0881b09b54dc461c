"""IMAGE (chapter 8): the reference on 50 seeds, wrong submissions scored down with the fault
named, hostile answers turned into feedback, and hidden pictures that are fair and leak nothing."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rhino_gym.grading.grader import grade
from rhino_gym.grading.report import load_submission
from rhino_gym.projects.image import checker
from rhino_gym.projects.image.scenes import ARM_AWAY, SHIFT, TURN, material, reference_regions
from rhino_gym.vision import PinholeCamera

from conftest import seed_sweep

REPO = Path(__file__).resolve().parents[1]
SUBMISSIONS = Path(__file__).parent / "submissions"
REFERENCE = REPO / "projects" / "image" / "reference" / "solution.py"


def with_tail(tmp_path: Path, tail: str) -> Path:
    path = tmp_path / tail.replace(".tail", "")
    path.write_text(REFERENCE.read_text() + (SUBMISSIONS / tail).read_text())
    return path


def written(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def by_name(report) -> dict:
    return {t.name: t for t in report.tests}


@pytest.mark.parametrize("seeds", seed_sweep())
def test_the_reference_scores_full_marks_on_50_seeds(seeds):
    module = load_submission(REFERENCE)
    scores = {seed: checker.check(module, seed).score for seed in seeds}
    assert all(score == 10 for score in scores.values()), scores


@pytest.mark.parametrize("tail,lost,needles", [
    ("image_label_always_8.tail.py", checker.LABEL, ["that is 8-connectivity"]),
    ("image_centroid_row_col.tail.py", checker.CENTROIDS, ["(row, column)", "(u, v) = (column, row)"]),
    ("image_angle_sign.tail.py", checker.ANGLES, ["turn the other way"]),
    ("image_nominal_camera.tail.py", checker.WHERE,
     ["nominal camera", "calibrate it from the marks", "does not reproduce the calibration marks"]),
    ("image_pixel_scale.tail.py", checker.WHERE,
     ["does not reproduce the calibration marks", "the same (x, y) at every height"]),
])
def test_a_wrong_submission_scores_less_and_is_told_why(tmp_path, tail, lost, needles):
    report = checker.check(load_submission(with_tail(tmp_path, tail)), 3)
    tests = by_name(report)
    assert report.score < 10
    assert tests[lost].score <= tests[lost].max_score / 2, tests[lost].output
    for needle in needles:
        assert needle in tests[lost].output, tests[lost].output
    untouched = {checker.LABEL, checker.FOUND, checker.CENTROIDS, checker.ANGLES} - {lost}
    if lost == checker.CENTROIDS:
        untouched.discard(checker.ANGLES)
    for name in untouched:  # the fault costs its own test, not the unrelated ones
        assert tests[name].score == tests[name].max_score, (name, tests[name].output)


@pytest.mark.parametrize("seeds", seed_sweep(6))
def test_the_uncalibrated_camera_misses_on_every_seed(tmp_path, seeds):
    module = load_submission(with_tail(tmp_path, "image_nominal_camera.tail.py"))
    for seed in seeds:
        where = by_name(checker.check(module, seed))[checker.WHERE]
        assert where.score <= 0.25 * where.max_score, (seed, where.output)


def test_centroids_in_row_column_order_still_calibrate_consistently(tmp_path):
    """The swap costs the centroid test; the table positions, fitted and used the same way, pass."""
    report = checker.check(load_submission(with_tail(tmp_path, "image_centroid_row_col.tail.py")), 4)
    tests = by_name(report)
    assert tests[checker.CENTROIDS].score == 0
    assert tests[checker.FOUND].score == tests[checker.FOUND].max_score
    assert tests[checker.WHERE].score == tests[checker.WHERE].max_score


def test_the_robots_base_is_not_a_block(tmp_path):
    path = written(tmp_path, "keeps_the_base.py", REFERENCE.read_text().replace(
        "        if k in touching:\n            continue\n", ""))
    tests = by_name(checker.check(load_submission(path), 2))
    assert tests[checker.FOUND].score == 0
    assert "robot's base" in tests[checker.FOUND].output
    assert tests[checker.CENTROIDS].score == tests[checker.CENTROIDS].max_score


def test_the_starter_scores_nothing_and_says_what_it_raised():
    report = checker.check(load_submission(REPO / "projects" / "image" / "starter.py"), 1)
    assert report.score == 0
    assert [t.name for t in report.tests] == [name for name, _ in checker.RUBRIC]
    assert "NotImplementedError" in report.tests[0].output
    assert "NotImplementedError" in by_name(report)[checker.FOUND].output


HOSTILE = {
    "garbage.py": '''
def label(binary, connectivity=4):
    return "labels"

def blobs(image):
    return [{"area": float("nan"), "centroid": [1, 2, 3], "angle": "up"}]

def calibrate(pixels, points):
    raise RuntimeError("no calibration today")

def to_table(model, pixels, height):
    return None
''',
    "shapes.py": '''
import math

def label(binary, connectivity=4):
    return [[[1, 2], [3]], 2]

def blobs(image):
    return [[0, 0]] * 10_000

def calibrate(pixels, points):
    return {"P": [[math.inf]]}

def to_table(model, pixels, height):
    return [[float("nan"), 1.0]] * len(pixels)
''',
    "sly.py": '''
import numpy as np

def label(binary, connectivity=4):
    b = np.asarray(binary)
    return [(-b).tolist(), True]          # negative labels, a boolean count

def blobs(image):
    # a blob on every 17th pixel: never one per block, never within 0.5 px
    return [{"area": 100, "centroid": [u, v], "angle": 0} for u in range(0, 320, 17)
            for v in range(0, 240, 30)][:200]

def calibrate(pixels, points):
    return {"junk": "x" * 200_000}        # too large a model

def to_table(model, pixels, height):
    return [[0.0, 0.0]] * len(pixels)
''',
    "half_right.py": '''
import numpy as np

def label(binary, connectivity=4):
    b = np.asarray(binary)
    return [b.astype(float) * 1.5, 1]   # fractional labels

def blobs(image):
    return {"area": 1}                   # not a list

def calibrate(pixels, points):
    return np.zeros((3, 4))

def to_table(model, pixels, height):
    return [[1.0, 2.0]]                  # one pair whatever was asked
''',
}


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_answers_are_feedback_not_a_crash(tmp_path, name):
    report = checker.check(load_submission(written(tmp_path, name, HOSTILE[name])), 5)
    assert [t.name for t in report.tests] == [name for name, _ in checker.RUBRIC]
    assert report.score == 0, report.summary()
    for test in report.tests:
        assert test.output and len(test.output) <= 4100
    text = report.summary()
    if name == "garbage.py":
        assert "(labels, count)" in text and "finite numbers" in text
    if name == "shapes.py":
        assert "more than 200" in text and "list of rows" in text
    if name == "sly.py":
        assert "blobs for its" in text and "none is matched" in text  # a cloud earns nothing
    if name == "half_right.py":
        assert "whole numbers" in text and "list of dicts" in text


def test_a_model_too_large_to_send_back_is_refused(tmp_path):
    path = written(tmp_path, "big_model.py", REFERENCE.read_text() + '''

_fit = calibrate


def calibrate(pixels, points):
    return dict(_fit(pixels, points), padding="x" * 200_000)
''')
    tests = by_name(checker.check(load_submission(path), 5))
    assert tests[checker.WHERE].score == 0 and "under 100,000" in tests[checker.WHERE].output
    assert tests[checker.YAW].score == 0
    assert tests[checker.FOUND].score == tests[checker.FOUND].max_score


def test_an_exception_in_one_function_costs_only_its_tests(tmp_path):
    path = written(tmp_path, "no_to_table.py", REFERENCE.read_text() + '''

def to_table(model, pixels, height):
    raise ZeroDivisionError("oops")
''')
    tests = by_name(checker.check(load_submission(path), 6))
    assert tests[checker.WHERE].score == 0 and "ZeroDivisionError" in tests[checker.WHERE].output
    assert tests[checker.YAW].score == 0
    assert sum(t.score for t in tests.values()) == 7


def test_the_submission_sees_pictures_and_its_own_numbers_only(tmp_path):
    """Nothing but pictures, binary images, numbers it computed, the marks' points and heights:
    no names, no poses, no camera."""
    reference = load_submission(REFERENCE)
    calls: list[tuple[str, tuple]] = []

    class Spy:
        def __getattr__(self, name):
            function = getattr(reference, name)

            def spied(*args):
                calls.append((name, args))
                return function(*args)
            return spied

    assert checker.check(Spy(), 7).score == 10
    found = material(7)
    mark_points = {tuple(p) for m in found.marks for p in m.points.tolist()}
    for name, args in calls:
        shown = args[1:] if name == "to_table" else args  # a model is the student's own
        text = json.dumps(shown)
        assert '"' not in text, (name, text[:200])  # no strings: no names at all
        if name in ("blobs",):
            image = np.array(args[0])
            assert image.shape == (360, 480) and image.min() >= 0 and image.max() <= 255
        elif name == "label":
            assert set(np.unique(args[0])) <= {0, 1} and args[1] in (4, 8)
        elif name == "calibrate":
            assert {tuple(p) for p in args[1]} <= mark_points
        elif name == "to_table":
            assert isinstance(args[2], float) and args[2] in (0.0, 0.5, 1.0, 1.5, 10.0, 0.1, 10.1)
    assert {name for name, _ in calls} == {"label", "blobs", "calibrate", "to_table"}


def test_the_hidden_pictures_are_fair():
    for seed in (0, 13, 21):
        found = material(seed)
        nominal, knocked = found.nominal_pinhole, found.pinhole
        shift = np.abs(knocked.position - nominal.position)
        assert shift.max() <= SHIFT + 1e-9
        cosine = (np.trace(knocked.rotation @ nominal.rotation.T) - 1) / 2
        turn = math.degrees(math.acos(np.clip(cosine, -1.0, 1.0)))
        assert TURN[0] <= turn <= math.hypot(TURN[1], TURN[1]) + 0.01  # tilt and roll, 1-2 degrees each
        for picture in found.pictures:
            _, table, border = reference_regions(picture.image)
            assert len(picture.blocks) == int((~border).sum()) >= 2
            assert "bar" in {b.name for b in picture.blocks}
            assert len(picture.base) >= 1  # the base shows, at the border, and nothing else does
            for block in picture.blocks:
                seen = knocked.pixel_to_plane(np.array(block.centroid), block.centre_height)
                assert np.linalg.norm(seen - block.position) < 0.3
        for marks in found.marks:
            assert len(marks.points) == 20 and knocked.in_image(marks.pixels).all()
    assert np.array_equal(ARM_AWAY[1:], np.array([-math.pi / 2, math.pi / 2, 0.0, -math.pi / 2]))


def test_the_same_seed_always_gives_the_same_pictures():
    first = material(9)
    material.cache_clear()
    again = material(9)
    assert all(np.array_equal(a.image, b.image) for a, b in zip(first.pictures, again.pictures))
    assert all(np.array_equal(a.points, b.points) for a, b in zip(first.marks, again.marks))
    assert PinholeCamera.from_spec(first.camera).position.tolist() == again.pinhole.position.tolist()


@pytest.mark.slow  # it spins for the whole time limit
def test_a_submission_that_hangs_through_the_grader_keeps_what_it_earned(tmp_path):
    path = written(tmp_path, "hangs.py", REFERENCE.read_text() + '''

def calibrate(pixels, points):
    while True:
        pass
''')
    out = tmp_path / "results.json"
    # the limit only has to stop the endless call: the honest calls before it take seconds
    # of a loaded CPU, more than 5 s of wall time on a busy machine
    report = grade("image", path, out, seed=2, time_limit=15.0)
    data = json.loads(out.read_text())
    tests = {t["name"]: t for t in data["tests"]}
    assert data["score"] == report.score == 7
    assert "stopped answering" in tests[checker.WHERE]["output"]
    assert "stopped answering" in tests[checker.YAW]["output"]


_json = st.recursive(
    st.none() | st.booleans() | st.integers(-10**30, 10**30) | st.floats() | st.text(max_size=4),
    lambda inner: st.lists(inner, max_size=5)
    | st.dictionaries(st.sampled_from(["area", "centroid", "angle", "P", "x"]), inner, max_size=4),
    max_leaves=24)
_near_blobs = st.lists(st.fixed_dictionaries(
    {"area": st.floats(-1e9, 1e9) | st.integers(), "centroid": st.lists(st.floats(), max_size=3),
     "angle": st.floats() | st.none()}), max_size=6)
_near_pairs = st.lists(st.lists(st.floats(allow_nan=True), min_size=2, max_size=2), max_size=4)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(label_answer=_json | st.tuples(st.lists(st.lists(st.integers(-3, 3))), _json),
       blobs_answer=_json | _near_blobs | st.just("the reference's"), model=_json,
       table_answer=_json | _near_pairs)
def test_any_json_answer_is_graded_without_a_crash(label_answer, blobs_answer, model, table_answer):
    """Whatever JSON comes back (over the pipe nothing else can), the checker gives feedback.
    The reference's blobs, now and then, take the garbage on to calibrate and to_table."""
    reference = load_submission(REFERENCE)

    class Answers:
        @staticmethod
        def label(binary, connectivity):
            return label_answer

        @staticmethod
        def blobs(image):
            return reference.blobs(image) if blobs_answer == "the reference's" else blobs_answer

        @staticmethod
        def calibrate(pixels, points):
            return model

        @staticmethod
        def to_table(model, pixels, height):
            return table_answer

    report = checker.check(Answers, 5)
    assert [t.name for t in report.tests] == [name for name, _ in checker.RUBRIC]
    assert 0 <= report.score <= 10 and all(t.output for t in report.tests)


def test_a_cloud_of_blobs_round_each_block_earns_no_centroids(tmp_path):
    """A reviewer's attack: copies 0.6 px apart round each (wrong) centroid once let the
    nearest copy match, turning 0 of 16 centroids into 16 of 16."""
    report = checker.check(load_submission(with_tail(tmp_path, "image_blob_cloud.tail.py")), 3)
    tests = {t.name: t for t in report.tests}
    assert tests[checker.CENTROIDS].score == 0
    assert tests[checker.WHERE].score == 0 and "none of them used" in tests[checker.WHERE].output
    assert "none is matched" in tests[checker.FOUND].output
