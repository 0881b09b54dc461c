"""The Rhino's chain in closed form, for the planners' inner loops (tip, approach, sigma_min).

A straight-line plan evaluates forward kinematics and the smallest singular
value of the task Jacobian at thousands of points. The general versions
(rhino_gym.kinematics: a product of DH matrices; an SVD) are right for any
DH table but, batched over that many points, spend microseconds a point on
4x4 products and LAPACK's small-matrix overhead. The Rhino's chain (a base
joint, three parallel pitch joints, a roll joint whose axis passes through
the tip) has short closed forms, the book's forward solution:

    rho = a2 c2 + a3 c23 + a4 c234 - d5 s234          (the tip's reach, signed)
    p   = (rho c1, rho s1, d1 - a2 s2 - a3 s23 - a4 s234 - d5 c234)
    r3  = (-s234 c1, -s234 s1, -c234)

and its task Jacobian (rhino_gym.kinematics.differential.task_jacobian,
angular rows times the characteristic length l) splits into two blocks once
the velocity is taken in the arm's own frame (a rotation, which leaves the
singular values alone): the sideways velocity and the roll rate depend only
on q1 and q5, [[rho, 0], [-l c234, l]]; the in-plane velocity and the pitch
rate only on q2..q4, a 3x3 block P. So sigma_min is the smaller of the 2x2's
(closed form) and the 3x3's (the eigenvalues of P P^T by the trigonometric
method, the smallest recovered as |det P|^2 over the other two, which keeps
it accurate near zero).

`RhinoChain.of(robot)` returns None for a DH table without that shape (and
checks itself against tool_pose and smallest_singular_value), so callers
fall back on the general functions. Units: cm, rad.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rhino_gym.kinematics.differential import characteristic_length, smallest_singular_value
from rhino_gym.kinematics.forward import tool_pose
from rhino_gym.robots import RobotSpec

_SHAPE_ALPHA = (-np.pi / 2, 0.0, 0.0, -np.pi / 2, 0.0)
_CHECK_TOL = 1e-9  # cm, cm/rad: the closed forms must agree with the general ones this well


@dataclass(frozen=True)
class RhinoChain:
    d1: float  # cm
    a2: float
    a3: float
    a4: float
    d5: float
    length: float  # cm: the characteristic length that scales the angular rows

    @classmethod
    def of(cls, robot: RobotSpec) -> "RhinoChain | None":
        """The closed forms for this robot, or None if its DH table is not Rhino-shaped."""
        dh = robot.dh
        if len(dh) != 5 or robot.prismatic.any():
            return None
        if not np.allclose([row.alpha for row in dh], _SHAPE_ALPHA, atol=1e-12):
            return None
        if any(abs(v) > 1e-12 for v in (dh[0].a, dh[1].d, dh[2].d, dh[3].d, dh[4].a)):
            return None
        chain = cls(dh[0].d, dh[1].a, dh[2].a, dh[3].a, dh[4].d, characteristic_length(robot))
        q = robot.q_home + np.random.default_rng(0).uniform(-1.5, 1.5, (16, 5))
        tip, approach = chain.tip_and_approach(q)
        pose = tool_pose(q, robot)
        if (np.abs(tip - pose[:, :3, 3]).max() > _CHECK_TOL
                or np.abs(chain.tip(q) - pose[:, :3, 3]).max() > _CHECK_TOL
                or np.abs(approach - pose[:, :3, 2]).max() > _CHECK_TOL
                or np.abs(chain.smallest_singular_value(q)
                          - smallest_singular_value(q, robot)).max() > _CHECK_TOL):
            return None
        return chain

    def _angles(self, q: np.ndarray):
        q = np.asarray(q, dtype=float)
        q1, q2, q23 = q[..., 0], q[..., 1], q[..., 1] + q[..., 2]
        q234 = q23 + q[..., 3]
        return (np.cos(q1), np.sin(q1), np.cos(q2), np.sin(q2), np.cos(q23), np.sin(q23),
                np.cos(q234), np.sin(q234))

    def tip_and_approach(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The tool tip p (cm) and approach vector r3 (unit), each (..., 3), for q (..., 5)."""
        c1, s1, c2, s2, c23, s23, c234, s234 = self._angles(q)
        rho = self.a2 * c2 + self.a3 * c23 + self.a4 * c234 - self.d5 * s234
        z = self.d1 - self.a2 * s2 - self.a3 * s23 - self.a4 * s234 - self.d5 * c234
        tip = np.stack([rho * c1, rho * s1, z], axis=-1)
        approach = np.stack([-s234 * c1, -s234 * s1, -c234], axis=-1)
        return tip, approach

    def tip(self, q: np.ndarray) -> np.ndarray:
        """The tool tip p (cm, (..., 3)) alone."""
        q = np.asarray(q, dtype=float)
        q2, q23 = q[..., 1], q[..., 1] + q[..., 2]
        q234 = q23 + q[..., 3]
        c234, s234 = np.cos(q234), np.sin(q234)
        rho = self.a2 * np.cos(q2) + self.a3 * np.cos(q23) + self.a4 * c234 - self.d5 * s234
        z = self.d1 - self.a2 * np.sin(q2) - self.a3 * np.sin(q23) - self.a4 * s234 - self.d5 * c234
        return np.stack([rho * np.cos(q[..., 0]), rho * np.sin(q[..., 0]), z], axis=-1)

    def smallest_singular_value(self, q: np.ndarray) -> np.ndarray:
        """sigma_min (cm/rad) of the task Jacobian with angular rows times the characteristic
        length, as rhino_gym.kinematics.smallest_singular_value, shape (...)."""
        c1, s1, c2, s2, c23, s23, c234, s234 = self._angles(q)
        length = self.length
        rho = self.a2 * c2 + self.a3 * c23 + self.a4 * c234 - self.d5 * s234
        # the 2x2 block [[rho, 0], [-l c234, l]]: sigma_min = |det| / sigma_max
        total = rho**2 + (length * c234) ** 2 + length**2
        det2 = np.abs(rho * length)
        big = np.sqrt(0.5 * (total + np.sqrt(np.maximum(total**2 - 4 * det2**2, 0.0))))
        sigma2 = np.where(big > 0, det2 / np.where(big > 0, big, 1.0), 0.0)
        # the 3x3 block: d rho / dq_j, d z / dq_j (j = 2, 3, 4) and l (1, 1, 1)
        r4 = -self.a4 * s234 - self.d5 * c234
        z4 = -self.a4 * c234 + self.d5 * s234
        r3, z3 = r4 - self.a3 * s23, z4 - self.a3 * c23
        r2, z2 = r3 - self.a2 * s2, z3 - self.a2 * c2
        rows = np.stack([np.stack([r2, r3, r4], -1), np.stack([z2, z3, z4], -1),
                         np.broadcast_to(length, r2.shape + (3,))], axis=-2)
        return np.minimum(sigma2, _smallest_singular_value_3x3(rows))


