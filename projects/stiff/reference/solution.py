"""STIFF reference solution: joint stiffness, tool compliance and deflection written out as a
student would. It imports nothing of rhino-gym's kinematics (a graded submission cannot): the
robot file's numbers are copied in."""
from __future__ import annotations

import numpy as np

# rhino_gym/robots/rhino_xr3.toml: DH table (cm, rad), coupling, counts, servo stiffness
D = np.array([26.04, 0.0, 0.0, 0.0, 16.83])
A = np.array([0.0, 22.86, 22.86, 0.95, 0.0])
ALPHA = np.radians([-90.0, 0.0, 0.0, -90.0, 0.0])
C = np.array([[1, 0, 0, 0, 0], [0, 1, 0, 0, 0], [0, 1, 1, 0, 0], [0, 1, 1, 1, 0],
              [0, 0, 0, 0, 1]], dtype=float)
DEG_PER_COUNT = np.array([0.2269, 0.1135, 0.1135, 0.1135, 0.3125])
STIFFNESS_PER_COUNT = np.array([0.2, 0.4, 0.25, 0.1, 0.05])  # N m per count, F E D C B
K_MOTOR = np.diag(STIFFNESS_PER_COUNT / np.radians(DEG_PER_COUNT))  # N m per rad of motor angle


def _frames(q):
    """Base to frame i transforms, i = 0..5."""
    frames = [np.eye(4)]
    for theta, d, a, alpha in zip(q, D, A, ALPHA):
        ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
        link = np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                         [0, sa, ca, d], [0, 0, 0, 1]])
        frames.append(frames[-1] @ link)
    return frames


def position_jacobian(q):
    """dp/dq of the tool tip, metres per radian: column i is z_(i-1) x (p - o_(i-1))."""
    frames = _frames(np.asarray(q, dtype=float))
    tip = frames[-1][:3, 3]
    columns = [np.cross(f[:3, 2], tip - f[:3, 3]) for f in frames[:-1]]
    return np.array(columns).T / 100.0


def joint_stiffness():
    """K_q = C^T K_phi C: the motors' stiffness seen at the joints (tau_q = C^T tau_phi)."""
    return C.T @ K_MOTOR @ C


def tool_compliance(q):
    """J K_q^-1 J^T in cm per newton: the tip's deflection per unit force."""
    J = position_jacobian(q)
    return 100.0 * J @ np.linalg.solve(joint_stiffness(), J.T)


def deflection(q, force):
    """The tip's deflection (cm) under a tool-tip force (N, base frame)."""
    return tool_compliance(q) @ np.asarray(force, dtype=float)


def motor_deflection(q, force):
    """Counts each motor (F, E, D, C, B) yields: K_phi^-1 C^-T J^T F, in counts."""
    motor_torque = np.linalg.solve(C.T, position_jacobian(q).T @ np.asarray(force, dtype=float))
    return motor_torque / STIFFNESS_PER_COUNT
