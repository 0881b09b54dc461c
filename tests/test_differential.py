"""Chapter 6: Jacobians against finite differences and roboticstoolbox, singularities,
resolved-motion rate control, stiffness and compliance."""
from __future__ import annotations

import numpy as np
import pytest

from rhino_gym.kinematics import (
    DAMPING_THRESHOLD, SINGULARITY_KINDS, RateController, characteristic_length,
    compliance_ellipsoid, counts_per_period, deflection, deflection_counts, joint_rates,
    joint_stiffness, joint_to_motor, limit_motor_speed, manipulability, manipulator_jacobian,
    motor_jacobian, motor_rates, motor_stiffness, plot_compliance_ellipsoids, position_jacobian,
    random_configurations, singularities, singularity_kinds, smallest_singular_value,
    task_jacobian, to_roboticstoolbox, tool_compliance, tool_configuration, tool_jacobian,
    tool_pose,
)
from rhino_gym.kinematics.differential import example_singular_poses, plot_singularities
from rhino_gym.robots import load_robot

H = 1e-6  # rad (or cm): central-difference step


def rhino_configurations(robot, n, seed):
    return random_configurations(robot, np.random.default_rng(seed), n)


def limit_configurations(robot, n, seed):
    """Uniform within a torque or position robot's joint limits (one turn at most)."""
    low, high = robot.q_limits
    low, high = np.maximum(low, -np.pi), np.minimum(high, np.pi)
    return np.random.default_rng(seed).uniform(low, high, (n, len(low)))


def central_difference(function, q):
    """d function / dq at each row of q, (..., m, n), by central differences."""
    columns = []
    for i in range(q.shape[-1]):
        step = np.zeros(q.shape[-1])
        step[i] = H
        columns.append((function(q + step) - function(q - step)) / (2 * H))
    return np.stack(columns, axis=-1)


def angular_difference(q, robot):
    """omega_i from R' R^T (its skew part) by central differences of the tool's rotation."""
    columns = []
    for i in range(q.shape[-1]):
        step = np.zeros(q.shape[-1])
        step[i] = H
        rotation = tool_pose(q, robot)[..., :3, :3]
        rate = (tool_pose(q + step, robot)[..., :3, :3]
                - tool_pose(q - step, robot)[..., :3, :3]) / (2 * H)
        skew = rate @ np.swapaxes(rotation, -1, -2)
        columns.append(np.stack([skew[..., 2, 1], skew[..., 0, 2], skew[..., 1, 0]], axis=-1))
    return np.stack(columns, axis=-1)


# --- the Jacobians ------------------------------------------------------------------------

def test_tool_jacobian_is_dw_dq(robot):
    q = rhino_configurations(robot, 500, seed=1)
    numeric = central_difference(lambda x: tool_configuration(x, robot), q)
    assert np.abs(tool_jacobian(q, robot) - numeric).max() < 1e-6


def test_manipulator_jacobian_is_the_tip_velocity_and_angular_velocity(robot):
    q = rhino_configurations(robot, 500, seed=2)
    ours = manipulator_jacobian(q, robot)
    linear = central_difference(lambda x: tool_pose(x, robot)[..., :3, 3], q)
    assert np.abs(ours[:, :3] - linear).max() < 1e-6
    assert np.abs(ours[:, 3:] - angular_difference(q, robot)).max() < 1e-8
    assert np.allclose(ours[:, :3], position_jacobian(q, robot), atol=1e-12)


def test_jacobians_are_batched_over_leading_axes(robot):
    q = rhino_configurations(robot, 6, seed=3).reshape(2, 3, 5)
    for function in (tool_jacobian, manipulator_jacobian, task_jacobian):
        batch = function(q, robot)
        assert batch.shape[:2] == (2, 3)
        assert np.allclose(batch[1, 2], function(q[1, 2], robot))
    assert manipulability(q, robot).shape == (2, 3)
    assert smallest_singular_value(q, robot).shape == (2, 3)


def test_manipulator_jacobian_agrees_with_roboticstoolbox_at_1000_configurations(robot):
    pytest.importorskip("roboticstoolbox")
    model = to_roboticstoolbox(robot)
    q = rhino_configurations(robot, 1000, seed=4)
    theirs = np.array([model.jacob0(row) for row in q])
    assert np.abs(manipulator_jacobian(q, robot) - theirs).max() <= 1e-9


