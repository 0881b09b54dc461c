"""INVKIN reference solution: the book's closed form, counts from it, and a program that drives there."""
from __future__ import annotations


import numpy as np

from rhino_gym.envs.line import Line, drive_counts
from rhino_gym.kinematics import Unreachable, inverse_kinematics, joint_to_counts
from rhino_gym.robots import load_robot

ROBOT = load_robot()


def w_to_joints(w) -> np.ndarray | None:
    try:
        return inverse_kinematics(np.asarray(w, dtype=float), ROBOT)
    except Unreachable:
        return None


def go_to(line: Line, w) -> bool:
    q = w_to_joints(w)
    if q is None:
        return False
    counts = joint_to_counts(q, ROBOT)
    return drive_counts(line, {m.channel: int(n) for m, n in zip(ROBOT.motors, counts)})


def read_targets(arguments: list[str]) -> list[np.ndarray]:
    """Targets from a file (one w per line, six numbers) or from argv (six numbers each)."""
    if len(arguments) == 1 and not arguments[0].replace(".", "").replace("-", "").isdigit():
        lines = open(arguments[0]).read().splitlines()
        return [np.array([float(v) for v in line.replace(",", " ").split()]) for line in lines
                if line.strip() and not line.startswith("#")]
    numbers = [float(v) for v in arguments]
    if len(numbers) % 6:
        raise SystemExit("give targets as groups of six numbers: x y z w4 w5 w6")
    return [np.array(numbers[i:i + 6]) for i in range(0, len(numbers), 6)]


def main(argv: list[str]) -> int:
    """python solution.py PORT (targets.txt | w1 .. w6 [w1 .. w6 ...]): visit each target from
    hard home in turn (back home between), saying which were reached and which refused."""
    from rhino_gym.client import RhinoClient

    port, targets = argv[0], read_targets(argv[1:])
    with RhinoClient(port) as rhino:
        for w in targets:
            reached = go_to(rhino, w)
            print(f"{'reached' if reached else 'refused'} {' '.join(f'{v:g}' for v in w)}")
            if reached:  # back to hard home for the next target
                q = w_to_joints(w)
                back = -joint_to_counts(q, ROBOT)
                drive_counts(rhino, {m.channel: int(n) for m, n in zip(ROBOT.motors, back)})
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main(sys.argv[1:]))
