"""rhino_gym.dynamics: the planar arm's closed form, Newton-Euler for any robot, RK4, equilibria."""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from conftest import module_of
from rhino_gym import dynamics as dyn
from rhino_gym.robots import load_robot

REPO = Path(__file__).resolve().parents[1]
ROBOTS_WITH_LINKS = ("planar2", "adept_one", "intelledex660")


@pytest.fixture(scope="module")
def arm():
    return load_robot("planar2")


@pytest.fixture(scope="module")
def general_arm(arm):
    """A planar arm that is not two thin rods: centres of mass off the links' lines and out of
    the plane, full inertia tensors, DH offsets along the axes, gravity tilted in and out of the
    plane. The closed form must hold for it too."""
    links = (
        dataclasses.replace(arm.links[0], mass=3.1, com=np.array([-0.21, 0.04, 0.02]),
                            inertia=np.array([[0.01, 0.002, 0.001], [0.002, 0.05, 0.003],
                                              [0.001, 0.003, 0.055]])),
        dataclasses.replace(arm.links[1], mass=0.7, com=np.array([-0.12, -0.03, -0.01]),
                            inertia=np.array([[0.004, 0.0, 0.0005], [0.0, 0.011, 0.0],
                                              [0.0005, 0.0, 0.013]])),
    )
    rows = (dataclasses.replace(arm.dh[0], d=4.0, a=42.0),
            dataclasses.replace(arm.dh[1], d=-2.5, a=31.0))
    return dataclasses.replace(arm, dh=rows, links=links, gravity=np.array([2.0, -9.5, 0.7]))


def states(n: int, dof: int, seed: int, robot=None):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (n, dof))
    if robot is not None:  # prismatic joints: a few cm to a few tens of cm (m here)
        prismatic = np.array([row.type == "prismatic" for row in robot.dh])
        q[:, prismatic] = rng.uniform(0.02, 0.2, (n, prismatic.sum()))
    return q, rng.uniform(-4 * np.pi, 4 * np.pi, (n, dof)), rng.uniform(-20, 20, (n, dof))


def relative(a, b):
    return float((np.abs(a - b).max(axis=-1) / np.abs(b).max(axis=-1)).max())


# --- the model's structure (section 7.2) --------------------------------------------------

@pytest.mark.parametrize("which", ["arm", "general_arm"])
def test_mass_matrix_symmetric_positive_definite(which, request):
    robot = request.getfixturevalue(which)
    q, _, _ = states(500, 2, 1)
    closed, composite = dyn.planar_mass_matrix(robot, q), dyn.mass_matrix(robot, q)
    assert np.array_equal(closed, np.swapaxes(closed, -1, -2))  # symmetric by construction
    assert np.abs(composite - np.swapaxes(composite, -1, -2)).max() < 1e-14  # to rounding
    for d in (closed, composite):
        assert np.linalg.eigvalsh(d).min() > 0


@pytest.mark.parametrize("name", ROBOTS_WITH_LINKS)
def test_composite_mass_matrix_of_every_robot_is_spd(name):
    robot = load_robot(name)
    q, _, _ = states(200, len(robot.dh), 2, robot)
    d = dyn.mass_matrix(robot, q)
    assert np.abs(d - np.swapaxes(d, -1, -2)).max() < 1e-12 * np.abs(d).max()
    assert np.linalg.eigvalsh(d).min() > 0


@pytest.mark.parametrize("which", ["arm", "general_arm"])
def test_d_dot_minus_2c_is_skew_and_c_is_c_qdot(which, request):
    robot = request.getfixturevalue(which)
    q, qd, _ = states(500, 2, 3)
    rate = dyn.planar_mass_matrix_rate(robot, q, qd)
    n_matrix = rate - 2 * dyn.planar_coriolis_matrix(robot, q, qd)
    assert np.abs(n_matrix + np.swapaxes(n_matrix, -1, -2)).max() < 1e-12
    c = np.einsum("...ij,...j->...i", dyn.planar_coriolis_matrix(robot, q, qd), qd)
    assert np.abs(c - dyn.planar_coriolis(robot, q, qd)).max() < 1e-12
    # D' is the time derivative of D along q' (central difference)
    h = 1e-6
    numeric = (dyn.planar_mass_matrix(robot, q + h * qd)
               - dyn.planar_mass_matrix(robot, q - h * qd)) / (2 * h)
    assert np.abs(numeric - rate).max() < 1e-7