def _smallest_singular_value_3x3(m: np.ndarray) -> np.ndarray:
    """sigma_min of 3x3 matrices (..., 3, 3) without LAPACK: the eigenvalues of G = M M^T by the
    trigonometric method, then sigma_min^2 = det(M)^2 / (lambda_max lambda_mid)."""
    g = np.einsum("...ik,...jk->...ij", m, m)
    det = (m[..., 0, 0] * (m[..., 1, 1] * m[..., 2, 2] - m[..., 1, 2] * m[..., 2, 1])
           - m[..., 0, 1] * (m[..., 1, 0] * m[..., 2, 2] - m[..., 1, 2] * m[..., 2, 0])
           + m[..., 0, 2] * (m[..., 1, 0] * m[..., 2, 1] - m[..., 1, 1] * m[..., 2, 0]))
    off = g[..., 0, 1] ** 2 + g[..., 0, 2] ** 2 + g[..., 1, 2] ** 2
    mean = (g[..., 0, 0] + g[..., 1, 1] + g[..., 2, 2]) / 3
    spread = np.sqrt(((g[..., 0, 0] - mean) ** 2 + (g[..., 1, 1] - mean) ** 2
                      + (g[..., 2, 2] - mean) ** 2 + 2 * off) / 6)
    safe = np.where(spread > 0, spread, 1.0)
    b = (g - mean[..., None, None] * np.eye(3)) / safe[..., None, None]
    half_det = 0.5 * (b[..., 0, 0] * (b[..., 1, 1] * b[..., 2, 2] - b[..., 1, 2] ** 2)
                      - b[..., 0, 1] * (b[..., 0, 1] * b[..., 2, 2] - b[..., 1, 2] * b[..., 0, 2])
                      + b[..., 0, 2] * (b[..., 0, 1] * b[..., 1, 2] - b[..., 1, 1] * b[..., 0, 2]))
    angle = np.arccos(np.clip(half_det, -1.0, 1.0)) / 3
    largest = mean + 2 * spread * np.cos(angle)
    smallest = mean + 2 * spread * np.cos(angle + 2 * np.pi / 3)
    middle = 3 * mean - largest - smallest
    product = largest * middle
    sigma = np.abs(det) / np.sqrt(np.where(product > 0, product, 1.0))
    return np.where(spread > 0, np.where(product > 0, sigma, 0.0), np.sqrt(np.maximum(mean, 0)))
