"""The gravity feeder, Pick-v0 and PICK: the feeder presents its blocks by gravity, the env
passes the checkers, the reference scores full marks on 50 seeds, wrong programs are told why."""
from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from rhino_gym.datafile import DataFileError
from rhino_gym.envs.pick import POSITION_TOL, PickJudge, yaw_error
from rhino_gym.grading.inprocess import grade_in_process
from conftest import grade_seeds, module_of, seed_sweep
from rhino_gym.projects.pick import checker
from rhino_gym.serial import SimDevice
from rhino_gym.serial.inprocess import DeviceLine
from rhino_gym.sim import Rig
from rhino_gym.workcells import WORKCELL_DIR, load_workcell

REPO = Path(__file__).resolve().parents[1]
SUBMISSIONS = Path(__file__).parent / "submissions"
ALONG_TOL = 0.1  # cm: the next block's centre from the pick centre along the chute (the stop)
TILT_TOL = 1.0  # degrees: its tilt from the chute's slope; across the chute it may sit anywhere
#                 the channel's clearance lets it


def with_tail(tmp_path: Path, tail: str) -> Path:
    """The reference with a wrong part appended (a graded program carries its own copy)."""
    reference = (REPO / "projects/pick/reference/solution.py").read_text()
    body, main, entry = reference.partition('\nif __name__ == "__main__":')
    path = tmp_path / tail.replace(".tail", "")
    path.write_text(body + (SUBMISSIONS / tail).read_text() + main + entry)
    return path


@pytest.fixture(scope="module")
def reference():
    return module_of(REPO / "projects/pick/reference/solution.py", "pick_reference")


@pytest.fixture
def feeder_rig():
    rig = Rig(workcell="pick")
    rig.reset()
    yield rig
    rig.close()


def states(rig) -> dict:
    return {b.name: b for b in rig.world.block_states()}


def take(rig, name: str, spot: int) -> None:
    """Lift a block out of the feeder by teleport, onto the table far from the chute."""
    world = rig.world
    p.resetBasePositionAndOrientation(world.blocks[name], [0.1 * spot, 0.35, 0.0125], [0, 0, 0, 1],
                                      physicsClientId=world.client)
    p.resetBaseVelocity(world.blocks[name], [0, 0, 0], [0, 0, 0], physicsClientId=world.client)


def presented(feeder, block) -> bool:
    """The block rests at the pick point: against the stop, within the channel, tilted by the
    slope."""
    offset = block.position - np.array(feeder.pick_centre)
    along, across = float(offset @ np.array(feeder.downhill)), float(offset @ np.array(feeder.across))
    lift = float(offset @ np.array(feeder.normal))
    return (abs(along) <= ALONG_TOL and abs(across) <= feeder.clearance and abs(lift) <= 0.05
            and abs(tilt_of(block.orientation) - math.degrees(feeder.slope)) <= TILT_TOL)


def tilt_of(orientation) -> float:
    axes = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    return math.degrees(math.acos(min(1.0, abs(axes[2, 2]))))


# -- the feeder in the workcell file ---------------------------------------------------------------
def test_the_pick_workcell_has_a_radial_gravity_feeder_and_default_is_unchanged():
    feeder = load_workcell("pick").feeders[0]
    assert (feeder.name, feeder.kind, feeder.count) == ("part", "gravity", 4)
    assert feeder.block_names == ("part1", "part2", "part3", "part4")
    radial = math.degrees(math.atan2(feeder.pick_point[1], feeder.pick_point[0])) + 180.0
    assert math.degrees(feeder.heading) == pytest.approx(radial, abs=0.01)
    assert np.dot(feeder.normal, feeder.downhill) == pytest.approx(0.0, abs=1e-12)
    assert load_workcell("default").feeders == ()


