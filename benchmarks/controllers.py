"""The TORQUE reference controllers on the planar arm: settling time, overshoot, steady-state and
tracking error over many hidden cases, as the TORQUE checker measures them.

    python benchmarks/controllers.py [--cases 50] [--out benchmarks/results/controllers.json]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from _results import write_results
from rhino_gym.grading.report import load_submission
from rhino_gym.projects.torque import checker
from rhino_gym.sim import TorqueArm
from rhino_gym.trajectory import quintic

RESULTS = Path(__file__).parent / "results" / "controllers.json"
REFERENCE = Path(__file__).resolve().parents[1] / "projects" / "torque" / "reference" / "solution.py"


def run(cases: int = 50, out: Path = RESULTS, seed: int = 0) -> dict:
    solution = load_submission(REFERENCE)
    arm = TorqueArm("planar2")
    rng = np.random.default_rng(seed)
    pairs = checker.cases(rng, cases)
    result: dict = {"cases": cases}
    try:
        for name in ("pid", "pd_gravity"):
            figures = []
            for start, goal in pairs:
                solution.start(name)
                loop = checker.closed_loop(arm, getattr(solution, name), start,
                                           checker.REGULATE_TIME, lambda t, g=goal: (g,))
                figures.append(checker.regulation_figures(loop, start, goal) + (loop.over_limit,))
            figures = np.array(figures)
            settle_max, overshoot_max, steady_max = checker.TARGETS[name]
            result[name] = {
                "settling_time_s": {"median": float(np.median(figures[:, 0])),
                                    "worst": float(figures[:, 0].max()), "target": settle_max},
                "overshoot_percent": {"median": float(np.median(figures[:, 1])),
                                      "worst": float(figures[:, 1].max()), "target": overshoot_max},
                "steady_state_error_rad": {"median": float(np.median(figures[:, 2])),
                                           "worst": float(figures[:, 2].max()), "target": steady_max},
                "largest_torque_share_of_limit": float(figures[:, 3].max()),
            }
        worst = []
        for start, goal in pairs:
            path = quintic(start, goal, checker.TRACK_DURATION)
            loop = checker.closed_loop(arm, solution.computed_torque, start, checker.TRACK_TIME,
                                       lambda t: (path.position(t), path.velocity(t),
                                                  path.acceleration(t)))
            worst.append(float(np.abs(np.array(loop.q) - np.array(loop.reference)).max()))
        result["computed_torque"] = {"tracking_error_rad": {"median": float(np.median(worst)),
                                                            "worst": float(max(worst)),
                                                            "target": checker.TRACK_BAND}}
    finally:
        arm.close()
    print(f"{'controller':18}{'settling s (med / worst)':>28}{'overshoot % (med / worst)':>28}"
          f"{'error rad (med / worst)':>28}")
    for name in ("pid", "pd_gravity"):
        r = result[name]
        print(f"{name:18}{r['settling_time_s']['median']:>16.2f} / {r['settling_time_s']['worst']:<9.2f}"
              f"{r['overshoot_percent']['median']:>16.1f} / {r['overshoot_percent']['worst']:<9.1f}"
              f"{r['steady_state_error_rad']['median']:>16.5f} / "
              f"{r['steady_state_error_rad']['worst']:<9.5f}")
    r = result["computed_torque"]["tracking_error_rad"]
    print(f"{'computed_torque':18}{'':>56}{r['median']:>16.5f} / {r['worst']:<9.5f}")
    return write_results(result, out)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=50)
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    return run(args.cases, args.out)


if __name__ == "__main__":
    main()
