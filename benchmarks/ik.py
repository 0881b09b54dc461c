"""Closed-form inverse kinematics against roboticstoolbox-python's ikine_LM, on the same targets.

Targets are tool poses of random configurations within the motor limits (tool
tip in front of the base, off the singularities). The closed form runs as one
numpy batch; ikine_LM (the numerical solver a user would pick instead) runs
target by target. Figures: solutions per second, worst round-trip position
error (forward kinematics of the solution against the target), targets solved.
Targets: at least 1,000x ikine_LM's rate, worst error below 1e-6 cm, every
reachable target solved.

    python benchmarks/ik.py [--targets 100000] [--lm-targets 300]
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from _results import write_results
from rhino_gym.kinematics import (
    Status, inverse_kinematics_batch, joint_to_motor, motor_limit_box, random_configurations,
    to_roboticstoolbox, tool_configuration, tool_pose,
)
from rhino_gym.robots import load_robot

RESULTS = Path(__file__).parent / "results" / "ik.json"


def reachable_configurations(robot, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    low, high = motor_limit_box(robot)
    out = np.empty((0, 5))
    while len(out) < n:
        q = np.angle(np.exp(1j * random_configurations(robot, rng, 2 * n)))
        w = tool_configuration(q, robot)
        phi = joint_to_motor(q, robot)
        keep = (q[:, 2] > 1e-3) & np.all((phi >= low) & (phi <= high), axis=1)
        keep &= np.abs(np.angle(np.exp(1j * (np.arctan2(w[:, 1], w[:, 0]) - q[:, 0])))) < 1e-6
        out = np.vstack([out, q[keep]])
    return out[:n]


def run(targets: int = 100_000, lm_targets: int = 300, seed: int = 0, out: Path = RESULTS) -> dict:
    robot = load_robot()
    q_true = reachable_configurations(robot, targets, seed)
    w = tool_configuration(q_true, robot)

    start = time.perf_counter()
    q, status = inverse_kinematics_batch(w, robot, "up")
    closed_seconds = time.perf_counter() - start
    solved = status == Status.OK
    error = np.linalg.norm(tool_configuration(q, robot)[:, :3] - w[:, :3], axis=1)

    rtb_robot = to_roboticstoolbox(robot)
    poses = tool_pose(q_true[:lm_targets], robot)
    lm_errors, lm_solved = [], 0
    start = time.perf_counter()
    solutions = [rtb_robot.ikine_LM(pose, q0=robot.q_home, mask=[1, 1, 1, 1, 1, 0])
                 for pose in poses]
    lm_seconds = time.perf_counter() - start
    for pose, solution in zip(poses, solutions):
        if solution.success:
            lm_solved += 1
            lm_errors.append(np.linalg.norm(tool_pose(solution.q, robot)[:3, 3] - pose[:3, 3]))
    # the closed form on exactly ikine_LM's targets too, for a like-for-like error figure
    same_q, same_status = inverse_kinematics_batch(w[:lm_targets], robot, "up")
    same_error = np.linalg.norm(tool_configuration(same_q, robot)[:, :3] - w[:lm_targets, :3], axis=1)

    closed_rate = targets / closed_seconds
    lm_rate = lm_targets / lm_seconds
    result = {
        "targets": targets,
        "closed_form": {"solutions_per_second": closed_rate, "solved": int(solved.sum()),
                        "worst_position_error_cm": float(error[solved].max()),
                        "worst_position_error_cm_on_lm_targets": float(same_error.max()),
                        "solved_of_lm_targets": int((same_status == Status.OK).sum())},
        "ikine_LM": {"targets": lm_targets, "solutions_per_second": lm_rate, "solved": lm_solved,
                     "worst_position_error_cm": float(max(lm_errors)) if lm_errors else None},
        "speedup": closed_rate / lm_rate,
    }
    result["targets_met"] = {
        "at_least_1000x_ikine_LM": result["speedup"] >= 1000,
        "worst_error_below_1e-6_cm": result["closed_form"]["worst_position_error_cm"] < 1e-6,
        "every_reachable_target_solved": int(solved.sum()) == targets,
    }
    print(f"{'':22}{'solutions/s':>14}{'solved':>16}{'worst error (cm)':>20}")
    print(f"{'closed form (batch)':22}{closed_rate:14.0f}{f'{solved.sum()}/{targets}':>16}"
          f"{result['closed_form']['worst_position_error_cm']:20.2e}")
    lm_worst = result["ikine_LM"]["worst_position_error_cm"]
    print(f"{'ikine_LM':22}{lm_rate:14.0f}{f'{lm_solved}/{lm_targets}':>16}"
          f"{lm_worst if lm_worst is None else format(lm_worst, '20.2e')}")
    print(f"closed form is {result['speedup']:,.0f}x ikine_LM (target >= 1,000x)")
    return write_results(result, out)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=100_000)
    parser.add_argument("--lm-targets", type=int, default=300)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    return run(args.targets, args.lm_targets, args.seed, args.out)


if __name__ == "__main__":
    main()
