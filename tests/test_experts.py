"""Each learning setup's expert solves it, acting only through the setup's own action space."""
from __future__ import annotations

import gymnasium
import numpy as np
import pytest

import rhino_gym  # noqa: F401
from rhino_gym.experts import EXPERTS, expert_for
from rhino_gym.registration import SETUPS


def episode(env, expert, seed: int) -> tuple[bool, list]:
    """One episode of the expert from a seeded reset: success at the end, and its actions."""
    observation, info = env.reset(seed=seed)
    expert.reset()
    actions, done = [], False
    while not done:
        action = expert(observation, env)
        assert env.action_space.contains(action), f"{action!r} is not in {env.action_space}"
        actions.append(action)
        observation, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
    return bool(info["is_success"]), actions


@pytest.mark.parametrize("env_id", list(EXPERTS))
def test_an_expert_solves_its_setup_on_one_seed(make_env, env_id):
    success, actions = episode(make_env(env_id), expert_for(env_id), seed=5)
    assert success
    assert len(actions) > 1


@pytest.mark.slow
@pytest.mark.parametrize("env_id", list(EXPERTS))
def test_an_expert_solves_its_setup_on_20_seeds(make_env, env_id):
    env, expert = make_env(env_id), expert_for(env_id)
    failed = [seed for seed in range(100, 120) if not episode(env, expert, seed)[0]]
    assert not failed, f"{env_id}'s expert failed seeds {failed}"


@pytest.mark.parametrize("env_id", list(EXPERTS))
def test_an_expert_answers_in_states_a_learner_reaches(make_env, env_id):
    """DAgger asks the expert wherever the learner goes: random actions for 40 steps, the
    expert asked at each, its answer always in the action space."""
    env, expert = make_env(env_id), expert_for(env_id)
    env.action_space.seed(4)
    observation, _ = env.reset(seed=4)
    expert.reset()
    for _ in range(40):
        assert env.action_space.contains(expert(observation, env))
        observation, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            observation, _ = env.reset(seed=5)
            expert.reset()


def test_an_expert_is_deterministic(make_env):
    env_id = "RhinoGym/ReachGoal-v0"
    first = episode(make_env(env_id), expert_for(env_id), seed=3)[1]
    second = episode(make_env(env_id), expert_for(env_id), seed=3)[1]
    np.testing.assert_array_equal(np.array(first), np.array(second))


def test_every_expert_is_for_a_registered_setup_and_others_are_refused_clearly():
    assert set(EXPERTS) <= set(SETUPS)
    with pytest.raises(ValueError, match="a lab id: use its learning setup"):
        expert_for("RhinoGym/Reach-v0")
    with pytest.raises(ValueError, match="no expert"):
        expert_for("RhinoGym/Nothing-v0")
    assert callable(expert_for("rhino_gym:RhinoGym/ReachGoal-v0"))


def test_an_expert_drives_a_wrapped_env_as_a_data_collector_would(make_env):
    """policy(obs, env) with the env wrapped again (as Minari's DataCollector wraps it)."""
    env = gymnasium.wrappers.RecordEpisodeStatistics(make_env("RhinoGym/HomeCounts-v0"))
    success, _ = episode(env, expert_for("RhinoGym/HomeCounts-v0"), seed=1)
    assert success


def test_the_thread_expert_follows_the_planned_route_with_a_way_back_out(make_env):
    """The legs it drives, read from the state at every step, are Board.route's (the route
    each board was drawn to keep clear) in order, each opening's line back out to its
    standoff between them."""
    from rhino_gym.experts.motion import joint_angles
    from rhino_gym.experts.thread import THREAD_SPEED, leg_now

    env, expert = make_env("RhinoGym/ThreadGoal-v0"), expert_for("RhinoGym/ThreadGoal-v0")
    observation, _ = env.reset(seed=7)
    unwrapped = env.unwrapped
    board = unwrapped.judge.board
    route = board.route(unwrapped.robot)
    legs, done = [], False
    while not done:
        q = joint_angles(env)
        leg = leg_now(unwrapped.judge, unwrapped.robot, unwrapped.rig.world.tool_pose()[:3, 3],
                      float(q[1] + q[2] + q[3]))
        if not legs or not (np.allclose(leg.start, legs[-1].start) and np.allclose(leg.end, legs[-1].end)):
            legs.append(leg)
        observation, _, terminated, truncated, info = env.step(expert(observation, env))
        done = terminated or truncated
    assert info["is_success"]
    back = [leg for leg in legs if leg.speed == THREAD_SPEED and leg.opening is None]
    forward = [leg for leg in legs if all(leg is not b for b in back)]
    assert len(forward) == len(route) and len(legs) == 3 * len(board.openings) - 1
    for leg, planned in zip(forward, route):
        np.testing.assert_allclose(leg.start, planned.start)
        np.testing.assert_allclose(leg.end, planned.end)
        assert (leg.pitch0, leg.pitch1, leg.opening) == (planned.pitch0, planned.pitch1, planned.through)
    for k, leg in enumerate(back):
        np.testing.assert_allclose(leg.start, board.openings[k].deep())
        np.testing.assert_allclose(leg.end, board.openings[k].standoff())


