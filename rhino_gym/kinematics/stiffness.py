"""Stiffness and compliance (6.5): how far the tool tip gives way under a force.

The Mark III's servo is proportional: motor i drives tau_phi_i = k_i e_i, with
e_i its error in counts and k_i = motor.stiffness (N m per count), up to the
motor's torque limit (reached at motor.saturation_counts of error). In motor
angle that is tau_phi = K_phi e_phi with K_phi = diag(k_i / rad_per_count_i)
(N m/rad). Since phi = C q, virtual work gives joint torques tau_q = C^T tau_phi
and so the joint stiffness K_q = C^T K_phi C (N m/rad).

A force F (N, base coordinates) at the tool tip loads the joints with
tau_q = J^T F, J the position Jacobian in metres per rad, and the joints give
way by dq = K_q^-1 tau_q, the tip by dp = J dq: the tool compliance is
J K_q^-1 J^T (m/N; returned here in cm/N). Each motor's encoder moves by
dphi = C dq = K_phi^-1 C^-T J^T F, that is tau_phi_i / k_i counts. The law is
linear while every motor's error stays below its saturation_counts; gravity's
own load is not included (it is a constant offset that the servo's target
absorbs).

Units: N, N m, rad; the compliance in cm/N and deflections in cm or counts.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from rhino_gym.kinematics.differential import manipulator_jacobian
from rhino_gym.kinematics.forward import link_frames
from rhino_gym.robots import RobotSpec

M_PER_CM = 0.01


def _need_motors(robot: RobotSpec) -> None:
    if not robot.motors:
        raise ValueError(f"{robot.name} has no Mark III motors, so no servo stiffness")


def motor_stiffness(robot: RobotSpec) -> np.ndarray:
    """K_phi = diag(motor.stiffness_per_rad), N m per rad of motor angle, (n, n)."""
    _need_motors(robot)
    return np.diag([m.stiffness_per_rad for m in robot.motors])


def joint_stiffness(robot: RobotSpec) -> np.ndarray:
    """K_q = C^T K_phi C, N m per rad of joint angle, (n, n): symmetric positive definite.

    The chains couple the pitch joints, so K_q is not diagonal: the pitch motor
    C, say, resists q2, q3 and q4 together since phi4 = q2 + q3 + q4.
    """
    return robot.coupling.T @ motor_stiffness(robot) @ robot.coupling


def _position_jacobian_m(q: np.ndarray, robot: RobotSpec) -> np.ndarray:
    """The tool tip's position Jacobian in metres per rad, (..., 3, n)."""
    return manipulator_jacobian(q, robot)[..., :3, :] * M_PER_CM


def tool_compliance(q: np.ndarray, robot: RobotSpec) -> np.ndarray:
    """J K_q^-1 J^T of the tool tip, in cm per N, shape (..., 3, 3): dp (cm) = this @ F (N).

    J is taken in m/rad, so that J^T F is in N m and J K_q^-1 J^T in m/N,
    then converted to cm/N. Symmetric positive semidefinite; singular where
    the position Jacobian is (a force there meets no joint and moves nothing).
    """
    jac = _position_jacobian_m(q, robot)
    compliance_m = jac @ np.linalg.inv(joint_stiffness(robot)) @ np.swapaxes(jac, -1, -2)
    return compliance_m / M_PER_CM


def deflection(q: np.ndarray, force: np.ndarray, robot: RobotSpec) -> np.ndarray:
    """How far (cm, (..., 3)) a tool-tip force (N, base coordinates, (..., 3)) moves the tip."""
    return np.einsum("...ij,...j->...i", tool_compliance(q, robot), np.asarray(force, dtype=float))


def motor_torques(q: np.ndarray, force: np.ndarray, robot: RobotSpec) -> np.ndarray:
    """tau_phi = C^-T J^T F (N m, (..., n)): the load each motor feels from a tip force (N)."""
    jac = _position_jacobian_m(q, robot)
    tau_q = np.einsum("...kn,...k->...n", jac, np.asarray(force, dtype=float))
    return tau_q @ robot.coupling_inverse  # (C^-T tau_q)^T = tau_q^T C^-1


def deflection_counts(q: np.ndarray, force: np.ndarray, robot: RobotSpec) -> np.ndarray:
    """Encoder counts (float, (..., n)) each motor gives way under a tip force F (N):
    K_phi^-1 C^-T J^T F in counts, i.e. tau_phi_i / motor.stiffness_i. Linear while
    each stays within motor.saturation_counts."""
    _need_motors(robot)
    stiffness = np.array([m.stiffness for m in robot.motors])
    return motor_torques(q, force, robot) / stiffness