def test_thin_rod_numbers_by_hand(arm):
    """The file's two rods: D at q2 = 0 and the gravity torque holding both links level."""
    d = dyn.planar_mass_matrix(arm, [0.0, 0.0])
    # D22 = m2 l^2/3 = 1/12; D12 = D22 + m2 a1 l/2 = 1/12 + 1/8;
    # D11 = m1 l^2/3 + m2 (a1^2 + l^2/3 + a1 l)
    assert d[1, 1] == pytest.approx(1 / 12, rel=1e-12)
    assert d[0, 1] == pytest.approx(1 / 12 + 1 / 8, rel=1e-12)
    assert d[0, 0] == pytest.approx(2 * 0.25 / 3 + 0.25 + 1 / 12 + 0.25, rel=1e-12)
    assert dyn.planar_gravity(arm, [0.0, 0.0]) == pytest.approx([12.2625, 2.4525], rel=1e-12)
    assert np.abs(dyn.planar_gravity(arm, arm.q_home)).max() < 1e-12


@pytest.mark.parametrize("which", ["arm", "general_arm"])
def test_closed_form_equals_newton_euler(which, request):
    robot = request.getfixturevalue(which)
    q, qd, qdd = states(5000, 2, 4)
    closed = dyn.planar_inverse_dynamics(robot, q, qd, qdd)
    assert relative(closed, dyn.inverse_dynamics(robot, q, qd, qdd)) <= 1e-9
    assert np.abs(dyn.planar_gravity(robot, q) - dyn.gravity_torque(robot, q)).max() < 1e-12
    assert np.abs(dyn.planar_mass_matrix(robot, q) - dyn.mass_matrix(robot, q)).max() < 1e-12
    # the energies: K = q'^T D q' / 2 and h = dP/dq (central difference)
    h = 1e-6
    for k in range(2):
        step = np.zeros(2)
        step[k] = h
        slope = (dyn.potential_energy(robot, q + step)
                 - dyn.potential_energy(robot, q - step)) / (2 * h)
        assert np.abs(slope - dyn.planar_gravity(robot, q)[:, k]).max() < 1e-7


def test_closed_form_refuses_a_robot_that_is_not_planar():
    with pytest.raises(ValueError):
        dyn.planar_mass_matrix(load_robot("adept_one"), np.zeros(4))


# --- Newton-Euler for any robot -----------------------------------------------------------

@pytest.mark.parametrize("name", ROBOTS_WITH_LINKS)
def test_newton_euler_matches_roboticstoolbox_rne(name):
    pytest.importorskip("roboticstoolbox")
    from rhino_gym.kinematics import to_roboticstoolbox

    robot = load_robot(name)
    model = to_roboticstoolbox(robot, units="m")
    q, qd, qdd = states(100, len(robot.dh), 5, robot)
    ours = dyn.inverse_dynamics(robot, q, qd, qdd)
    theirs = np.array([model.rne(a, b, c) for a, b, c in zip(q, qd, qdd)])
    assert relative(ours, theirs) <= 1e-9


def test_friction_sign_model_matches_roboticstoolbox_and_smooth_model_is_continuous():
    pytest.importorskip("roboticstoolbox")
    from rhino_gym.kinematics import to_roboticstoolbox

    robot = load_robot("adept_one")  # a prismatic joint among the revolute ones
    links = tuple(dataclasses.replace(link, viscous=0.3 + i, coulomb=0.2 * (i + 1))
                  for i, link in enumerate(robot.links))
    robot = dataclasses.replace(robot, links=links)
    model = to_roboticstoolbox(robot, units="m")
    q, qd, qdd = states(50, 4, 6, robot)
    ours = dyn.inverse_dynamics(robot, q, qd, qdd) + dyn.friction_torque(robot, qd, "sign")
    theirs = np.array([model.rne(a, b, c) for a, b, c in zip(q, qd, qdd)])
    assert relative(ours, theirs) <= 1e-9
    slow = np.array([[1e-6, -1e-6, 0.0, 1e-4]])
    smooth = dyn.friction_torque(robot, slow, "smooth")
    assert np.abs(smooth).max() < 0.02 * max(link.coulomb for link in links)
    assert dyn.friction_torque(robot, np.zeros((1, 4)), "sign").tolist() == [[0, 0, 0, 0]]
    with pytest.raises(ValueError):
        dyn.friction_torque(robot, slow, "stiction")


@pytest.mark.parametrize("name", ROBOTS_WITH_LINKS)
def test_forward_dynamics_inverts_inverse_dynamics(name):
    robot = load_robot(name)
    q, qd, qdd = states(300, len(robot.dh), 7, robot)
    tau = dyn.inverse_dynamics(robot, q, qd, qdd) + dyn.friction_torque(robot, qd, "smooth")
    assert np.abs(dyn.forward_dynamics(robot, q, qd, tau) - qdd).max() < 1e-9