@pytest.mark.parametrize("old,new,key,needle", [
    ('kind = "gravity"', 'kind = "vibratory"', "feeders[0].kind", "only feeder kind"),
    ("slope = 20.0", "slope = 10.0", "feeders[0].slope", "would not slide"),
    ("friction = 0.2", "friction = 0.4", "feeders[0].slope", "too shallow"),
    ("pick_point = [24.0, -18.0]", "pick_point = [24.0, -60.0]", "feeders[0].pick_point",
     "off the table"),
    ("count = 4", "count = 2.5", "feeders[0].count", "whole number"),
    ("count = 4", "count = 40", "feeders[0].count", "<= 20"),
    ("size = [2.5, 2.5, 2.5]      # along", "size = [2.5, -1.0, 2.5]  # along",
     "feeders[0].block.size", "positive"),
    ('name = "part"', 'name = "part one"', "feeders[0].name", "letters, digits"),
    ("[feeders.block]", "[feeders.blocks]", "feeders[0].block", "missing"),
])
def test_feeder_errors_name_the_file_and_the_key(tmp_path, old, new, key, needle):
    text = (WORKCELL_DIR / "pick.toml").read_text()
    assert text.count(old) == 1
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(old, new))
    with pytest.raises(DataFileError) as caught:
        load_workcell(path)
    assert caught.value.key == key and needle in str(caught.value)
    assert str(path) in str(caught.value)


def test_a_feeder_block_name_may_not_clash_with_a_table_block(tmp_path):
    text = (WORKCELL_DIR / "pick.toml").read_text().replace(
        "# No loose blocks", '[[blocks]]\nname = "part2"\nsize = [2.5, 2.5, 2.5]\n'
        'position = [30.0, 10.0]\nmass = 0.05\ncolour = [0.2, 0.2, 0.8]\n\n# No loose blocks')
    path = tmp_path / "clash.toml"
    path.write_text(text)
    with pytest.raises(DataFileError, match="part2") as caught:
        load_workcell(path)
    assert caught.value.key == "feeders[0].name"


# -- the feeder in the sim -------------------------------------------------------------------------
def test_the_feeder_presents_each_next_block_at_the_pick_point_and_nothing_when_empty(feeder_rig):
    rig, feeder = feeder_rig, feeder_rig.workcell.feeders[0]
    pick = np.array(feeder.pick_centre)
    rig.advance(1.0)
    for k, name in enumerate(feeder.block_names):
        front = states(rig)[name]
        assert presented(feeder, front), (name, front.position - pick)
        take(rig, name, k)
        before = states(rig)
        rig.advance(1.5)
        if k + 1 < feeder.count:  # the next slid the whole way, by gravity: not teleported
            slid = np.linalg.norm(states(rig)[feeder.block_names[k + 1]].position
                                  - before[feeder.block_names[k + 1]].position)
            assert slid == pytest.approx(feeder.block_size[0], abs=0.1)
    left = [b for b in rig.world.block_states() if np.linalg.norm(b.position - pick) < 2.0]
    assert left == []  # empty: nothing at the pick point


def test_the_next_block_slides_in_while_the_arm_lifts_the_front_one(reference):
    """On the grader's device (the task watching every servo period, line time counted)."""
    device = SimDevice.for_env("RhinoGym/Pick-v0", seed=0)
    try:
        rig, task = device.rig, device.judge
        assert rig.workcell.name == "pick"  # the default workcell has no feeder: the task brings pick.toml
        line = DeviceLine(device)
        feeder = rig.workcell.feeders[0]
        text, _ = checker.job(0)
        job = reference.parse_job(text)
        normal = np.array(feeder.normal)
        pick_point = job["pick"] - reference.GRIP_DEPTH * normal
        roll = reference.roll_for(pick_point, -normal, np.array(feeder.across),
                                  reference.Q_HOME[4], math.pi)
        arm = reference.Arm(line)
        path = []
        device.after_period = lambda: path.append(states(rig)["part2"].position)
        assert reference.pick_block(arm, pick_point + reference.NU * normal, pick_point, -normal,
                                    roll)
        line.wait(1.0)
        assert task.held_block() == "part1"
        assert states(rig)["part1"].position[2] > feeder.pick_centre[2] + 3.0
        assert presented(feeder, states(rig)["part2"])
        steps = np.linalg.norm(np.diff(np.array(path), axis=0), axis=1)
        assert steps.max() < 0.5  # cm a servo period: it slid, no jump
        assert not task.events.collisions and not task.events.drops
    finally:
        device.close()


