"""The planar arm's dynamics models against PyBullet and roboticstoolbox-python, in one run.

Inverse dynamics: at random states (q uniform over a turn, q' within the
file's max_velocity, q'' within +-20 rad/s^2) the closed-form Lagrange-Euler
model (rhino_gym.dynamics.planar) and the batched recursive Newton-Euler
(rhino_gym.dynamics.inverse_dynamics) against each other, against PyBullet's
calculateInverseDynamics (urdf/planar2.urdf, DIRECT, fixed base, the file's
gravity; metres) and against roboticstoolbox-python's rne (the DHRobot of
to_roboticstoolbox(robot, units="m")). Agreement is the worst over states of
max|tau_a - tau_b| / max|tau_b| (targets <= 1e-9); speed is one numpy batch
against rne called state by state (target >= 100x), each the best of
interleaved passes.

Forward simulation: 2 s of free fall from both links level (q = 0, at rest)
in PyBullet under torque control at 1 kHz (velocity motors off with force 0,
then TORQUE_CONTROL with zero torque, no damping), against the model
integrated with RK4 at 0.1 ms: the joint angle error after 2 s (target <=
1e-3 rad). PyBullet integrates by semi-implicit Euler at its physics step,
so the run is repeated with physics substeps inside each 1 ms control period,
and the model is also stepped by semi-implicit Euler at 1 ms to show where
the gap comes from.

    python benchmarks/dynamics.py [--states 10000] [--fall-seconds 2.0]
"""
from __future__ import annotations

import argparse
import dataclasses
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pybullet as p

from _results import write_results
from rhino_gym.sim.torque_arm import INTERNAL_SUBSTEPS, TorqueArm
from rhino_gym.dynamics import (
    inverse_dynamics, mass_matrix, planar_forward_dynamics, planar_inverse_dynamics,
    planar_mass_matrix, simulate,
)
from rhino_gym.robots import load_robot

RESULTS = Path(__file__).parent / "results" / "dynamics.json"
URDF = Path(__file__).resolve().parents[1] / "urdf" / "planar2.urdf"
QDD_RANGE = 20.0  # rad/s^2
CONTROL_DT = 1e-3  # s: PyBullet's torque-control period (1 kHz)
RK4_DT = 1e-4  # s: the reference integration step
SUBSTEPS = (1, 2, 5, 10, 20, 50)  # physics substeps per 1 ms control period
RTB_PASSES = 3  # timed passes of rne over every state (the best is kept)


def rtb_model(robot):
    """roboticstoolbox-python's DHRobot of the arm with its dynamics, in metres."""
    try:
        from rhino_gym.kinematics import to_roboticstoolbox
        model = to_roboticstoolbox(robot, units="m")
        if all(link.m == l.mass for link, l in zip(model.links, robot.links)):
            return model
    except (TypeError, ImportError):
        pass
    import roboticstoolbox as rtb  # built here when the project's converter lacks dynamics
    links = [rtb.RevoluteDH(d=row.d / 100, a=row.a / 100, alpha=row.alpha, m=l.mass, r=l.com,
                            I=l.inertia, Jm=0.0, G=0.0, B=0.0, Tc=[0.0, 0.0])
             for row, l in zip(robot.dh, robot.links)]
    return rtb.DHRobot(links, name="planar2", gravity=np.asarray(robot.gravity))


def with_urdf_inertias(robot, path: Path = URDF):
    """The robot with the masses and inertias as the URDF writes them (its rounding), or None.

    A diagnostic: PyBullet reads the URDF's text, so model and PyBullet on the
    same numbers separate the algorithms' agreement from the file's rounding.
    Only for links whose URDF inertial frame is not rotated (as planar2's).
    """
    root = ET.parse(path).getroot()
    joints = [j for j in root.findall("joint") if j.get("type") in ("revolute", "prismatic")]
    links = {link.get("name"): link for link in root.findall("link")}
    out = []
    for joint, spec in zip(joints, robot.links):
        inertial = links[joint.find("child").get("link")].find("inertial")
        origin = inertial.find("origin")
        if origin is not None and any(float(x) != 0 for x in origin.get("rpy", "0 0 0").split()):
            return None
        tensor = inertial.find("inertia").attrib
        inertia = np.array([[float(tensor["ixx"]), float(tensor["ixy"]), float(tensor["ixz"])],
                            [float(tensor["ixy"]), float(tensor["iyy"]), float(tensor["iyz"])],
                            [float(tensor["ixz"]), float(tensor["iyz"]), float(tensor["izz"])]])
        mass = float(inertial.find("mass").get("value"))
        out.append(dataclasses.replace(spec, mass=mass, inertia=inertia))
    return dataclasses.replace(robot, links=tuple(out))


