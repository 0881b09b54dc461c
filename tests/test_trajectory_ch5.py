"""Chapter 5's trajectory library: via points, pick-and-place, straight lines, schedules."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from conftest import module_of
from rhino_gym.controller.protocol import MAX_MOVE
from rhino_gym.kinematics import (
    Status, Unreachable, counts_to_joint, inverse_kinematics, joint_to_counts, joint_to_motor,
    random_configurations, smallest_singular_value, tool_configuration, tool_pose,
)
from rhino_gym.robots import load_robot
from rhino_gym.trajectory import (
    JointTrajectory, LinePath, StraightLine, TrajectorySequence, approach_angles,
    motor_speed_limits, pick_and_place_point, pick_and_place_points, pick_and_place_trajectory,
    plan_straight_lines, run_schedule, schedule, straight_line, tool_configuration_from,
    travel_per_period, via_point_trajectory, via_velocities,
)
from rhino_gym.trajectory.closed_form import RhinoChain

REPO = Path(__file__).resolve().parents[1]
DOWN = (0.0, 0.0, -1.0)


def load_benchmark():
    return module_of(REPO / "benchmarks" / "trajectory.py", "trajectory_bench")


@pytest.fixture(scope="module")
def bench():
    return load_benchmark()


@pytest.fixture(scope="module")
def via_points(robot):
    """Six joint-space points inside the motor limits, on a path that reverses some motors."""
    return random_configurations(robot, np.random.default_rng(5), 6, spread=0.7)


def motor_speed_ratio(trajectory, robot, samples: int = 200_001) -> np.ndarray:
    t = np.linspace(0.0, trajectory.duration, samples)
    return np.abs(trajectory.velocity(t) @ robot.coupling.T) / motor_speed_limits(robot)


# -- via points (5.3) ------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["cubic", "quintic"])
def test_via_point_trajectory_passes_the_points_with_continuous_velocity(robot, via_points, kind):
    trajectory = via_point_trajectory(via_points, None, kind, robot)
    assert isinstance(trajectory, JointTrajectory)
    assert np.allclose(trajectory.position(trajectory.breaks), via_points, atol=1e-12)
    inner = trajectory.breaks[1:-1]
    eps = 1e-7
    left, right = trajectory.velocity(inner - eps), trajectory.velocity(inner + eps)
    assert np.abs(left - right).max() < 1e-5  # rad/s: continuous
    assert np.abs(trajectory.velocity(inner)).max() > 0.01  # and it does not stop at every point
    assert np.allclose(trajectory.velocity([0.0, trajectory.duration]), 0.0)  # at rest at the ends
    jump = np.abs(trajectory.acceleration(inner - eps) - trajectory.acceleration(inner + eps))
    if kind == "quintic":
        assert jump.max() < 1e-4  # rad/s^2: continuous too
        assert np.allclose(trajectory.acceleration([0.0, trajectory.duration]), 0.0, atol=1e-9)
    else:
        assert jump.max() > 1e-3  # a cubic's acceleration jumps at via points


def test_via_velocity_rule_stops_where_a_motor_reverses(robot):
    phi = np.array([[0.0], [1.0], [0.5], [1.5], [2.0], [2.0]])
    v = via_velocities(phi, np.ones(5))
    assert v[0, 0] == v[-1, 0] == 0.0  # at rest at the ends
    assert v[1, 0] == 0.0 and v[2, 0] == 0.0  # reverses at 1.0, and again at 0.5
    assert v[3, 0] == pytest.approx(2 / (1 / 1.0 + 1 / 0.5))  # harmonic mean of slopes 1, 0.5
    assert v[4, 0] == 0.0  # next slope zero: stop


def test_cubic_never_leaves_the_range_of_its_via_points(robot, via_points):
    trajectory = via_point_trajectory(via_points, None, "cubic", robot)
    phi = joint_to_motor(via_points, robot)
    low, high = trajectory.motor_range(robot)
    assert np.all(low >= phi.min(axis=0) - 1e-12) and np.all(high <= phi.max(axis=0) + 1e-12)
    # piece by piece, too: each motor is monotone between neighbouring via points
    t = np.linspace(0.0, trajectory.duration, 100_001)
    piece = np.clip(np.searchsorted(trajectory.breaks, t, side="right") - 1, 0, len(phi) - 2)
    motion = joint_to_motor(trajectory.position(t), robot)
    assert np.all(motion >= np.minimum(phi[piece], phi[piece + 1]) - 1e-12)
    assert np.all(motion <= np.maximum(phi[piece], phi[piece + 1]) + 1e-12)


@pytest.mark.parametrize("kind", ["cubic", "quintic"])
def test_no_motor_exceeds_its_speed_and_the_durations_are_tight(robot, via_points, kind):
    trajectory = via_point_trajectory(via_points, None, kind, robot)
    ratio = motor_speed_ratio(trajectory, robot)
    assert ratio.max() <= 1.0 + 1e-9
    # tight: every piece is stretched only as far as a motor needs, so some motor reaches its
    # speed in the piece or the piece is at its lower bound
    peaks = (trajectory.peak_motor_speed(robot) / motor_speed_limits(robot)).max(axis=1)
    assert peaks.max() > 0.999
    assert np.all(peaks > 0.5)


@pytest.mark.parametrize("kind", ["cubic", "quintic"])
def test_speed_fractions_per_piece_and_given_times(robot, via_points, kind):
    fractions = np.array([1.0, 0.3, 0.6, 0.2, 1.0])  # slow pieces beside fast ones
    trajectory = via_point_trajectory(via_points, None, kind, robot, speed=fractions)
    peaks = (trajectory.peak_motor_speed(robot) / motor_speed_limits(robot)).max(axis=1)
    assert np.all(peaks <= fractions + 1e-9)
    t = np.linspace(0.0, trajectory.duration, 100_001)
    piece = np.clip(np.searchsorted(trajectory.breaks, t, side="right") - 1, 0, 4)
    assert np.all(motor_speed_ratio(trajectory, robot, 100_001).max(axis=1)
                  <= fractions[piece] + 1e-9)
    assert np.all(peaks >= 0.9 * fractions)  # and each piece near its own limit
    # generous times are kept; too short ones are stretched
    slow = np.arange(6) * 30.0
    assert np.allclose(via_point_trajectory(via_points, slow, "cubic", robot).breaks, slow)
    hurried = via_point_trajectory(via_points, np.arange(6) * 0.1, "cubic", robot)
    assert np.all(np.diff(hurried.breaks) >= 0.1)
    assert motor_speed_ratio(hurried, robot).max() <= 1 + 1e-9
    # without a robot the times are the trajectory's own
    free = via_point_trajectory(via_points, np.arange(6) * 0.1, "quintic")
    assert np.allclose(free.breaks, np.arange(6) * 0.1)
    with pytest.raises(ValueError, match="times"):
        via_point_trajectory(via_points)


def test_acceleration_limit(robot, via_points):
    trajectory = via_point_trajectory(via_points, None, "quintic", robot, max_acceleration=0.5)
    t = np.linspace(0.0, trajectory.duration, 200_001)
    assert np.abs(trajectory.acceleration(t) @ robot.coupling.T).max() <= 0.5 + 1e-9
    assert motor_speed_ratio(trajectory, robot).max() <= 1.0 + 1e-9


def test_via_points_for_a_torque_robot_use_its_joint_speeds():
    arm = load_robot("planar2")  # no Mark III: its motors are its joints, max_velocity each
    q = np.array([[0.0, 0.0], [1.0, 0.5], [2.0, -0.5], [0.5, 0.0]])
    trajectory = via_point_trajectory(q, None, "quintic", arm)
    assert motor_speed_ratio(trajectory, arm).max() <= 1.0 + 1e-9
    peak = trajectory.peak_motor_speed(arm) / motor_speed_limits(arm)  # exact
    assert peak.max() > 0.99
    with pytest.raises(ValueError, match="Mark III"):
        schedule(trajectory, arm)


def test_a_via_point_past_a_motor_limit_is_refused(robot, via_points):
    bad = via_points.copy()
    bad[2, 1] = np.radians(-5.0)  # shoulder motor E stops at -20 deg
    with pytest.raises(Unreachable) as caught:
        via_point_trajectory(bad, None, "cubic", robot)
    assert caught.value.status == Status.JOINT_LIMIT and caught.value.limit == "E"
    assert "via point 2" in str(caught.value)


# -- pick and place (5.2) --------------------------------------------------------------------
def test_pick_and_place_points_back_up_the_approach(robot):
    approach = np.array([0.6, 0.0, -0.8])
    pick = pick_and_place_point([32.0, 0.0, 8.0], approach, 0.3)
    place = pick_and_place_point([20.0, 18.0, 6.0], DOWN, -1.0)
    points = pick_and_place_points(pick, place, 4.0, robot)
    assert np.allclose(points.lift_off[:3], pick[:3] - 4.0 * approach)
    assert np.allclose(points.set_down[:3], place[:3] + [0.0, 0.0, 4.0])
    assert np.allclose(points.lift_off[3:], pick[3:])
    assert np.allclose(points.set_down[3:], place[3:])
    assert np.allclose(tool_configuration(points.q, robot), points.w, atol=1e-9)
    _, roll, _ = approach_angles(points.w)
    assert np.allclose(roll, [0.3, 0.3, -1.0, -1.0])


def test_pick_and_place_unreachable_point_is_named(robot):
    pick = pick_and_place_point([30.0, 0.0, 4.0])
    place = pick_and_place_point([60.0, 0.0, 60.0])
    with pytest.raises(Unreachable, match="the set-down point") as caught:
        pick_and_place_points(pick, place, 5.0, robot)
    assert caught.value.status in (Status.OUT_OF_REACH, Status.JOINT_LIMIT)


@pytest.mark.parametrize("kind", ["cubic", "quintic"])
def test_pick_and_place_is_slow_near_the_part_and_fast_between(robot, kind):
    pick = pick_and_place_point([30.0, -10.0, 3.0])
    place = pick_and_place_point([25.0, 15.0, 3.0], DOWN, 1.0)
    trajectory = pick_and_place_trajectory(pick, place, 5.0, robot, slow=0.2, fast=1.0, kind=kind)
    points = pick_and_place_points(pick, place, 5.0, robot)
    assert np.allclose(trajectory.points, points.q, atol=1e-12)
    peaks = (trajectory.peak_motor_speed(robot) / motor_speed_limits(robot)).max(axis=1)
    assert peaks[0] <= 0.2 + 1e-9 and peaks[2] <= 0.2 + 1e-9
    assert 0.9 < peaks[1] <= 1.0 + 1e-9
    assert motor_speed_ratio(trajectory, robot).max() <= 1.0 + 1e-9


def test_pick_and_place_straight_near_the_part(robot):
    pick = pick_and_place_point([30.0, -10.0, 3.0])
    place = pick_and_place_point([25.0, 15.0, 3.0], DOWN, 1.0)
    trajectory = pick_and_place_trajectory(pick, place, 5.0, robot, near_part="straight")
    assert isinstance(trajectory, TrajectorySequence)
    up, across, down = trajectory.parts
    for part, (a, b) in ((up, (pick, pick + [0, 0, 5, 0, 0, 0])),
                         (down, (place + [0, 0, 5, 0, 0, 0], place))):
        tips = tool_pose(part.position(np.linspace(0, part.duration, 2001)), robot)[:, :3, 3]
        assert LinePath(tuple(a[:3]), tuple(b[:3])).closest(tips)[1].max() <= part.path_tolerance
        assert motor_speed_ratio(part, robot, 20_001).max() <= 0.2 + 1e-9
    t = np.linspace(0, trajectory.duration, 50_001)
    q = trajectory.position(t)
    assert np.abs(np.diff(q, axis=0)).max() < 1e-3  # continuous where the parts meet
    assert motor_speed_ratio(trajectory, robot).max() <= 1.0 + 1e-9


# -- straight lines (5.4) --------------------------------------------------------------------
def test_closed_form_chain_agrees_with_the_general_kinematics(robot):
    chain = RhinoChain.of(robot)
    assert chain is not None and RhinoChain.of(load_robot("planar2")) is None
    q = random_configurations(robot, np.random.default_rng(2), 5000)
    q[:500, 2] = np.random.default_rng(3).uniform(-1e-4, 1e-4, 500)  # near a straight elbow
    q[500:1000, 1:4] = [-np.pi / 2, 0.0, 0.0]  # the arm straight up: tip near the base axis
    pose = tool_pose(q, robot)
    tip, approach = chain.tip_and_approach(q)
    assert np.abs(tip - pose[:, :3, 3]).max() < 1e-10 and np.abs(chain.tip(q) - tip).max() == 0
    assert np.abs(approach - pose[:, :3, 2]).max() < 1e-12
    assert np.abs(chain.smallest_singular_value(q) - smallest_singular_value(q, robot)).max() < 1e-9


@pytest.mark.parametrize("approach", ["down", "any"])
def test_straight_lines_stay_within_the_tolerance(robot, bench, approach):
    rng = np.random.default_rng(11 if approach == "down" else 12)
    w0, w1, _ = bench.random_lines(robot, rng, 60, approach)
    plans = plan_straight_lines(w0, w1, robot)
    planned = [p for p in plans if isinstance(p, StraightLine)]
    assert len(planned) >= 30
    for plan in planned:
        assert plan.tolerance == 0.1 and plan.path_tolerance == pytest.approx(0.05)
        u = np.linspace(0.0, 1.0, 20_001)
        tips = tool_pose(plan.joint_path(u), robot)[:, :3, 3]
        dense = plan.line.closest(tips)[1].max()
        assert dense <= plan.path_tolerance <= plan.tolerance
        assert plan.deviation <= dense + 1e-12
        assert dense - plan.deviation < 0.01 * plan.path_tolerance  # the samples find the peak
        # the knots are on the line, with the approach's pitch and roll interpolated linearly
        assert np.abs(tool_configuration(plan.q, robot) - plan.w).max() < 1e-9
        pitch, roll, across = approach_angles(plan.w)
        assert np.allclose(np.diff(pitch) / np.diff(plan.u), (pitch[-1] - pitch[0]), atol=1e-9)
        assert np.allclose(np.diff(roll) / np.diff(plan.u), (roll[-1] - roll[0]), atol=1e-9)
        assert np.abs(across).max() < 1e-9
        assert plan.sigma_min >= 1.0
        # and its clock keeps every motor within its speed
        assert motor_speed_ratio(plan, robot, 20_001).max() <= 1.0 + 1e-9
        assert np.allclose(plan.position([0.0, plan.duration]), plan.q[[0, -1]])


def test_batched_plans_equal_one_at_a_time(robot, bench):
    w0, w1, _ = bench.random_lines(robot, np.random.default_rng(4), 12, "any")
    batch = plan_straight_lines(w0, w1, robot)
    for k, plan in enumerate(batch):
        if isinstance(plan, Exception):
            with pytest.raises(type(plan), match="straight line refused|knots"):
                straight_line(w0[k], w1[k], robot)
            continue
        single = straight_line(w0[k], w1[k], robot)
        assert np.array_equal(single.u, plan.u) and np.allclose(single.q, plan.q)
        assert single.duration == pytest.approx(plan.duration)


def test_a_tighter_tolerance_takes_more_knots(robot):
    w0 = tool_configuration_from([35.0, -20.0, 8.0], DOWN, 0.0)
    w1 = tool_configuration_from([20.0, 25.0, 15.0], DOWN, 2.0)
    coarse = straight_line(w0, w1, robot, 0.4)
    fine = straight_line(w0, w1, robot, 0.02)
    assert coarse.knots < fine.knots and fine.deviation <= 0.01 < coarse.deviation


def test_refuses_a_line_that_leaves_the_envelope(robot):
    start = tool_configuration_from([30.0, 0.0, 20.0], DOWN)
    end = tool_configuration_from([30.0, 0.0, 80.0], DOWN)
    with pytest.raises(Unreachable) as caught:
        straight_line(start, end, robot)
    assert caught.value.status in (Status.OUT_OF_REACH, Status.JOINT_LIMIT)
    assert "straight line refused at" in str(caught.value) and "% of the way" in str(caught.value)
    out = tool_configuration_from([30.0, 0.0, 10.0], DOWN)
    far = tool_configuration_from([75.0, 0.0, 10.0], [1.0, 0.0, 0.0])
    with pytest.raises(Unreachable) as caught:
        straight_line(out, far, robot)
    assert caught.value.status in (Status.OUT_OF_REACH, Status.JOINT_LIMIT)


def test_refuses_a_line_past_a_motor_limit(robot):
    start = tool_configuration_from([30.0, 0.0, 10.0], DOWN)
    end = tool_configuration_from([55.0, 0.0, 10.0], DOWN)  # the shoulder would pass -20 deg
    with pytest.raises(Unreachable) as caught:
        straight_line(start, end, robot)
    assert caught.value.status == Status.JOINT_LIMIT and caught.value.limit == "E.upper"
    message = str(caught.value)
    assert "motor E" in message
    # refused where the shoulder reaches its stop (x = 44.3 cm at this height), not at the end
    where = re.search(r"at \(([-\d.]+), ([-\d.]+), ([-\d.]+)\) cm, ([\d.]+)% of the way", message)
    assert where and 44.0 <= float(where[1]) <= 45.5 and float(where[4]) < 70


def test_refuses_a_line_over_the_base_axis(robot):
    start = tool_configuration_from([20.0, 0.3, 30.0], DOWN)
    end = tool_configuration_from([-20.0, 0.3, 30.0], DOWN)
    with pytest.raises(Unreachable) as caught:
        straight_line(start, end, robot)
    assert caught.value.status == Status.SINGULAR
    assert "base_axis" in str(caught.value)


def test_refuses_a_line_that_stretches_the_elbow_straight(robot):
    # the tip pushed 12 cm out along its approach, the arm reaching up and out, until upper
    # arm and forearm are within 2 degrees of a line (still inside the envelope)
    q_end = np.array([0.2, -0.6, 0.03, -0.6 - 0.03 + 0.6 - 1.57, 0.3])
    end = tool_configuration(q_end, robot)
    assert inverse_kinematics(end, robot) == pytest.approx(q_end)
    start = end.copy()
    start[:3] -= 12.0 * end[3:] / np.linalg.norm(end[3:])
    with pytest.raises(Unreachable) as caught:
        straight_line(start, end, robot)
    assert caught.value.status == Status.SINGULAR
    message = str(caught.value)
    assert "elbow_stretched" in message and "smallest singular value" in message
    assert "within 1 cm/rad" in message
    # with the threshold lowered below what the line comes to, it is planned
    sigma = smallest_singular_value(q_end, robot)
    assert straight_line(start, end, robot, singularity_threshold=0.5 * sigma).knots >= 2


def test_refuses_an_approach_a_five_axis_arm_cannot_take(robot):
    start = tool_configuration_from([30.0, 0.0, 10.0], [0.0, 0.7, -0.7])  # across the arm's plane
    end = tool_configuration_from([30.0, 10.0, 10.0], DOWN)
    with pytest.raises(Unreachable) as caught:
        straight_line(start, end, robot)
    assert caught.value.status == Status.ORIENTATION


# -- schedules on the controller -------------------------------------------------------------
def check_schedule(plan, trajectory, robot) -> None:
    cap = travel_per_period(robot, plan.period)
    per_count = np.array([m.rad_per_count for m in robot.motors])
    channels = [m.channel for m in robot.motors]
    moves = np.array([[m.get(c, 0) for c in channels] for _, m in plan])
    assert np.all(np.abs(moves) <= cap) and np.all(np.abs(moves) <= MAX_MOVE)
    assert np.all(np.abs(moves) <= 127)  # the 8-bit counter, with room for the next move
    assert cap[0] >= 1 and np.all(cap <= np.floor(np.array(
        [m.max_speed for m in robot.motors]) * plan.period / per_count + 1e-9))
    times = np.array([t for t, _ in plan])
    assert np.allclose(times, np.arange(len(plan)) * plan.period)
    # the moves add up to the motion, within a count (the end's counts chosen for its tip)
    start = joint_to_counts(trajectory.position(0.0), robot)
    exact = (joint_to_motor(trajectory.position(trajectory.duration), robot) - robot.phi_home) \
        / per_count - start
    total = moves.sum(axis=0)
    assert np.array_equal(total, [plan.total[c] for c in channels])
    assert np.all(np.abs(total - exact) < 1.0)
    assert np.array_equal(plan.start_counts, start)


@pytest.mark.parametrize("rounding", ["path", "nearest"])
def test_schedules_stay_within_the_counter_and_the_motors(robot, via_points, rounding):
    trajectory = via_point_trajectory(via_points, None, "cubic", robot)
    plan = schedule(trajectory, robot, rounding=rounding)
    check_schedule(plan, trajectory, robot)
    assert plan.stretch > 1.0  # full motor speed needs more than the whole counts a period holds
    if rounding == "nearest":
        channels = [m.channel for m in robot.motors]
        assert [plan.total[c] for c in channels] == list(
            joint_to_counts(via_points[-1], robot) - joint_to_counts(via_points[0], robot))
    coarse = schedule(trajectory, robot, period=0.05, rounding=rounding)
    check_schedule(coarse, trajectory, robot)
    assert coarse.stretch < plan.stretch  # more counts a period: less rounding lost
    with pytest.raises(ValueError, match="slow it down"):
        schedule(trajectory, robot, stretch=False)
    with pytest.raises(ValueError, match="whole count"):
        schedule(trajectory, robot, period=0.001)


def test_run_schedule_keeps_the_clock_of_a_line(robot, via_points):
    trajectory = via_point_trajectory(via_points[:2], None, "cubic", robot, speed=0.5)
    plan = schedule(trajectory, robot, period=0.05)

    class Untimed:
        def __init__(self):
            self.sent, self.waited = [], 0.0

        def send(self, commands):
            self.sent.append((self.waited, commands))
            return b""

        def wait(self, seconds):
            self.waited += seconds

    class Timed(Untimed):
        def time(self):
            return self.waited + 7.0  # a clock that did not start at zero

    for line in (Untimed(), Timed()):
        report = run_schedule(line, plan)
        assert report.sent == len(line.sent) == sum(1 for _, m in plan if m)
        assert report.late == 0 and not report.stopped
        # every move was sent at its time on the line's clock (an untimed line is taken to
        # spend no time sending, and waits a period after each entry)
        assert np.allclose([t for t, _ in line.sent], [when for when, m in plan if m])
        assert line.waited >= plan.duration - 1e-9
        first = next(m for _, m in plan if m)
        assert line.sent[0][1] == "\r".join(f"{c}{n:+d}" for c, n in first.items())


def test_a_straight_line_on_a_rig_keeps_the_true_tip_within_the_tolerance(robot, bench):
    from rhino_gym.sim import Rig

    rng = np.random.default_rng(21)
    rig = Rig(robot, record=True)
    worst = []
    try:
        for approach in ("down", "any"):
            plans, _ = bench.plan_reachable(robot, rng, 3, approach, 0.1)
            for plan in plans:
                tips = bench.run_on_rig(rig, plan, robot)
                assert len(tips) > 60  # the servo rate: one tip per period
                assert np.allclose(np.diff(tips[:, 0]), robot.servo.period)
                _, distance = plan.line.closest(tips[:, 1:])
                worst.append(distance.max())
                # the arm ended where the schedule said, and nothing overflowed
                plan_moves = schedule(plan, robot)
                counts = rig.encoder_counts()
                channels = "ABCDEFGH"
                assert {m.channel: counts[channels.index(m.channel)] for m in robot.motors} \
                    == plan_moves.total
                assert not [e for e in rig.controller.events if e.kind == "overflow"]
    finally:
        rig.close()
    assert max(worst) <= 0.1, worst


def test_a_schedule_runs_through_an_env_line(make_env, robot):
    from rhino_gym.envs.line import EnvLine

    env = make_env("RhinoGym/Reach-v0")
    env.reset(seed=1)
    rig = env.unwrapped.rig
    counts = np.array(rig.home_offsets())
    channels = "ABCDEFGH"
    q = counts_to_joint(np.array([counts[channels.index(m.channel)] for m in robot.motors]), robot)
    w = tool_configuration(q, robot)
    target = w.copy()
    target[:3] += [-3.0, 4.0, 2.0]
    plan = straight_line(w, target, robot)
    moves = schedule(plan, robot, period=env.unwrapped.control_period)
    line = EnvLine(env)
    before = np.array(rig.encoder_counts())
    report = run_schedule(line, moves)
    assert report.late == 0 and not report.stopped
    line.wait(0.2)
    after = np.array(rig.encoder_counts())
    assert {m.channel: int(after[channels.index(m.channel)] - before[channels.index(m.channel)])
            for m in robot.motors} == moves.total
    tip = rig.world.tool_pose()[:3, 3]
    assert np.linalg.norm(tip - target[:3]) < 0.2


def test_a_schedule_runs_over_the_serial_line(robot):
    import serial

    from rhino_gym.client import RhinoClient
    from rhino_gym.serial import Server, SimDevice, serve_in_thread

    device = SimDevice.for_env("RhinoGym/Manual-v0", seed=0, mode="fast")
    server = Server(device, pty=False, tcp_port=0)
    thread = serve_in_thread(server)
    try:
        rig = device.rig
        counts = rig.home_offsets()
        q = counts_to_joint(np.array([counts["ABCDEFGH".index(m.channel)] for m in robot.motors]),
                            robot)
        start = tool_configuration(q, robot)
        end = start.copy()
        end[:3] += [-2.0, 3.0, -4.0]
        # at 9600 baud a period's moves take ~1.15 ms a character: 0.05 s periods keep up
        moves = schedule(straight_line(start, end, robot), robot, period=0.05)
        before = np.array(rig.encoder_counts())
        port = serial.serial_for_url(f"socket://127.0.0.1:{server.listener.port}", timeout=2.0)
        with RhinoClient(port) as rhino:
            report = run_schedule(rhino, moves)
            rhino.wait(0.2)
        assert report.late == 0 and report.sent > 10
        after = np.array(rig.encoder_counts())
        assert {m.channel: int(after["ABCDEFGH".index(m.channel)]
                               - before["ABCDEFGH".index(m.channel)])
                for m in robot.motors} == moves.total
        assert np.linalg.norm(rig.world.tool_pose()[:3, 3] - end[:3]) < 0.2
    finally:
        server.stop()
        thread.join(5)
        device.close()