def test_batched_over_leading_axes(arm):
    q, qd, qdd = states(24, 2, 8)
    flat = dyn.inverse_dynamics(arm, q, qd, qdd)
    shaped = dyn.inverse_dynamics(arm, q.reshape(2, 3, 4, 2), qd.reshape(2, 3, 4, 2),
                                  qdd.reshape(2, 3, 4, 2))
    assert shaped.shape == (2, 3, 4, 2) and np.array_equal(shaped.reshape(24, 2), flat)
    single = dyn.inverse_dynamics(arm, q[5], qd[5], qdd[5])
    assert single.shape == (2,) and np.allclose(single, flat[5], rtol=1e-14, atol=0)
    # gravity may change per state: zero gravity leaves D q'' + c
    no_g = dyn.inverse_dynamics(arm, q, qd, qdd, gravity=np.zeros((24, 3)))
    assert np.allclose(no_g + dyn.planar_gravity(arm, q), flat, rtol=0, atol=1e-12)


def test_prismatic_joint_units_are_metres():
    """A prismatic joint's q is in metres inside the dynamics: pushing a mass up at 1 m/s^2."""
    robot = load_robot("adept_one")
    q = np.zeros(4)
    q[2] = 0.1  # m
    axis_force = dyn.gravity_torque(robot, q)[2]
    carried = sum(link.mass for link in robot.links[2:])  # the prismatic joint lifts links 3, 4
    assert abs(axis_force) == pytest.approx(carried * 9.81, rel=1e-12)
    assert dyn.si_scale(robot).tolist() == [1.0, 1.0, 0.01, 1.0]


# --- RK4 ----------------------------------------------------------------------------------

@pytest.mark.slow  # a long integration; test_rk4_is_fourth_order stays in the fast tier
def test_rk4_conserves_the_energy_of_the_unforced_frictionless_arm(arm):
    """Bound asserted: |E(t) - E(0)| < 1e-6 of the largest kinetic energy over 5 s at
    dt = 1e-3 s (RK4 with the Newton-Euler forward dynamics; measured 1.7e-8)."""
    t, q, qd = dyn.simulate(arm, [0.3, 1.0], [1.0, -2.0], None, 5.0, 1e-3)
    assert t[-1] == pytest.approx(5.0) and q.shape == (5001, 2)
    kinetic = dyn.kinetic_energy(arm, q, qd)
    energy = kinetic + dyn.potential_energy(arm, q)
    assert np.abs(energy - energy[0]).max() < 1e-6 * kinetic.max()


def test_rk4_is_fourth_order(arm):
    end = {}
    for dt in (4e-3, 2e-3, 2.5e-4):
        end[dt] = dyn.simulate(arm, [0.0, 0.0], [0.0, 0.0], None, 1.0, dt,
                               accel=dyn.planar_forward_dynamics)[1][-1]
    ratio = np.abs(end[4e-3] - end[2.5e-4]).max() / np.abs(end[2e-3] - end[2.5e-4]).max()
    assert 12 < ratio < 20  # 2^4 = 16


def test_simulate_a_batch_of_starts_with_friction(arm):
    links = tuple(dataclasses.replace(link, viscous=0.5, coulomb=0.3) for link in arm.links)
    damped = dataclasses.replace(arm, links=links)
    starts = np.array([[0.0, 0.0], [-1.0, 0.5], [-2.5, 1.0]])
    _, q, qd = dyn.simulate(damped, starts, 0.0, None, 8.0, 2e-3,
                            accel=dyn.planar_forward_dynamics)
    assert q.shape == (4001, 3, 2)
    energy = dyn.kinetic_energy(damped, q, qd) + dyn.potential_energy(damped, q)
    assert np.all(np.diff(energy, axis=0) <= 1e-9)  # friction only takes energy out
    assert np.abs(qd[-1]).max() < 0.2


# --- equilibria (section 7.3) -------------------------------------------------------------

def same_points(a, b, tol=1e-7):
    gap = lambda x, y: np.abs(np.angle(np.exp(1j * (np.asarray(x) - np.asarray(y))))).max()
    return len(a) == len(b) and all(any(gap(x, y) < tol for y in b) for x in a)


@pytest.mark.parametrize("which", ["arm", "general_arm"])
def test_unforced_equilibria_analytic_and_numerical(which, request):
    robot = request.getfixturevalue(which)
    analytic = dyn.planar_equilibria(robot)
    numeric = dyn.find_equilibria(robot)
    assert same_points([e.q for e in analytic], [e.q for e in numeric])
    for e in analytic + numeric:
        assert e.residual < 1e-10
        assert np.abs(dyn.gravity_torque(robot, e.q)).max() < 1e-10
    by_label = {e.label: e for e in analytic}
    assert by_label["link 1 down, link 2 down"].stability == "stable"  # Lagrange-Dirichlet
    for label in ("link 1 down, link 2 up", "link 1 up, link 2 down", "link 1 up, link 2 up"):
        assert by_label[label].stability == "unstable"
        assert by_label[label].eigenvalues.real.max() > 1.0
    assert [e.stable for e in numeric].count(True) == 1