def random_states(robot, n: int, seed: int):
    rng = np.random.default_rng(seed)
    vmax = np.array([row.max_velocity for row in robot.dh])  # rad/s
    q = rng.uniform(-np.pi, np.pi, (n, 2))
    qd = rng.uniform(-vmax, vmax, (n, 2))
    qdd = rng.uniform(-QDD_RANGE, QDD_RANGE, (n, 2))
    return q, qd, qdd


def worst_relative(a: np.ndarray, b: np.ndarray) -> float:
    return float((np.abs(a - b).max(axis=-1) / np.abs(b).max(axis=-1)).max())


def _pybullet_arm(robot, substeps: int = 1):
    cid = p.connect(p.DIRECT)
    p.setGravity(*(float(g) for g in robot.gravity), physicsClientId=cid)  # m/s^2
    p.setTimeStep(CONTROL_DT, physicsClientId=cid)
    if substeps > 1:
        p.setPhysicsEngineParameter(numSubSteps=substeps, physicsClientId=cid)
    body = p.loadURDF(str(URDF), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE,
                      physicsClientId=cid)
    joints = [j for j in range(p.getNumJoints(body, physicsClientId=cid))
              if p.getJointInfo(body, j, physicsClientId=cid)[2] == p.JOINT_REVOLUTE]
    for link in range(-1, p.getNumJoints(body, physicsClientId=cid)):
        p.changeDynamics(body, link, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                         physicsClientId=cid)
    return cid, body, joints


def pybullet_inverse_dynamics(robot, q, qd, qdd) -> tuple[np.ndarray, float]:
    cid, body, _ = _pybullet_arm(robot)
    try:
        start = time.perf_counter()
        out = np.array([p.calculateInverseDynamics(body, list(a), list(b), list(c),
                                                   physicsClientId=cid)
                        for a, b, c in zip(q.tolist(), qd.tolist(), qdd.tolist())])
        return out, time.perf_counter() - start
    finally:
        p.disconnect(cid)


def pybullet_free_fall(robot, q0, seconds: float, substeps: int = 1) -> np.ndarray:
    """Joint angles after `seconds` of zero-torque control at 1 kHz, rad."""
    cid, body, joints = _pybullet_arm(robot, substeps)
    try:
        for joint, angle in zip(joints, q0):
            p.resetJointState(body, joint, float(angle), 0.0, physicsClientId=cid)
        # PyBullet starts every joint under velocity control with a holding force: off
        p.setJointMotorControlArray(body, joints, p.VELOCITY_CONTROL, forces=[0.0] * len(joints),
                                    physicsClientId=cid)
        for _ in range(int(round(seconds / CONTROL_DT))):
            p.setJointMotorControlArray(body, joints, p.TORQUE_CONTROL,
                                        forces=[0.0] * len(joints), physicsClientId=cid)
            p.stepSimulation(physicsClientId=cid)
        return np.array([s[0] for s in p.getJointStates(body, joints, physicsClientId=cid)])
    finally:
        p.disconnect(cid)


def semi_implicit_euler(robot, q0, seconds: float, dt: float) -> np.ndarray:
    """The model stepped as PyBullet steps: q' += dt q''(q, q'); q += dt q'."""
    q, qd = np.array(q0, dtype=float), np.zeros(2)
    for _ in range(int(round(seconds / dt))):
        qd = qd + dt * planar_forward_dynamics(robot, q, qd, np.zeros(2))
        q = q + dt * qd
    return q


