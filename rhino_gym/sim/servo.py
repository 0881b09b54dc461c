"""The servo loop: each physics substep turns error counters into motor motion.

Per substep: read the joints, form motor angles phi = C q, turn them into
encoder counts, tell the controller how far each encoder moved (which updates
its error counters), read back the drive, and command each motor's speed:
full speed while the error is large, slowing linearly inside `slow_band`
counts, zero at a mechanical stop. Joint speeds follow from q' = C^-1 phi'.
A joint pushed by an outside force moves its encoder, so its error grows and
the drive pushes back.

This is the hot path (it must stay within 30% of bare stepSimulation), so it
uses plain floats, and the coupling matrix and its inverse are compiled once
into small functions instead of being multiplied out each substep.
"""
from __future__ import annotations

from typing import Callable, Sequence

import numpy as np
import pybullet as p

from rhino_gym.controller import CHANNELS, MarkIII
from rhino_gym.sim.world import CM, World


def compile_linear_map(matrix: np.ndarray) -> Callable[[Sequence[float]], tuple[float, ...]]:
    """A function computing matrix @ x for a small fixed matrix, with its zeros skipped."""
    rows = []
    for row in np.asarray(matrix, dtype=float):
        terms = [f"{v!r}*x[{k}]" if v != 1.0 else f"x[{k}]" for k, v in enumerate(row) if v != 0]
        rows.append(" + ".join(terms) or "0.0")
    return eval(f"lambda x: ({', '.join(rows)},)")  # noqa: S307 - built from numbers only


class ServoLoop:
    """Couples one World and one MarkIII, one physics substep at a time."""

    def __init__(self, world: World, controller: MarkIII) -> None:
        robot = world.robot
        self.world = world
        self.controller = controller
        self.dt = world.time_step
        self._phi_of_q = compile_linear_map(robot.coupling)
        self._qdot_of_phidot = compile_linear_map(robot.coupling_inverse)
        # per arm motor, in axis order: channel, phi at hard home, counts per rad, switch window
        self._encoders = [(CHANNELS.index(m.channel), float(robot.phi_home[m.axis - 1]),
                           1.0 / m.rad_per_count, m.switch_window[0], m.switch_window[1])
                          for m in robot.motors]
        self._drives = [(CHANNELS.index(m.channel), m.max_speed, m.limits[0], m.limits[1])
                        for m in robot.motors]
        grip = robot.gripper
        self._grip = None
        if grip is not None:
            self._grip = (CHANNELS.index(grip.channel), 0.5 / (grip.cm_per_count * CM),
                          grip.switch_window[0], grip.switch_window[1], grip.max_speed * CM)
        self.band = float(robot.servo.slow_band)
        self.joints = world.arm_joints + world.finger_joints
        self.forces = [m.max_torque for m in robot.motors] + ([grip.max_force] * 2 if grip else [])
        self.counts = [0] * 8  # encoder counts from hard home, by channel
        self._velocities: list[float] | None = None
        self.pushes: list[tuple[str, tuple[float, float, float]]] = []
        self.sync()

    def sync(self) -> None:
        """Re-read the encoders without reporting motion (after a teleport or reset)."""
        self.counts = [0] * 8
        self._velocities = None
        self._read(report=False)

    def _read(self, report: bool) -> tuple[list[float], list[int]]:
        """Joint positions and each channel's encoder motion since the last read."""
        world = self.world
        positions = [s[0] for s in p.getJointStates(world.arm, self.joints,
                                                    physicsClientId=world.client)]
        phi = self._phi_of_q(positions)
        counts, closed = self.counts, self.controller.switch_closed
        deltas = [0] * 8
        for angle, (channel, home, per_rad, low, high) in zip(phi, self._encoders):
            x = (angle - home) * per_rad
            count = int(x + 0.5) if x >= 0 else -int(-x + 0.5)  # as kinematics.round_count
            if count != counts[channel] or not report:
                deltas[channel] = count - counts[channel]
                counts[channel] = count
                closed[channel] = low <= count <= high
        if self._grip is not None:
            channel, per_m, low, high, _ = self._grip
            x = (positions[5] + positions[6]) * per_m
            count = int(x + 0.5) if x >= 0 else -int(-x + 0.5)
            if count != counts[channel] or not report:
                deltas[channel] = count - counts[channel]
                counts[channel] = count
                closed[channel] = low <= count <= high
        return positions, deltas

    def substep(self) -> None:
        """One physics substep of the servo loop."""
        world, controller = self.world, self.controller
        positions, deltas = self._read(report=True)
        controller.process(self.dt, deltas)
        drive = controller.drive()
        if any(drive) or self._velocities is None or any(self._velocities):
            self._command(positions, drive)
        for link, force in self.pushes:
            world.push(link, force)
        p.stepSimulation(physicsClientId=world.client)

    def _command(self, positions: list[float], drive: list[int]) -> None:
        band = self.band
        phi = None
        rates = []
        for axis, (channel, vmax, low, high) in enumerate(self._drives):
            error = drive[channel]
            rate = 0.0
            if error:
                rate = vmax * (1.0 if error >= band else -1.0 if error <= -band else error / band)
                if phi is None:
                    phi = self._phi_of_q(positions)
                if (rate > 0 and phi[axis] >= high) or (rate < 0 and phi[axis] <= low):
                    rate = 0.0  # against the mechanical stop: the motor stalls
            rates.append(rate)
        velocities = list(self._qdot_of_phidot(rates))
        if self._grip is not None:
            error = drive[self._grip[0]]
            speed = self._grip[4] * (1.0 if error >= band else -1.0 if error <= -band
                                     else error / band)
            velocities += [speed, speed]
        if velocities != self._velocities:
            p.setJointMotorControlArray(self.world.arm, self.joints, p.VELOCITY_CONTROL,
                                        targetVelocities=velocities, forces=self.forces,
                                        physicsClientId=self.world.client)
            self._velocities = velocities

    def run(self, substeps: int) -> None:
        for _ in range(substeps):
            self.substep()