def test_the_thread_expert_threads_each_opening_in_order_touching_nothing(make_env):
    env = make_env("RhinoGym/ThreadGoal-v0")
    success, actions = episode(env, expert_for("RhinoGym/ThreadGoal-v0"), seed=11)
    tracker = env.unwrapped.judge.tracker
    assert success and tracker.complete and not tracker.touches and tracker.problem is None
    assert len(tracker.threaded) == 3 and tracker.threaded == sorted(tracker.threaded)
    assert len(actions) < 150  # done before the setup's horizon truncates


@pytest.mark.parametrize("env_id", ["RhinoGym/VPickGoal-v0", "RhinoGym/ThreadGoal-v0",
                                    "RhinoGym/HomeCounts-v0",
                                    pytest.param("RhinoGym/PickGoal-v0", marks=pytest.mark.slow)])
def test_an_expert_keeps_no_memory_so_a_dagger_labeller_can_trust_it(make_env, env_id):
    """The action is a function of the state now: a fresh expert asked at any step of an
    episode answers as the one that drove it there (a phase kept in the expert would not)."""
    env, driver = make_env(env_id), expert_for(env_id)
    observation, _ = env.reset(seed=7)
    asked, done, step = 0, False, 0
    while not done:
        action = driver(observation, env)
        if step % 5 == 0:
            np.testing.assert_array_equal(expert_for(env_id)(observation, env), action)
            asked += 1
        observation, _, terminated, truncated, info = env.step(action)
        done, step = terminated or truncated, step + 1
    assert info["is_success"] and asked >= 8


def test_vpick_goal_shows_the_fingers_misalignment_with_the_named_block(make_env):
    """grip_yaw's (cos k d, sin k d) in the observation: what the expert turns the tool by."""
    env = make_env("RhinoGym/VPickGoal-v0")
    observation, _ = env.reset(seed=7)
    view = env.unwrapped.view
    assert view.grip_yaw and view.block_positions
    free = view.goal_free_features()
    misalignment = view.grip_misalignment()
    assert np.isclose(np.hypot(*misalignment), 1.0)
    np.testing.assert_allclose(observation["observation"][-2:], misalignment, atol=1e-6)
    assert free[-2:] == [view.feature_space().shape[0] - 2, view.feature_space().shape[0] - 1]
    expert = expert_for("RhinoGym/VPickGoal-v0")
    for _ in range(25):  # over the block, the closing line turned across it
        observation, *_ = env.step(expert(observation, env))
    cos_turn, sin_turn = view.grip_misalignment()
    assert cos_turn > np.cos(np.radians(3.0 * 4)) and abs(sin_turn) < 0.25


def test_pick_goal_shows_the_block_the_work_is_on_and_the_turn_to_its_target(make_env):
    """block_guidance: which block (held, else the feeder's front one), its centre from the
    tip, and (cos k d, sin k d) of the fingers' turn to its target's yaw; each block in turn,
    the turn made before each is let go, none left at the end."""
    env, expert = make_env("RhinoGym/PickGoal-v0"), expert_for("RhinoGym/PickGoal-v0")
    observation, _ = env.reset(seed=2)
    unwrapped = env.unwrapped
    view, judge = unwrapped.view, unwrapped.judge
    scale = view.feature_scale()[-9:]
    assert view.block_guidance and view.goal_free_features()[-9:] == list(range(22, 31))
    seen, turned, done = [], {}, False
    while not done:
        guidance = observation["observation"][-9:] * scale
        k = int(np.argmax(guidance[:4]))
        assert guidance[:4].sum() == 1.0 and k == judge.handled()
        if not seen or seen[-1] != k:
            seen.append(k)
        if k < 3:
            tip = unwrapped.rig.world.tool_pose()[:3, 3]
            np.testing.assert_allclose(guidance[4:7], judge.centre(judge.blocks[k]) - tip,
                                       rtol=1e-4, atol=1e-3)
            if judge.held_block() is not None:
                assert np.linalg.norm(guidance[4:7]) < 2.5  # the block is in the fingers
                turned[k] = guidance[7]  # the cosine as it was carried: 1 once turned
        observation, _, terminated, truncated, info = env.step(expert(observation, env))
        done = terminated or truncated
    assert info["is_success"] and seen == [0, 1, 2, 3]
    assert all(cos_turn > np.cos(4 * np.radians(5.0)) for cos_turn in turned.values()), turned
    np.testing.assert_allclose(observation["observation"][-5:] * scale[-5:], [0, 0, 0, 1, 0])