@pytest.mark.parametrize("name", ["planar2", "intelledex660", "adept_one"])
def test_other_robots_jacobians_agree_with_roboticstoolbox(name):
    pytest.importorskip("roboticstoolbox")
    robot = load_robot(name)
    model = to_roboticstoolbox(robot)
    q = limit_configurations(robot, 1000, seed=5)
    theirs = np.array([model.jacob0(row) for row in q])
    ours = manipulator_jacobian(q, robot)
    assert np.abs(ours - theirs).max() <= 1e-9
    if robot.prismatic.any():  # the slide moves the tip along its axis and turns nothing
        k = int(np.flatnonzero(robot.prismatic)[0])
        assert np.allclose(np.linalg.norm(ours[:, :3, k], axis=-1), 1.0)
        assert np.all(ours[:, 3:, k] == 0.0)
    numeric = central_difference(lambda x: tool_configuration(x, robot), q[:100])
    assert np.abs(tool_jacobian(q[:100], robot) - numeric).max() < 1e-6


def test_task_jacobian_rows_and_the_closed_form_manipulability(robot):
    q = rhino_configurations(robot, 2000, seed=6)
    task = task_jacobian(q, robot)
    assert np.allclose(task[:, :3], manipulator_jacobian(q, robot)[:, :3])
    assert np.allclose(task[:, 3], [0, 1, 1, 1, 0])  # pitch rate = q2' + q3' + q4'
    approach = tool_pose(q, robot)[:, :3, 2]
    assert np.allclose(task[:, 4, 0], approach[:, 2]) and np.allclose(task[:, 4, 4], 1.0)
    length = characteristic_length(robot)
    assert length == pytest.approx(np.hypot(0.95, 16.83))
    radius = np.hypot(*tool_pose(q, robot)[:, :2, 3].T)
    expected = length**2 * radius * 22.86 * 22.86 * np.abs(np.sin(q[:, 2]))
    assert np.allclose(manipulability(q, robot), expected, rtol=1e-9)
    jp = manipulator_jacobian(q, robot)[:, :3]
    assert np.allclose(manipulability(q, robot, "position"),
                       np.sqrt(np.linalg.det(jp @ np.swapaxes(jp, -1, -2))), rtol=1e-9)


# --- singularities --------------------------------------------------------------------------

def rank_loss(q, robot, kind):
    """The smallest singular value of the Jacobian that loses rank at `kind`."""
    if kind in ("base_axis", "arm_in_line"):
        return smallest_singular_value(q, robot, "position")
    if kind == "approach_vertical":  # omega's rows, and the approach rows of dw/dq
        angular = np.linalg.svd(manipulator_jacobian(q, robot)[..., 3:, :], compute_uv=False)
        approach = np.linalg.svd(tool_jacobian(q, robot)[..., 3:, :], compute_uv=False)
        return max(angular[..., -1], approach[..., -1])
    return max(smallest_singular_value(q, robot, "task"),
               smallest_singular_value(q, robot, "manipulator"))


NUDGE = {"base_axis": (0, 0.0, 0.05), "elbow_stretched": (2, 0.05, 0.0),
         "elbow_folded": (2, -0.05, 0.0), "approach_vertical": (3, 0.05, 0.0),
         "arm_in_line": (3, 0.05, 0.0)}


@pytest.mark.parametrize("kind", list(SINGULARITY_KINDS))
def test_each_singularity_loses_rank_and_is_named(robot, kind):
    q = example_singular_poses(robot)[kind]
    phi = joint_to_motor(q, robot)
    assert all(m.limits[0] <= angle <= m.limits[1] for m, angle in zip(robot.motors, phi))
    assert kind in singularity_kinds(q, robot)
    assert rank_loss(q, robot, kind) < 1e-9
    joint, dq, reach_out = NUDGE[kind]
    away = q.copy()
    away[joint] += dq
    if reach_out:  # move the tip off the base axis: the shoulder forward
        away[1] += reach_out
    assert kind not in singularity_kinds(away, robot)
    assert rank_loss(away, robot, kind) > 1e-2


