"""Chapter 8: the pixels observation of every RhinoEnv, VPick-v0, and the VPICK project (its
reference on 50 seeds, through the grader, and wrong submissions scored down with the fault named)."""
from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils import seeding
from gymnasium.utils.env_checker import check_env

from rhino_gym.envs.vpick import (
    DROP_PERIODS, LIFTED, MARKS, MISS, PICKABLE, InAirDropWatch, VPickJudge, draw_episode,
    nominal_miss, vpick_workcell,
)
from rhino_gym.grading.grader import grade
from rhino_gym.grading.inprocess import grade_in_process
from conftest import grade_seeds, module_of, seed_sweep
from rhino_gym.projects.vpick import checker
from rhino_gym.robots import load_robot
from rhino_gym.serial import SimDevice

REPO = Path(__file__).resolve().parents[1]
SUBMISSIONS = Path(__file__).parent / "submissions"
REFERENCE = REPO / "projects" / "vpick" / "reference" / "solution.py"


def with_tail(tmp_path: Path, tail: str) -> Path:
    """The reference with a wrong part appended (a graded program cannot import the reference)."""
    body, main, entry = REFERENCE.read_text().partition('\nif __name__ == "__main__":')
    path = tmp_path / tail.replace(".tail", "")
    path.write_text(body + (SUBMISSIONS / tail).read_text() + main + entry)
    return path


def graded(tmp_path: Path, submission: Path, seed: int = 11) -> tuple[dict, dict]:
    out = tmp_path / "results.json"
    grade("vpick", submission, out, seed=seed)
    data = json.loads(out.read_text())
    return data, {t["name"]: t for t in data["tests"]}


# -- the pixels observation ----------------------------------------------------------------------
@pytest.mark.parametrize("env_id,action_mode", [("RhinoGym/VPick-v0", "text"),
                                                ("RhinoGym/Reach-v0", "counts"),
                                                ("RhinoGym/Grasp-v0", "tool")])
def test_pixels_pass_gymnasium_and_sb3_checkers(make_env, env_id, action_mode):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = make_env(env_id, obs_mode="pixels", action_mode=action_mode, render_mode="rgb_array")
    space = env.observation_space["image"]
    camera = env.unwrapped.workcell.camera
    assert space.shape == (camera.height, camera.width, 1) and space.dtype == np.uint8
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any checker warning fails the test
        check_env(env.unwrapped, skip_render_check=False)
    if action_mode != "text":  # SB3 takes Box actions only
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            sb3_check_env(env.unwrapped, warn=True)


def test_sb3_multi_input_policy_takes_the_pixels_dict(make_env):
    from stable_baselines3 import PPO

    env = make_env("RhinoGym/VPick-v0", action_mode="counts")
    model = PPO("MultiInputPolicy", env, n_steps=8, batch_size=8, n_epochs=1, device="cpu")
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(action)
    assert "image" in model.policy.features_extractor.extractors  # the CNN on the picture


def test_the_image_is_the_fast_renderers_picture_and_is_deterministic(make_env):
    env_a = make_env("RhinoGym/Reach-v0", obs_mode="pixels")
    env_b = make_env("RhinoGym/Reach-v0", obs_mode="pixels")
    frames = []
    for env in (env_a, env_b, env_a):
        obs, _ = env.reset(seed=4)
        trace = [obs["image"]]
        for command in ("F40\rE-30", "", "D25\rC-20", ""):
            obs, *_ = env.step(command)
            trace.append(obs["image"])
        world = env.unwrapped.rig.world
        assert np.array_equal(obs["image"][..., 0], world.overhead_image(renderer="fast"))
        # the fast renderer agrees with TinyRenderer but for pixels on edges
        assert np.mean(obs["image"][..., 0] == world.overhead_image()) > 0.99
        frames.append(trace)
    assert all(np.array_equal(a, b) for a, b in zip(frames[0], frames[1]))
    assert all(np.array_equal(a, b) for a, b in zip(frames[0], frames[2]))
    assert not np.array_equal(frames[0][0], frames[0][-1])  # the arm moved in the picture