def test_thread_goal_shows_the_route_legs_ends_around_the_tip(make_env):
    """route_guidance: the next standoff point and the last one (the start's before the first),
    minus the tool tip, with their axes and pitches; what the expert's legs run between."""
    env = make_env("RhinoGym/ThreadGoal-v0")
    observation, _ = env.reset(seed=7)
    unwrapped = env.unwrapped
    view, board = unwrapped.view, unwrapped.judge.board
    tip = unwrapped.rig.world.tool_pose()[:3, 3]
    guidance = view.guidance()
    np.testing.assert_allclose(guidance[:3], board.openings[0].standoff() - tip, atol=1e-9)
    np.testing.assert_allclose(guidance[3:6], board.openings[0].a)
    np.testing.assert_allclose(guidance[7:10], 0.0, atol=1e-4)  # the start is where the tip is
    np.testing.assert_allclose(guidance[10:13], 0.0)  # no axis behind the start
    np.testing.assert_allclose(observation["observation"][-14:] * view.feature_scale()[-14:],
                               guidance, rtol=1e-5, atol=1e-4)
    expert, done = expert_for("RhinoGym/ThreadGoal-v0"), False
    while unwrapped.judge.tracker.next < 1 and not done:
        observation, _, terminated, truncated, _ = env.step(expert(observation, env))
        done = terminated or truncated
    tip = unwrapped.rig.world.tool_pose()[:3, 3]
    guidance = view.guidance()
    np.testing.assert_allclose(guidance[:3], board.openings[1].standoff() - tip, atol=1e-9)
    np.testing.assert_allclose(guidance[7:10], board.openings[0].standoff() - tip, atol=1e-9)
    np.testing.assert_allclose(guidance[10:13], board.openings[0].a)


def test_switch_edges_remember_each_window_from_the_observations_alone(make_env):
    """Along the Home expert's episode the memory fills in: each switch closes, its upper
    edge is seen, then (unless home is met first, scanning down) its lower edge; halfway
    between the two is hard home (the judge's truth) within the scan's count."""
    from rhino_gym.envs.wrappers import EDGE_SCALE

    env, expert = make_env("RhinoGym/HomeCounts-v0"), expert_for("RhinoGym/HomeCounts-v0")
    observation, _ = env.reset(seed=3)
    np.testing.assert_array_equal(observation["edges"], 0.0)  # nothing seen yet
    both, done = {}, False
    while not done:
        memory = observation["edges"].reshape(-1, 5)
        for k in np.flatnonzero(memory[:, 1] * memory[:, 3]):  # both edges: home is known
            if k not in both:
                middle = (memory[k, 2] + memory[k, 4]) / 2 * EDGE_SCALE  # counts from now
                both[k] = (middle, env.unwrapped.judge.home_offsets()[k])
        observation, _, terminated, truncated, info = env.step(expert(observation, env))
        done = terminated or truncated
    memory = observation["edges"].reshape(-1, 5)
    assert info["is_success"] and memory[:, 0].all() and memory[:, 1].all()
    assert len(both) >= 3, memory
    for k, (middle, offset) in both.items():
        assert abs(middle + offset) <= 1.5, (k, middle, offset)  # the motor is -offset from home


def test_switch_edges_and_the_home_expert_refuse_what_they_cannot_read(make_env):
    from rhino_gym.envs.wrappers import SwitchEdges

    with pytest.raises(ValueError, match="obs_mode='state'"):
        SwitchEdges(make_env("RhinoGym/Home-v0"))
    bare = make_env("RhinoGym/Home-v0", obs_mode="state", normalize=True, action_mode="counts")
    observation, _ = bare.reset(seed=0)
    with pytest.raises(ValueError, match="SwitchEdges memory"):
        expert_for("RhinoGym/HomeCounts-v0")(observation, bare)