def test_which_jacobian_each_kind_leaves_alone(robot):
    poses = example_singular_poses(robot)
    # the task Jacobian (what rate control inverts) is singular at exactly these
    for kind in ("base_axis", "elbow_stretched", "elbow_folded", "arm_in_line"):
        assert smallest_singular_value(poses[kind], robot) < 1e-9
    # base and roll axes parallel: the five held rates are still independent
    assert smallest_singular_value(poses["approach_vertical"], robot) > 5.0
    # elbow straight: the pitch joint still moves the tip along the arm (the tool is offset)
    assert smallest_singular_value(poses["elbow_stretched"], robot, "position") > 10.0
    assert singularity_kinds(poses["elbow_stretched"], robot) == ["elbow_stretched"]


def test_singularities_are_rare_among_random_configurations(robot):
    q = rhino_configurations(robot, 5000, seed=7)
    masks = singularities(q, robot)
    assert all(not mask.any() for mask in masks.values())
    assert np.all(smallest_singular_value(q, robot) > 0)
    nested = singularity_kinds(np.stack([robot.q_home, q[0]]), robot)
    assert nested == [["approach_vertical"], []]


# --- resolved-motion rate control ---------------------------------------------------------

def held_rates(q, q_rate, robot):
    """What the joint rates do: tip velocity, pitch rate z1 . omega, roll rate r3 . omega."""
    jac = manipulator_jacobian(q, robot)
    motion = np.einsum("...kn,...n->...k", jac, q_rate)
    frames = tool_pose(q, robot)
    pitch_axis = np.stack([-np.sin(q[..., 0]), np.cos(q[..., 0]), 0 * q[..., 0]], axis=-1)
    pitch = np.einsum("...k,...k->...", pitch_axis, motion[..., 3:])
    roll = np.einsum("...k,...k->...", frames[..., :3, 2], motion[..., 3:])
    return motion[..., :3], pitch, roll


def test_rate_control_meets_the_command_away_from_singularities(robot):
    rng = np.random.default_rng(8)
    q = rhino_configurations(robot, 4000, seed=8)
    q = q[smallest_singular_value(q, robot) > 1.5 * DAMPING_THRESHOLD]
    velocity = rng.normal(0.0, 10.0, (len(q), 3))
    approach = rng.normal(0.0, 0.3, (len(q), 2))
    q_rate = joint_rates(q, velocity, robot, approach)
    v, pitch, roll = held_rates(q, q_rate, robot)
    assert np.abs(v - velocity).max() < 1e-9
    assert np.abs(pitch - approach[:, 0]).max() < 1e-10
    assert np.abs(roll - approach[:, 1]).max() < 1e-10
    # zero approach rates by default: the tool keeps its pitch and spin
    _, pitch, roll = held_rates(q, joint_rates(q, velocity, robot), robot)
    assert np.abs(pitch).max() < 1e-10 and np.abs(roll).max() < 1e-10


def test_rate_control_is_bounded_at_and_near_every_singularity(robot):
    length = characteristic_length(robot)
    rng = np.random.default_rng(9)
    for kind, q in example_singular_poses(robot).items():
        for dq in [0.0, 1e-12, 1e-8, 1e-5, 1e-3, 1e-2]:
            near = q + dq * rng.normal(size=5)
            velocity = rng.normal(0.0, 25.0, 3)
            approach = rng.normal(0.0, 1.0, 2)
            q_rate = joint_rates(near, velocity, robot, approach)
            assert np.all(np.isfinite(q_rate)), kind
            bound = np.linalg.norm(np.concatenate([velocity, length * approach]))
            assert np.linalg.norm(q_rate) <= bound / DAMPING_THRESHOLD * (1 + 1e-9), kind