def test_thin_rods_hang_at_home(arm):
    down = {e.label: e for e in dyn.planar_equilibria(arm)}["link 1 down, link 2 down"]
    assert np.allclose(down.q, arm.q_home, atol=1e-12)
    assert np.abs(down.eigenvalues.real).max() < 1e-6  # a centre: frictionless oscillation


def test_friction_makes_hanging_down_asymptotically_stable(arm):
    links = tuple(dataclasses.replace(link, viscous=0.2) for link in arm.links)
    damped = dataclasses.replace(arm, links=links)
    down = dyn.analyse(damped, arm.q_home)
    assert down.stability == "asymptotically stable" and down.eigenvalues.real.max() < 0


def test_pd_gravity_rests_at_the_setpoint_and_is_stable(arm):
    q_ref = np.array([0.4, -0.7])
    law = dyn.pd_gravity_control(arm, kp=[60.0, 25.0], kd=[12.0, 4.0], q_ref=q_ref)
    found = dyn.find_equilibria(arm, law)
    assert len(found) == 1
    assert np.abs(found[0].q - q_ref).max() < 1e-9
    assert found[0].stability == "asymptotically stable"
    _, q, _ = dyn.simulate(arm, arm.q_home, 0.0, law, 6.0, 2e-3, accel=dyn.planar_forward_dynamics)
    assert np.abs(q[-1] - q_ref).max() < 1e-4


def test_pd_without_gravity_comes_to_rest_short_by_gravity_over_gain(arm):
    q_ref = np.array([0.4, -0.7])
    kp = np.array([60.0, 25.0])
    law = dyn.pd_control(kp=kp, kd=[12.0, 4.0], q_ref=q_ref)
    found = dyn.find_equilibria(arm, law)
    assert len(found) == 1
    rest = found[0].q
    assert found[0].stability == "asymptotically stable"
    # Kp (q_ref - q*) = h(q*): q* = q_ref - Kp^-1 h(q*), a real shift (link 2 droops)
    assert np.abs(rest - (q_ref + dyn.pd_equilibrium_shift(arm, kp, rest))).max() < 1e-9
    assert np.abs(rest - q_ref).max() > 0.05
    _, q, _ = dyn.simulate(arm, arm.q_home, 0.0, law, 6.0, 2e-3, accel=dyn.planar_forward_dynamics)
    assert np.abs(q[-1] - rest).max() < 1e-4


def test_a_weak_pd_upright_is_unstable(arm):
    """Up, PD-gravity is stable at any positive gains; plain PD needs Kp above gravity's pull."""
    up = np.array([np.pi / 2, 0.0])
    weak = dyn.analyse(arm, up, dyn.pd_control(kp=5.0, kd=1.0, q_ref=up))
    assert weak.stability == "unstable" and not weak.stable
    assert dyn.analyse(arm, up, dyn.pd_gravity_control(arm, 5.0, 1.0, up)).stable


# --- the benchmark, short -----------------------------------------------------------------

def test_dynamics_benchmark_short_run(tmp_path):
    bench = module_of(REPO / "benchmarks" / "dynamics.py", "dynamics_bench")
    out = tmp_path / "dynamics.json"
    result = bench.run(states=200, fall_seconds=0.5, out=out, repeats=2, substeps=(1, 50))
    saved = json.loads(out.read_text())
    assert saved["states"] == 200 == result["states"]
    agree = saved["worst_relative_agreement"]
    for key in ("closed_form_vs_newton_euler", "closed_form_vs_rtb_rne", "newton_euler_vs_rtb_rne"):
        assert agree[key] <= 1e-9, key
    # PyBullet reads the URDF's text: on the same numbers it agrees to rounding, and with the
    # file's numbers the gap is no more than the URDF's rounding of the inertias can make it
    assert saved["newton_euler_on_the_urdf_numbers_vs_pybullet"] <= 1e-9
    assert agree["newton_euler_vs_pybullet"] <= max(1e-9, 1e3 * saved["urdf_izz_relative_rounding"])
    fall = saved["free_fall"]
    assert fall["model_semi_implicit_euler_1ms_vs_pybullet_1ms_rad"] < 1e-6
    assert fall["pybullet_by_substeps"]["50"]["error_rad"] <= 1e-3
    assert fall["rk4_step_check_rad"] < 1e-8
    assert saved["speedup_vs_rtb_rne"]["newton_euler"] > 1
