"""roboticstoolbox-python interoperability (the `rtb` extra): cross-check with fkine, ikine_LM, jacob0."""
from __future__ import annotations

from rhino_gym.robots import RobotSpec, load_robot


def to_roboticstoolbox(robot: RobotSpec | str = "rhino_xr3"):
    """A roboticstoolbox DHRobot of the same DH table, in cm and radians.

    Joint limits are left off: the Rhino's limits are on the motor angles C q,
    which a box on each q cannot express (check them with
    rhino_gym.kinematics.inverse_kinematics instead).
    """
    try:
        import roboticstoolbox as rtb
    except ImportError as exc:  # pragma: no cover - exercised only without the extra
        raise ImportError("to_roboticstoolbox() needs roboticstoolbox-python: "
                          "pip install 'rhino-gym[rtb]'") from exc
    spec = load_robot(robot) if isinstance(robot, str) else robot
    links = [rtb.RevoluteDH(d=row.d, a=row.a, alpha=row.alpha) for row in spec.dh]
    return rtb.DHRobot(links, name=spec.name.replace(" ", "_"), manufacturer="Rhino Robots")