def test_rate_control_stays_accurate_off_the_singular_direction(robot):
    # elbow straight: moving the tip sideways is still possible (the base does it). The
    # damping (lambda = 1 cm/rad at the singularity) leaves an error of at most
    # lambda^2 / (sigma^2 + lambda^2) of a command that has no part along the singular
    # direction, sigma the next smallest singular value (15.7 cm/rad here).
    q = example_singular_poses(robot)["elbow_stretched"]
    length = characteristic_length(robot)
    task = task_jacobian(q, robot, length)
    u, sigma, _ = np.linalg.svd(task)
    sideways = np.array([0.0, 5.0, 0.0])
    assert abs(u[:, -1] @ np.r_[sideways, 0, 0]) < 1e-12
    v, pitch, roll = held_rates(q, joint_rates(q, sideways, robot), robot)
    error = np.linalg.norm(np.r_[v - sideways, length * pitch, length * roll])
    assert 0.0 < error <= 5.0 / (sigma[-2] ** 2 + 1.0)


def test_motors_never_exceed_their_speed_and_keep_their_direction(robot):
    rng = np.random.default_rng(10)
    q = rhino_configurations(robot, 2000, seed=10)
    velocity = rng.normal(0.0, 1e6, (len(q), 3))
    approach = rng.normal(0.0, 1e4, (len(q), 2))
    phi_rate = motor_rates(joint_rates(q, velocity, robot, approach), robot)
    limited = limit_motor_speed(phi_rate, robot)
    speeds = np.array([m.max_speed for m in robot.motors])
    assert np.all(np.abs(limited) <= speeds * (1 + 1e-12))
    assert np.allclose(np.abs(limited / speeds).max(axis=1), 1.0)  # one motor at full speed
    cosine = np.einsum("ij,ij->i", limited, phi_rate) / (
        np.linalg.norm(limited, axis=1) * np.linalg.norm(phi_rate, axis=1))
    assert np.allclose(cosine, 1.0)
    controller = RateController(robot)
    per_count = np.array([m.rad_per_count for m in robot.motors])
    most = np.ceil(speeds * robot.servo.period / per_count + 0.5)
    for row, v, a in zip(q[:200], velocity, approach):
        counts = controller.step(row, v, a)
        assert np.all(np.abs(controller.motor_rate) <= speeds * (1 + 1e-12))
        assert np.all(np.abs(counts) <= most)


def test_counts_with_the_carried_remainder_add_up_to_the_commanded_travel(robot):
    rng = np.random.default_rng(11)
    per_count = np.array([m.rad_per_count for m in robot.motors])
    period = robot.servo.period
    phi_rates = rng.uniform(-1, 1, (5000, 5)) * [m.max_speed for m in robot.motors]
    remainder, total = None, np.zeros(5, dtype=np.int64)
    for k, rate in enumerate(phi_rates):
        counts, remainder = counts_per_period(rate, robot, remainder)
        assert counts.dtype == np.int64
        total += counts
        exact = phi_rates[: k + 1].sum(axis=0) * period / per_count
        assert np.all(np.abs(total - exact) <= 0.5 + 1e-9)
    # a steady command: exactly the rounded travel, period after period
    controller = RateController(robot)
    q = robot.q_home + np.array([0.2, 0.1, -0.2, 0.3, 0.0])
    sent = np.zeros(5, dtype=np.int64)
    for n in range(1, 601):
        sent += controller.step(q, np.array([1.3, -0.7, 0.4]), np.array([0.01, 0.05]))
        exact = n * controller.motor_rate * period / per_count
        assert np.all(np.abs(sent - exact) <= 0.5 + 1e-9)  # never more than half a count out
    assert np.abs(sent).max() > 50


def test_soft_home_straight_out_is_motor_e_alone(robot):
    # the figure in docs/differential.md: 5 cm/s along +x at soft home
    controller = RateController(robot)
    counts = [controller.step(robot.q_home, np.array([5.0, 0.0, 0.0])) for _ in range(4)]
    assert np.allclose(controller.joint_rate, [0, 0.2187, -0.2187, 0, 0], atol=1e-4)
    assert [c.tolist() for c in counts] == [[0, 2, 0, 0, 0]] * 3 + [[0, 1, 0, 0, 0]]
    controller.step(robot.q_home, np.array([25.0, 0.0, 0.0]))
    assert controller.scale == pytest.approx(0.296, abs=1e-3)


def test_rate_controller_needs_a_mark3_robot():
    with pytest.raises(ValueError, match="motors"):
        RateController(load_robot("planar2"))


