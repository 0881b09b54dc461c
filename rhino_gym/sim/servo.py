"""The servo loop: each physics substep turns error counters into motor motion.

Per substep: read the joints, form motor angles phi = C q, turn them into
encoder counts, tell the controller how far each encoder moved (which updates
its error counters), read back the drive, and command each motor's speed:
full speed while the error is large, slowing linearly inside `slow_band`
counts, zero at a mechanical stop. Joint speeds follow from q' = C^-1 phi'.
A joint pushed by an outside force moves its encoder, so its error grows and
the drive pushes back. This is the hot path: plain Python floats, no numpy.
"""
from __future__ import annotations

import pybullet as p

from rhino_gym.controller import CHANNELS, MarkIII
from rhino_gym.kinematics.coupling import round_count
from rhino_gym.sim.world import CM, World


def _sparse(matrix) -> list[list[tuple[int, float]]]:
    return [[(k, float(v)) for k, v in enumerate(row) if v != 0] for row in matrix]


class ServoLoop:
    """Couples one World and one MarkIII, one physics substep at a time."""

    def __init__(self, world: World, controller: MarkIII) -> None:
        robot = world.robot
        self.world = world
        self.controller = controller
        self.dt = world.time_step
        self._phi_rows = _sparse(robot.coupling)
        self._q_rows = _sparse(robot.coupling_inverse)
        self._arm = [(CHANNELS.index(m.channel), robot.phi_home[m.axis - 1], 1.0 / m.rad_per_count,
                      m.max_speed, m.limits[0], m.limits[1], m.max_torque, m.switch_window)
                     for m in robot.motors]
        grip = robot.gripper
        self._grip = None
        if grip is not None:
            self._grip = (CHANNELS.index(grip.channel), 1.0 / (grip.cm_per_count * CM),
                          grip.max_speed * CM, grip.max_force, grip.switch_window)
        self.band = float(robot.servo.slow_band)
        self.joints = world.arm_joints + world.finger_joints
        self.forces = [m.max_torque for m in robot.motors] + (
            [grip.max_force] * 2 if grip else [])
        self.counts = [0] * 8  # encoder counts from hard home, by channel
        self._velocities: list[float] | None = None
        self.pushes: list[tuple[str, tuple[float, float, float]]] = []
        self.sync()

    def sync(self) -> None:
        """Re-read the encoders without reporting motion (after a teleport or reset)."""
        self.counts = self._read_counts(self.world.joint_positions())
        self._velocities = None
        self._update_switches()

    def _read_counts(self, positions: list[float]) -> list[int]:
        counts = [0] * 8
        q = positions[:5]
        for row, (channel, home, inv, *_rest) in zip(self._phi_rows, self._arm):
            phi = sum(v * q[k] for k, v in row)
            counts[channel] = round_count((phi - home) * inv)
        if self._grip is not None:
            counts[self._grip[0]] = round_count((positions[5] + positions[6]) * 0.5 * self._grip[1])
        return counts

    def _update_switches(self) -> None:
        closed = self.controller.switch_closed
        for channel, *_mid, window in self._arm:
            closed[channel] = window[0] <= self.counts[channel] <= window[1]
        if self._grip is not None:
            channel, window = self._grip[0], self._grip[4]
            closed[channel] = window[0] <= self.counts[channel] <= window[1]

    def substep(self) -> None:
        """One physics substep of the servo loop."""
        world, controller, band = self.world, self.controller, self.band
        positions = world.joint_positions()
        counts = self._read_counts(positions)
        deltas = [new - old for new, old in zip(counts, self.counts)]
        self.counts = counts
        controller.process(self.dt, deltas)
        self._update_switches()
        drive = controller.drive()
        q = positions[:5]
        phi_rate = []
        for row, (channel, _home, _inv, vmax, low, high, *_rest) in zip(self._phi_rows, self._arm):
            error = drive[channel]
            rate = 0.0
            if error:
                rate = vmax * max(-1.0, min(1.0, error / band))
                phi = sum(v * q[k] for k, v in row)
                if (rate > 0 and phi >= high) or (rate < 0 and phi <= low):
                    rate = 0.0  # against the mechanical stop: the motor stalls
            phi_rate.append(rate)
        velocities = [sum(v * phi_rate[k] for k, v in row) for row in self._q_rows]
        if self._grip is not None:
            error = drive[self._grip[0]]
            speed = self._grip[2] * max(-1.0, min(1.0, error / band)) if error else 0.0
            velocities += [speed, speed]
        if velocities != self._velocities:
            p.setJointMotorControlArray(world.arm, self.joints, p.VELOCITY_CONTROL,
                                        targetVelocities=velocities, forces=self.forces,
                                        physicsClientId=world.client)
            self._velocities = velocities
        for link, force in self.pushes:
            world.push(link, force)
        p.stepSimulation(physicsClientId=world.client)

    def run(self, substeps: int) -> None:
        for _ in range(substeps):
            self.substep()