def compliance_ellipsoid(q: np.ndarray, robot: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    """(radii (..., 3), cm per N, ascending; axes (..., 3, 3), column k the unit axis of radius k).

    The ellipsoid is where a 1 N force in any direction can push the tip:
    {compliance @ F : |F| = 1}. Its semi-axes are the compliance's eigenvalues
    along its eigenvectors; a force along an axis moves the tip along it.
    """
    radii, axes = np.linalg.eigh(tool_compliance(q, robot))
    return np.maximum(radii, 0.0), axes


def draw_arm(ax, q: np.ndarray, robot: RobotSpec, color: str = "dimgray",
             label: str | None = None) -> np.ndarray:
    """Draw the arm's side view (r, z) with q1 taken as 0: table, base column, links, tool.

    Returns the points drawn, (n + 1, 2) in cm, the tool tip last. Needs matplotlib's axes.
    """
    q = np.array(q, dtype=float)
    q[0] = 0.0
    frames = link_frames(q, robot)
    points = np.vstack([[0.0, 0.0, 0.0], frames[:, :3, 3]])[:, [0, 2]]
    ax.axhline(0.0, color="saddlebrown", lw=2)
    ax.plot(points[:2, 0], points[:2, 1], color="dimgray", lw=7, solid_capstyle="butt")
    ax.plot(points[1:, 0], points[1:, 1], color=color, lw=3, marker="o", ms=4, label=label)
    ax.plot(*points[-1], marker="*", ms=9, color="black", zorder=5)
    return points


def plot_compliance_ellipsoids(robot: RobotSpec, poses: np.ndarray | None = None,
                               path: str | Path = "docs/compliance_ellipsoids.png",
                               force: float = 10.0, magnify: float = 5.0) -> Path:
    """Side view of the arm at a few poses with each pose's compliance ellipse (needs matplotlib).

    With q1 = 0 the arm's plane is x-z and the sideways axis y is a principal
    axis (the base motor alone resists it), so the ellipse drawn is the exact
    x-z section of the ellipsoid: where a push of `force` newtons in the plane
    moves the tip, drawn `magnify` times its size. The legend gives the
    semi-axes and the sideways give, unmagnified.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Ellipse

    poses = default_poses(robot) if poses is None else np.atleast_2d(np.asarray(poses, float))
    fig, ax = plt.subplots(figsize=(8.0, 6.4), dpi=120)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, q in enumerate(poses):
        q = np.array(q, dtype=float)
        q[0] = 0.0
        color = colors[k % len(colors)]
        compliance = tool_compliance(q, robot)
        plane = compliance[np.ix_([0, 2], [0, 2])]
        radii, axes = np.linalg.eigh(plane)
        label = (f"pose {k + 1}: {force * radii[1]:.2f} x {force * radii[0]:.2f} cm in the plane, "
                 f"{force * compliance[1, 1]:.2f} cm sideways")
        tip = draw_arm(ax, q, robot, color=color, label=label)[-1]
        angle = np.degrees(np.arctan2(axes[1, 1], axes[0, 1]))
        ax.add_patch(Ellipse(tip, 2 * magnify * force * radii[1], 2 * magnify * force * radii[0],
                             angle=angle, facecolor=color, alpha=0.3, edgecolor=color, lw=1.5,
                             zorder=4))
        ax.annotate(str(k + 1), tip, xytext=(6, 6), textcoords="offset points", fontsize=10,
                    color=color, weight="bold")
    ax.set_aspect("equal")
    ax.set_xlim(-12, 72)
    ax.set_ylim(-3, 78)
    ax.set_xlabel("horizontal distance from the base axis r (cm)")
    ax.set_ylabel("height z (cm)")
    ax.set_title(f"{robot.name}: where a {force:g} N push moves the tool tip "
                 f"(ellipses drawn {magnify:g}x)\nservo stiffness tau = k e, "
                 "tip compliance J K_q^-1 J^T", fontsize=10)
    ax.legend(loc="upper right", fontsize=8, title=f"deflection under {force:g} N",
              title_fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path


def default_poses(robot: RobotSpec) -> np.ndarray:
    """Four poses for the picture (rad), within the motor limits: soft home, reaching out
    low with the tool down, reaching up, and tucked in over the base."""
    return np.array([
        robot.q_home,
        [0.0, -0.36, 0.3, 0.06, 0.0],
        [0.0, -1.3, 0.6, -0.4, 0.0],
        [0.0, -1.9, 2.0, 0.6, 0.0],
    ])


if __name__ == "__main__":
    import argparse

    from rhino_gym.robots import load_robot

    parser = argparse.ArgumentParser(description="Draw the Rhino's compliance ellipses.")
    parser.add_argument("--plot", type=Path, default=Path("docs/compliance_ellipsoids.png"))
    print(plot_compliance_ellipsoids(load_robot(), path=parser.parse_args().plot))