def best_time(fn, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def run(states: int = 10_000, fall_seconds: float = 2.0, seed: int = 0, out: Path = RESULTS,
        repeats: int = 7, substeps: tuple[int, ...] = SUBSTEPS) -> dict:
    robot = load_robot("planar2")
    q, qd, qdd = random_states(robot, states, seed)

    closed = planar_inverse_dynamics(robot, q, qd, qdd)
    newton = inverse_dynamics(robot, q, qd, qdd)
    bullet, bullet_s = pybullet_inverse_dynamics(robot, q, qd, qdd)
    model = rtb_model(robot)
    toolbox = np.array([model.rne(a, b, c) for a, b, c in zip(q, qd, qdd)])
    # timings interleaved, best of each, so a busy spell of the machine hits all three alike
    closed_s = newton_s = rtb_s = np.inf
    for _ in range(RTB_PASSES):
        closed_s = min(closed_s, best_time(lambda: planar_inverse_dynamics(robot, q, qd, qdd),
                                           repeats))
        newton_s = min(newton_s, best_time(lambda: inverse_dynamics(robot, q, qd, qdd), repeats))
        rtb_s = min(rtb_s, best_time(lambda: [model.rne(a, b, c) for a, b, c in zip(q, qd, qdd)],
                                     1))
    d_gap = float(np.abs(mass_matrix(robot, q) - planar_mass_matrix(robot, q)).max())
    as_urdf = with_urdf_inertias(robot)
    urdf_numbers = (None if as_urdf is None else
                    worst_relative(inverse_dynamics(as_urdf, q, qd, qdd), bullet))
    izz_rounding = max(abs(a.inertia[2, 2] - b.inertia[2, 2]) / b.inertia[2, 2]
                       for a, b in zip(as_urdf.links, robot.links)) if as_urdf else None

    agreement = {
        "closed_form_vs_newton_euler": worst_relative(closed, newton),
        "closed_form_vs_pybullet": worst_relative(closed, bullet),
        "newton_euler_vs_pybullet": worst_relative(newton, bullet),
        "closed_form_vs_rtb_rne": worst_relative(closed, toolbox),
        "newton_euler_vs_rtb_rne": worst_relative(newton, toolbox),
    }
    per_state = {"closed_form_batch": closed_s / states, "newton_euler_batch": newton_s / states,
                 "pybullet_per_state": bullet_s / states, "rtb_rne_per_state": rtb_s / states}

    # free fall from both links level
    q0 = np.zeros(2)
    _, ref_q, _ = simulate(robot, q0, np.zeros(2), None, fall_seconds, RK4_DT, friction=None,
                           accel=planar_forward_dynamics)
    ref = ref_q[-1]
    _, ref_coarse, _ = simulate(robot, q0, np.zeros(2), None, fall_seconds, 10 * RK4_DT,
                                friction=None, accel=planar_forward_dynamics)
    _, rne_q, _ = simulate(robot, q0, np.zeros(2), None, fall_seconds, 10 * RK4_DT, friction=None)
    falls = {}
    for k in substeps:
        final = pybullet_free_fall(robot, q0, fall_seconds, k)
        falls[k] = {"physics_step_s": CONTROL_DT / k, "q_final_rad": final.tolist(),
                    "error_rad": float(np.abs(final - ref).max())}
    plain = falls[substeps[0]]["error_rad"] if substeps[0] == 1 else None
    met_at = [k for k in substeps if falls[k]["error_rad"] <= 1e-3]
    euler_gap = float(np.abs(semi_implicit_euler(robot, q0, fall_seconds, CONTROL_DT)
                             - np.array(falls[1]["q_final_rad"])).max()) if 1 in falls else None

    result = {
        "states": states,
        "state_ranges": {"q_rad": [-np.pi, np.pi],
                         "qd_rad_per_s": [-robot.dh[0].max_velocity, robot.dh[0].max_velocity],
                         "qdd_rad_per_s2": [-QDD_RANGE, QDD_RANGE]},
        "worst_relative_agreement": agreement,
        "worst_absolute_gap_N_m": {
            "closed_form_vs_pybullet": float(np.abs(closed - bullet).max()),
            "closed_form_vs_rtb_rne": float(np.abs(closed - toolbox).max()),
            "newton_euler_vs_closed_form": float(np.abs(newton - closed).max()),
        },
        "newton_euler_on_the_urdf_numbers_vs_pybullet": urdf_numbers,
        "urdf_izz_relative_rounding": izz_rounding,
        "mass_matrix_composite_vs_closed_form_kg_m2": d_gap,
        "seconds_per_state": per_state,
        "speedup_vs_rtb_rne": {"closed_form": rtb_s / closed_s, "newton_euler": rtb_s / newton_s},
        "free_fall": {
            "seconds": fall_seconds, "q0_rad": q0.tolist(), "control_rate_hz": 1 / CONTROL_DT,
            "reference": f"RK4 at {RK4_DT} s, closed form",
            "reference_q_final_rad": ref.tolist(),
            "rk4_step_check_rad": float(np.abs(ref_coarse[-1] - ref).max()),  # 1 ms vs 0.1 ms
            "rk4_newton_euler_vs_closed_form_rad": float(np.abs(rne_q[-1] - ref_coarse[-1]).max()),
            "pybullet_by_substeps": {str(k): v for k, v in falls.items()},
            "model_semi_implicit_euler_1ms_vs_pybullet_1ms_rad": euler_gap,
        },
    }
    arm = TorqueArm(robot)  # the arm Torque-v0 and the TORQUE checker run, as they run it
    try:
        arm.reset(q0)
        arm.step(np.zeros(2), fall_seconds)
        env_final = arm.state()[0]
    finally:
        arm.close()
    result["free_fall"]["torque_env_arm"] = {
        "internal_substeps_per_ms": INTERNAL_SUBSTEPS, "q_final_rad": env_final.tolist(),
        "error_rad": float(np.abs(env_final - ref).max())}
    result["targets_met"] = {
        "agreement_at_most_1e-9": {key: value <= 1e-9 for key, value in agreement.items()},
        "newton_euler_at_least_100x_rtb_rne": result["speedup_vs_rtb_rne"]["newton_euler"] >= 100,
        "closed_form_at_least_100x_rtb_rne": result["speedup_vs_rtb_rne"]["closed_form"] >= 100,
        "free_fall_error_at_most_1e-3_rad_torque_env_arm":
            result["free_fall"]["torque_env_arm"]["error_rad"] <= 1e-3,
        "free_fall_error_at_most_1e-3_rad_1khz_no_substeps":
            None if plain is None else plain <= 1e-3,
        "free_fall_error_at_most_1e-3_rad_fewest_substeps_tested": min(met_at) if met_at else None,
    }

    print(f"free fall, 2 s, the env's TorqueArm ({INTERNAL_SUBSTEPS} substeps a ms): error "
          f"{result['free_fall']['torque_env_arm']['error_rad']:.2e} rad (target <= 1e-3)")
    print(f"inverse dynamics at {states} random states (worst relative agreement, target <= 1e-9)")
    for key, value in agreement.items():
        print(f"  {key:34}{value:12.2e}")
    if urdf_numbers is not None:
        print(f"  {'newton_euler (URDF numbers) vs pybullet':34}{urdf_numbers:12.2e}   "
              f"(the URDF rounds I_zz by up to {izz_rounding:.1e})")
    print(f"  {'mass matrix: composite RNE vs closed form (kg m^2)':52}{d_gap:10.2e}")
    print(f"{'':24}{'us/state':>12}{'x rtb rne':>12}")
    for key, value in per_state.items():
        print(f"  {key:22}{value * 1e6:12.4f}{per_state['rtb_rne_per_state'] / value:12.1f}")
    print(f"free fall {fall_seconds} s from level, PyBullet 1 kHz torque control against RK4 "
          f"{RK4_DT} s (target <= 1e-3 rad)")
    print(f"  {'substeps':>10}{'physics step s':>16}{'error rad':>12}")
    for k, fall in falls.items():
        print(f"  {k:10d}{fall['physics_step_s']:16.2e}{fall['error_rad']:12.2e}")
    if euler_gap is not None:
        print(f"  the model by semi-implicit Euler at 1 ms vs PyBullet at 1 ms: "
              f"{euler_gap:.2e} rad")
    print(f"  RK4 1 ms vs 0.1 ms: {result['free_fall']['rk4_step_check_rad']:.2e} rad; "
          f"RK4 Newton-Euler vs closed form: "
          f"{result['free_fall']['rk4_newton_euler_vs_closed_form_rad']:.2e} rad")
    return write_results(result, out)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=10_000)
    parser.add_argument("--fall-seconds", type=float, default=2.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    return run(args.states, args.fall_seconds, args.seed, args.out)


if __name__ == "__main__":
    main()