def test_blocks_at_rest_in_the_chute_and_on_the_table_do_not_creep(feeder_rig):
    rig = feeder_rig
    take(rig, "part4", 0)  # one on the table too
    rig.advance(1.0)
    start = states(rig)
    rig.advance(20.0)
    for name, block in states(rig).items():
        assert np.linalg.norm(block.position - start[name].position) < 0.005, name
        assert np.allclose(block.orientation, start[name].orientation, atol=1e-4), name


def test_the_feeder_is_deterministic():
    runs = []
    for _ in range(2):
        rig = Rig(workcell="pick")
        rig.reset()
        rig.advance(0.7)
        take(rig, "part1", 0)
        rig.advance(1.3)
        runs.append([b.position.tolist() + b.orientation.tolist() for b in rig.world.block_states()])
        rig.close()
    assert runs[0] == runs[1]


def test_the_overhead_camera_sees_the_chute_and_its_queue(feeder_rig):
    rig, feeder = feeder_rig, feeder_rig.workcell.feeders[0]
    rig.advance(1.0)
    world, camera = rig.world, rig.world.camera_model
    tiny, fast = world.overhead_image(), world.overhead_image(renderer="fast")
    table = tiny[5, 5]  # a corner of the table, nothing on it

    def pixel(point):
        u, v = np.round(camera.project(np.array([point]))[0]).astype(int)
        return v, u

    for k in range(feeder.count):  # each block's top, dark on the light table, in both renderers
        top = np.array(feeder.queue_centre(k)) + feeder.block_size[2] / 2 * np.array(feeder.normal)
        assert tiny[pixel(top)] < table - 60 and fast[pixel(top)] == tiny[pixel(top)]
    end = np.array(feeder.pick_centre) - (feeder.length - 1.5) * np.array(feeder.downhill)
    assert table - 120 < tiny[pixel(end)] < table - 20  # the bare chute beyond the queue: grey


# -- Pick-v0 ----------------------------------------------------------------------------------------
def test_pick_env_passes_gymnasiums_and_sb3s_checkers_with_render(make_env):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = make_env("RhinoGym/Pick-v0", obs_mode="state", render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=False)
    frame = env.unwrapped.render()
    assert frame.shape == (360, 480, 3) and frame.dtype == np.uint8
    env = make_env("RhinoGym/Pick-v0", obs_mode="state", action_mode="counts")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(env.unwrapped, warn=True)


def test_pick_env_targets_are_the_jobs_and_arrangement_can_be_chosen(make_env):
    env = make_env("RhinoGym/Pick-v0")
    kinds = set()
    for seed in range(8):
        _, info = env.reset(seed=seed)
        _, context = checker.job(seed)
        assert info["targets"] == context["targets"]
        assert info["arrangement"] == context["arrangement"]
        kinds.add(info["arrangement"])
        assert info["pick_centre"] == pytest.approx(list(env.unwrapped.workcell.feeders[0].pick_centre))
    assert kinds == {"row", "stack"}
    stack = make_env("RhinoGym/Pick-v0", arrangement="stack")
    _, info = stack.reset(seed=1)
    xy = {tuple(round(v, 6) for v in t[:2]) for t in info["targets"]}
    assert info["arrangement"] == "stack" and len(xy) == 1
    assert [t[2] for t in info["targets"]] == pytest.approx([1.25, 3.75, 6.25])
    with pytest.raises(ValueError, match="arrangement"):
        make_env("RhinoGym/Pick-v0", arrangement="pyramid")