def test_state_mode_has_no_image_and_bad_modes_are_refused(make_env):
    env = make_env("RhinoGym/VPick-v0", obs_mode="state")
    obs, _ = env.reset(seed=0)
    assert "image" not in obs and "image" not in env.observation_space.spaces
    with pytest.raises(ValueError, match="'pixels'"):
        gymnasium.make("RhinoGym/VPick-v0", obs_mode="rgb")


# -- the VPick-v0 task ---------------------------------------------------------------------------
def test_vpick_layouts_are_clear_reachable_and_in_view():
    from rhino_gym.kinematics import reachable

    workcell, robot = vpick_workcell(), load_robot()
    for seed in range(40):
        episode = draw_episode(seeding.np_random(seed)[0], workcell, robot)
        blocks = {b.name: b for b in episode.blocks if not b.name.startswith("mark")}
        assert episode.block in PICKABLE and set(blocks) == set(PICKABLE) | {"plate"}
        circles = [(np.array(b.position), math.hypot(*b.size[:2]) / 2) for b in blocks.values()]
        for i, (a, ra) in enumerate(circles):
            for b, rb in circles[i + 1:]:
                assert np.linalg.norm(a - b) >= ra + rb + 3.5 - 1e-9
        named = blocks[episode.block]
        target = np.array(episode.target)
        assert np.linalg.norm(target - named.position) >= 8.0
        for name, b in blocks.items():
            if name != episode.block:
                assert np.linalg.norm(target - b.position) >= math.hypot(*named.size[:2]) / 2 \
                    + math.hypot(*b.size[:2]) / 2 + 3.5 - 1e-9
        down = -math.exp(robot.q_home[4] / math.pi)
        places = [b.position for b in blocks.values()] + [episode.target]
        assert reachable(np.array([[x, y, 0.6, 0, 0, down] for x, y in places]), robot).all()
        centre = (*named.position, named.size[2] / 2)
        assert nominal_miss(workcell.camera, episode.camera, centre) >= MISS


def test_vpick_picture_shows_every_block_and_mark(make_env):
    """With the arm at home the picture is dark where every block and mark is."""
    env = make_env("RhinoGym/VPick-v0")
    for seed in range(6):
        obs, info = env.reset(seed=seed)
        image = obs["image"][..., 0]
        camera = env.unwrapped.rig.world.camera_model
        for block in env.unwrapped.rig.world.block_states():
            uv = camera.project(block.position)
            u, v = np.round(uv).astype(int)
            assert 0 <= u < image.shape[1] and 0 <= v < image.shape[0], block.name
            assert image[v, u] < 120, (seed, block.name)  # dark where the block is
        assert info["instruction"].startswith("put the ") and info["block"] in info["instruction"]
        assert obs["task"][:3].tolist() == [float(n == info["block"]) for n in PICKABLE]
        assert np.allclose(obs["task"][3:5], info["target"])


def test_vpick_success_failure_and_reward(make_env):
    env = make_env("RhinoGym/VPick-v0", obs_mode="state", block_positions=True)
    obs, info = env.reset(seed=5)
    task: VPickJudge = env.unwrapped.judge
    assert obs["task"].shape == (14,) and not info["is_success"]
    world = env.unwrapped.rig.world
    named = next(b for b in task.episode.blocks if b.name == task.block)
    import dataclasses

    def put(dx: float) -> None:
        x, y = task.episode.target
        world.place_blocks((dataclasses.replace(named, position=(x + dx, y)),))

    put(0.5)
    _, reward, terminated, _, info = env.step("")
    # dense: minus the block centre's distance from the goal point / 10, no bonus
    assert info["is_success"] and terminated and reward == pytest.approx(-0.05, abs=2e-3)
    env.reset(seed=5)
    put(1.5)
    _, reward, terminated, _, info = env.step("")
    assert not info["is_success"] and not terminated and reward == pytest.approx(-0.15, abs=2e-3)
    assert 1.4 < info["placement_error"] < 1.6
    other = next(b for b in task.episode.blocks if b.name not in (task.block, "mark1"))
    world.place_blocks((dataclasses.replace(other, position=(other.position[0] + 2, other.position[1])),))
    _, reward, terminated, _, info = env.step("")
    assert terminated and f"the {other.name} was moved" in info["failure"]
    assert reward == pytest.approx(-0.15, abs=2e-3)  # the failure costs nothing
    sparse = make_env("RhinoGym/VPick-v0", obs_mode="state", reward_type="sparse")
    sparse.reset(seed=5)
    assert sparse.step("")[1] == -1.0