# --- stiffness and compliance ---------------------------------------------------------------

def test_joint_stiffness_is_symmetric_positive_definite(robot):
    k_phi = motor_stiffness(robot)
    assert np.allclose(np.diag(k_phi)[1], 0.4 / np.radians(0.1135))  # E: N m per rad
    k_q = joint_stiffness(robot)
    assert np.allclose(k_q, k_q.T)
    assert np.linalg.eigvalsh(k_q).min() > 0
    assert np.allclose(k_q, robot.coupling.T @ k_phi @ robot.coupling)


def test_deflection_counts_agree_with_the_deflection_through_the_motor_jacobian(robot):
    rng = np.random.default_rng(12)
    q = rhino_configurations(robot, 500, seed=12)
    force = rng.normal(0.0, 5.0, (len(q), 3))
    per_count = np.array([m.rad_per_count for m in robot.motors])
    counts = deflection_counts(q, force, robot)
    via_motors = np.einsum("...kn,...n->...k", motor_jacobian(q, robot), counts * per_count)
    assert np.allclose(via_motors, deflection(q, force, robot), atol=1e-12)
    # first order: the pose the deflected motors give is where the compliance says
    small = force / np.linalg.norm(force, axis=1, keepdims=True) * 0.01  # 0.01 N
    dq = deflection_counts(q, small, robot) * per_count @ robot.coupling_inverse.T
    moved = tool_pose(q + dq, robot)[:, :3, 3] - tool_pose(q, robot)[:, :3, 3]
    expected = deflection(q, small, robot)
    assert np.abs(moved - expected).max() < 1e-3 * np.abs(expected).max()


def test_units_by_hand_arm_stretched_level_pushed_down(robot):
    # Upper arm and forearm level (q2 = q3 = 0), tool pointing down (q4 = 0): each motor
    # measures its link's angle from the horizontal, so a vertical force F at the tip loads
    # motor E with F a2, D with F a3 and C with F a4 (lever arms in metres).
    q = np.array([0.0, 0.0, 0.0, 0.0, 0.0])
    force = np.array([0.0, 0.0, -10.0])  # N, down
    tau_q = (manipulator_jacobian(q, robot)[:3].T * 0.01) @ force
    assert tau_q[1] == pytest.approx(10.0 * (0.2286 + 0.2286 + 0.0095))  # shoulder, N m
    counts = deflection_counts(q, force, robot)
    assert counts == pytest.approx([0.0, 10 * 0.2286 / 0.4, 10 * 0.2286 / 0.25,
                                    10 * 0.0095 / 0.1, 0.0])
    # the tip drops by F sum(a_i^2 / K_i) (m), K_i in N m per rad of motor angle
    k = np.diag(motor_stiffness(robot))
    drop_m = 10.0 * (0.2286**2 / k[1] + 0.2286**2 / k[2] + 0.0095**2 / k[3])
    # and the tool, hanging d5 below the pitch axis, swings back by d5 times motor C's give
    back_m = 0.1683 * 10.0 * 0.0095 / k[3]
    assert deflection(q, force, robot) == pytest.approx([-100 * back_m, 0.0, -100 * drop_m])
    assert tool_compliance(q, robot)[2, 2] == pytest.approx(100 * drop_m / 10.0)  # cm per N


def test_compliance_ellipsoid(robot):
    q = rhino_configurations(robot, 300, seed=13)
    radii, axes = compliance_ellipsoid(q, robot)
    compliance = tool_compliance(q, robot)
    assert np.allclose(compliance, np.swapaxes(compliance, -1, -2))
    assert np.allclose(compliance @ axes, axes * radii[:, None, :], atol=1e-12)
    assert np.all(radii > 0) and np.all(np.diff(radii, axis=-1) >= 0)
    # tip on the base axis: a force along the tangent turns no joint, the arm is rigid to it
    radii, _ = compliance_ellipsoid(example_singular_poses(robot)["base_axis"], robot)
    assert radii[0] < 1e-12 < radii[1]


def test_pictures(robot, tmp_path):
    for path in (plot_compliance_ellipsoids(robot, path=tmp_path / "ellipses.png"),
                 plot_singularities(robot, tmp_path / "singular.png")):
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