def test_the_reference_through_the_env_succeeds_with_the_documented_rewards(make_env, reference):
    from rhino_gym.envs.line import EnvLine

    env = make_env("RhinoGym/Pick-v0")
    _, info = env.reset(seed=1)
    text, context = checker.job(1)
    assert info["arrangement"] == context["arrangement"] == "row"
    judge = env.unwrapped.judge
    targets = np.array(info["targets"])[:, :3]
    rewards, misses = [], []  # each step's reward, and the queue's distances from the targets
    step = env.step

    def recording_step(action):
        out = step(action)
        if not (rewards and line.done):  # up to the step that ended the episode
            rewards.append(out[1])
            misses.append(np.linalg.norm([judge.centre(b) for b in judge.blocks[:3]] - targets,
                                         axis=1))
        return out

    env.step = recording_step
    line = EnvLine(env)
    reference.pick(line, text)
    assert line.done and line.info["is_success"], line.info["filled"]
    # dense: minus the first three queued blocks' summed distance from their targets / 10
    np.testing.assert_allclose(rewards, -np.sum(misses, axis=1) / 10.0, atol=1e-5)
    assert rewards[0] < -3.0 and (misses[-1] <= POSITION_TOL).all()  # from the feeder to 0.75 cm
    assert line.info["drops"] == [] and line.info["collisions"] == []


def test_a_non_radial_feeder_is_refused(tmp_path):
    path = tmp_path / "skew.toml"
    path.write_text((WORKCELL_DIR / "pick.toml").read_text().replace("heading = 143.13",
                                                                     "heading = 120.0"))
    rig = Rig(workcell=str(path))
    try:
        with pytest.raises(ValueError, match="radial"):
            PickJudge(rig)
    finally:
        rig.close()


def test_yaw_error_wraps_with_the_blocks_symmetry():
    assert yaw_error(-92.8, -14.7, 90.0) == pytest.approx(11.9)
    assert yaw_error(44.0, -44.0, 90.0) == pytest.approx(2.0)
    assert yaw_error(170.0, -10.0, 180.0) == pytest.approx(0.0)


# -- PICK --------------------------------------------------------------------------------------------
def _cycle_and_speeds(device, context) -> dict:
    """What the 50-seed test checks of a run besides its score (runs in a worker)."""
    rig, task = device.rig, device.judge
    _, _, _, speeds = checker.tip_speeds(rig)
    tips = np.array(rig.record.tips)
    span = round(checker.WINDOW / rig.servo_period)
    true = np.linalg.norm(tips[span:, 1:] - tips[:-span, 1:], axis=1) / checker.WINDOW
    return {"cycle": task.fill_times[-1], "speed_gap": float(np.abs(speeds - true[:len(speeds)]).max())}


@pytest.mark.parametrize("seeds", seed_sweep())
def test_pick_reference_scores_full_marks_on_50_seeds(seeds):
    """The reference through the in-process grader (the sandboxed one runs it at seed 11 in
    test_grader.py); the tip speeds from the encoder counts agree with the true tip's."""
    results = grade_seeds("pick", REPO / "projects/pick/reference/solution.py", seeds,
                          _cycle_and_speeds)
    assert all(score == 10 for score, _ in results.values()), {s: r[0] for s, r in results.items()}
    assert max(kept["cycle"] for _, kept in results.values()) < checker.CYCLE_FULL
    assert max(kept["speed_gap"] for _, kept in results.values()) < 0.6


@pytest.mark.parametrize("tail,test,needle", [
    pytest.param("pick_releases_high.tail.py", checker.DROPS, "fell", marks=pytest.mark.slow),
    pytest.param("pick_drops_from_1_5_cm.tail.py", checker.DROPS, "fell", marks=pytest.mark.slow),
    pytest.param("pick_no_speed_variation.tail.py", checker.SLOW,
                 "Approach the pick and place points slowly", marks=pytest.mark.slow),
    ("pick_hits_chute.tail.py", checker.COLLISIONS, "chute"),
])
def test_wrong_pick_programs_score_less_and_are_told_why(tmp_path, tail, test, needle):
    program = module_of(with_tail(tmp_path, tail), tail.split(".")[0])
    report = grade_in_process("pick", program, 3)
    tests = {t.name: t for t in report.tests}
    assert report.score < 10
    assert tests[test].score == 0 and needle in tests[test].output, tests[test].output


def test_a_pick_program_that_does_nothing_scores_nothing():
    class Idle:
        @staticmethod
        def pick(line, job):
            line.wait(2.0)

    report = grade_in_process("pick", Idle, 0)
    assert report.score == 0
    assert "0 of 3 blocks" in report.tests[0].output