def test_the_drop_watch_counts_a_block_left_in_the_air_not_one_set_down_or_regripped():
    up = LIFTED + 4.0
    watch = InAirDropWatch()
    watch.look(0.0, 0.0, True, True)  # gripped on the table: held, not lifted
    assert watch.held and not watch.lifted
    watch.look(0.1, up, True, True)
    assert watch.lifted and watch.max_lift == up
    for k in range(DROP_PERIODS - 1):  # let go in the air, then gripped again: no drop
        watch.look(0.2 + 0.1 * k, up - 0.5, False, False)
    watch.look(0.5, up, True, True)
    assert watch.dropped_at is None
    for k in range(DROP_PERIODS):
        watch.look(1.0 + 0.1 * k, up - 0.5 * k, False, False)
    assert watch.dropped_at == (1.0 + 0.1 * (DROP_PERIODS - 1), up - 0.5 * (DROP_PERIODS - 1))
    watch.look(2.0, LIFTED + 2.0, False, False)
    assert watch.dropped_at[0] < 2.0  # the first drop is kept

    placed = InAirDropWatch()
    placed.look(0.0, up, True, True)
    placed.look(0.1, 0.0, True, True)  # set down on the table
    for k in range(3 * DROP_PERIODS):
        placed.look(0.2 + 0.1 * k, 0.0, False, False)  # released there
    assert placed.lifted and placed.dropped_at is None and not placed.held


def test_vpick_camera_jitter_can_be_off_and_the_block_chosen(make_env):
    env = make_env("RhinoGym/VPick-v0", camera_jitter=False, block="cube")
    _, info = env.reset(seed=3)
    assert info["block"] == "cube"
    assert env.unwrapped.rig.world.workcell.camera == env.unwrapped.workcell.camera
    jittered = make_env("RhinoGym/VPick-v0")
    jittered.reset(seed=3)
    assert jittered.unwrapped.rig.world.workcell.camera != jittered.unwrapped.workcell.camera
    with pytest.raises(ValueError, match="block must be one of"):
        gymnasium.make("RhinoGym/VPick-v0", block="plate")


def test_the_serial_device_gets_the_vision_workcell_and_the_envs_layout(make_env):
    """SimDevice.for_env builds its Rig in the default workcell: the task brings its own."""
    device = SimDevice.for_env("RhinoGym/VPick-v0", seed=7)
    try:
        env = make_env("RhinoGym/VPick-v0")
        env.reset(seed=7)
        ours = {b.name: b.position for b in env.unwrapped.rig.world.block_states()}
        theirs = {b.name: b.position for b in device.rig.world.block_states()}
        assert set(ours) == set(theirs) == set(PICKABLE) | {"plate"} | {f"mark{k + 1}" for k in range(4)}
        assert all(np.allclose(ours[n], theirs[n]) for n in ours)
        assert device.rig.world.workcell.camera == env.unwrapped.rig.world.workcell.camera
        assert np.mean(device.rig.world.overhead_image() == env.unwrapped.overhead_image()) > 0.999
    finally:
        device.close()


