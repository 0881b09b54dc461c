"""The manipulator Jacobian against roboticstoolbox-python's jacob0, on the same configurations.

Configurations are uniform within the Rhino's motor limits
(rhino_gym.kinematics.random_configurations). Ours is one closed-form numpy
call on the whole batch (the best of a few timed passes); jacob0 of the
exported DHRobot (to_roboticstoolbox) runs configuration by configuration,
as a user would call it. Figures: the largest absolute difference over every
entry of every Jacobian (cm/rad and rad/rad), the two times, and their ratio.
Targets: difference <= 1e-9, ours at least 100x faster.

jacob0 is timed on every configuration unless --rtb-sample is given, in
which case it is timed on that many and the time scaled to the full count
(the output says so); the differences are always taken over all of them.

    python benchmarks/jacobian.py [--configs 10000] [--rtb-sample N]
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from _results import write_results
from rhino_gym.kinematics import manipulator_jacobian, random_configurations, to_roboticstoolbox
from rhino_gym.robots import load_robot

RESULTS = Path(__file__).parent / "results" / "jacobian.json"
PASSES = 5  # timed passes of our batch call (the best is kept)


def run(configs: int = 10_000, rtb_sample: int | None = None, seed: int = 0,
        out: Path = RESULTS) -> dict:
    robot = load_robot()
    q = random_configurations(robot, np.random.default_rng(seed), configs)
    model = to_roboticstoolbox(robot)

    ours_seconds = np.inf
    for _ in range(PASSES):
        start = time.perf_counter()
        ours = manipulator_jacobian(q, robot)
        ours_seconds = min(ours_seconds, time.perf_counter() - start)

    timed = configs if rtb_sample is None else min(rtb_sample, configs)
    start = time.perf_counter()
    theirs_timed = [model.jacob0(row) for row in q[:timed]]
    rtb_timed_seconds = time.perf_counter() - start
    theirs = np.array(theirs_timed + [model.jacob0(row) for row in q[timed:]])
    rtb_seconds = rtb_timed_seconds * configs / timed

    difference = float(np.abs(ours - theirs).max())
    ratio = rtb_seconds / ours_seconds
    result = {
        "configurations": configs,
        "max_abs_difference": difference,
        "ours": {"seconds": ours_seconds, "jacobians_per_second": configs / ours_seconds,
                 "how": f"one batch call on all {configs}, best of {PASSES} passes"},
        "jacob0": {"seconds": rtb_seconds, "jacobians_per_second": configs / rtb_seconds,
                   "timed_configurations": timed, "scaled": timed != configs,
                   "how": (f"a loop of jacob0 calls on all {configs}" if timed == configs else
                           f"a loop of jacob0 calls on {timed}, time scaled to {configs}")},
        "speed_ratio": ratio,
    }
    result["targets_met"] = {"difference_at_most_1e-9": difference <= 1e-9,
                             "at_least_100x_jacob0": ratio >= 100}
    print(f"{configs} configurations within the motor limits")
    print(f"max |ours - jacob0| = {difference:.2e} (target <= 1e-9)")
    print(f"ours:   {ours_seconds * 1e3:9.2f} ms  ({result['ours']['how']})")
    print(f"jacob0: {rtb_seconds * 1e3:9.2f} ms  ({result['jacob0']['how']})")
    print(f"ours is {ratio:,.0f}x jacob0 (target >= 100x)")
    return write_results(result, out)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", type=int, default=10_000)
    parser.add_argument("--rtb-sample", type=int, default=None)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    return run(args.configs, args.rtb_sample, args.seed, args.out)


if __name__ == "__main__":
    main()
