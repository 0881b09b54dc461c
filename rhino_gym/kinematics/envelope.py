"""The work envelope: which tool-tip positions the arm reaches, and a picture of its vertical section."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from rhino_gym.kinematics.forward import tool_pose
from rhino_gym.kinematics.sampling import random_configurations
from rhino_gym.robots import RobotSpec


def envelope_section(robot: RobotSpec, samples: int = 200_000, seed: int = 0) -> np.ndarray:
    """Tool-tip points (r, z) in cm of random configurations within the motor limits, q1 = 0.

    The section through the base axis: r is the horizontal distance from the
    base axis (negative behind it), z the height above the table.
    """
    q = random_configurations(robot, np.random.default_rng(seed), samples)
    q[:, 0] = 0.0
    tips = tool_pose(q, robot)[:, :3, 3]
    return np.stack([tips[:, 0], tips[:, 2]], axis=-1)


def plot_envelope(robot: RobotSpec, path: str | Path, samples: int = 200_000) -> Path:
    """Draw the vertical section of the work envelope to a PNG (needs matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    points = envelope_section(robot, samples)
    fig, ax = plt.subplots(figsize=(6.4, 5.2), dpi=110)
    ax.hexbin(points[:, 0], points[:, 1], gridsize=90, bins="log", cmap="Oranges", mincnt=1)
    ax.axhline(0.0, color="saddlebrown", lw=2, label="table top")
    ax.plot([0, 0], [0, robot.dh[0].d], color="dimgray", lw=6, label="base column")
    ax.set_xlabel("horizontal distance from the base axis r (cm)")
    ax.set_ylabel("height z (cm)")
    ax.set_title(f"{robot.name}: vertical section of the work envelope (tool tip)")
    ax.set_aspect("equal")
    ax.legend(loc="lower left")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


if __name__ == "__main__":
    from rhino_gym.robots import load_robot

    print(plot_envelope(load_robot(), "docs/envelope.png"))