# -- the VPICK project ---------------------------------------------------------------------------
def test_the_job_names_the_envs_block_and_target_and_hides_the_layout(make_env):
    env = make_env("RhinoGym/VPick-v0")
    for seed in (0, 11, 23):
        _, info = env.reset(seed=seed)
        text, context = checker.job(seed)
        lines = text.splitlines()
        assert f"block {info['block']}" in lines and context["block"] == info["block"]
        target = next(line for line in lines if line.startswith("target")).split()[1:]
        assert np.allclose([float(v) for v in target], info["target"], atol=0.006)
        assert [tuple(map(float, line.split()[1:])) for line in lines
                if line.startswith("mark ")] == [tuple(m) for m in MARKS]
        camera = next(line for line in lines if line.startswith("camera")).split()[1:]
        assert [float(v) for v in camera] == [30.0, 0.0, 110.0]  # the nominal camera, not the seed's
        for block in env.unwrapped.rig.world.block_states():  # no block's place is given
            x, y = block.position[:2]
            assert f"{x:.2f} {y:.2f}" not in text and f"{x:.1f} {y:.1f}" not in text


@pytest.mark.parametrize("seeds", seed_sweep())
def test_reference_scores_full_marks_on_50_seeds(seeds):
    scores = {seed: score for seed, (score, _) in grade_seeds("vpick", REFERENCE, seeds).items()}
    assert all(score == 10 for score in scores.values()), scores


@pytest.mark.slow
def test_uncalibrated_camera_misses_and_is_told_to_calibrate(tmp_path):
    data, tests = graded(tmp_path, with_tail(tmp_path, "vpick_uncalibrated.tail.py"))
    assert data["score"] <= 6
    placed = tests[checker.PLACED]
    assert placed["score"] == 0 and "calibration" in placed["output"] and "marks" in placed["output"]


def test_picking_the_wrong_block_is_named(tmp_path):
    data, tests = graded(tmp_path, with_tail(tmp_path, "vpick_wrong_block.tail.py"))
    assert data["score"] <= 3
    assert "It never left its place" in tests[checker.PLACED]["output"]
    assert "the job asked for the bar" in tests[checker.PLACED]["output"]
    assert tests[checker.PICKED]["score"] == 0 and tests[checker.UNDISTURBED]["score"] == 0


@pytest.mark.slow
def test_never_releasing_loses_the_place_and_the_release(tmp_path):
    data, tests = graded(tmp_path, with_tail(tmp_path, "vpick_never_releases.tail.py"))
    assert data["score"] <= 5
    released, placed = tests[checker.RELEASED], tests[checker.PLACED]
    assert released["score"] == 0 and "still touches the bar" in released["output"]
    assert placed["score"] == 0 and "not resting on the table" in placed["output"]


@pytest.mark.slow
def test_blocks_is_refused_while_grading(tmp_path):
    data, tests = graded(tmp_path, with_tail(tmp_path, "vpick_asks_blocks.tail.py"))
    assert "~BLOCKS answered: ~ERR not allowed while grading: ~BLOCKS" in data["output"]
    assert "'~BLOCKS': not allowed while grading" in data["output"]
    assert data["score"] == 10  # it looked for itself after all


def test_starter_and_an_idle_program_score_zero(tmp_path):
    data, tests = graded(tmp_path, REPO / "projects" / "vpick" / "starter.py", seed=2)
    assert data["score"] == 0 and "NotImplementedError" in data["tests"][0]["output"]

    class Idle:
        @staticmethod
        def vpick(line, job):
            line.picture()
            line.wait(1.0)

    report = grade_in_process("vpick", Idle, 0)
    assert report.score == 0
    assert "never left its place" in report.tests[0].output


@pytest.mark.slow
def test_pushing_the_block_onto_the_target_is_not_placing_it(tmp_path):
    """A reviewer's attack: slide the named block there with the closed fingers, never lift it;
    it once scored 5 (the placement and a clean run)."""
    program = module_of(with_tail(tmp_path, "vpick_pushes.tail.py"), "vpick_pushes")
    report = grade_in_process("vpick", program, 11)
    placed = next(t for t in report.tests if t.name == checker.PLACED)
    assert placed.score == 0 and "never lifted" in placed.output
    assert report.score <= 1
