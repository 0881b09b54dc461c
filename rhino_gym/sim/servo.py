"""The servo: error counters drive the motors, in motor space, through PyBullet's joint motors.

The Mark III drives each motor until its encoder has moved by the error
counter. Every servo period (`servo_substeps` physics substeps) this loop reads
the joints, forms motor angles phi = C q and encoder counts, tells the
controller how far each encoder moved (which updates its error counters, stall
timers and limit switches), and gives each motor the speed that would bring it
onto its target count by the next servo period, capped at the motor's speed
and zero against a mechanical stop. Joint speeds follow from q' = C^-1 phi',
so each motor moves on its own exactly as the chains make it (E alone turns q2
and q3 together). PyBullet's velocity motors hold those speeds through the
substeps within each motor's torque; a joint pushed harder than that moves its
encoder and the next servo period drives it back.

The servo is a proportional one (chapter 6.5): a load beyond gravity, an
outside force on a link (`pushes`, or the tool-tip force a task or `~FORCE`
sets), deflects each motor until its drive, stiffness x error, balances the
load's torque on that motor: the motor is driven to target + tau / stiffness
instead of its target, so its encoder moves and its error counter holds the
deflection, as a real P servo's would. The load torque is J^T F through
PyBullet's own Jacobian of the point pushed, taken to motor space with
C^-T; the deflection stops growing at the motor's torque limit, where the
push simply overpowers the motor as before. Contacts with blocks or the
table are not loads in this sense: against them the motors are stiff up to
their torque, as before.

Python runs once per servo period, not every substep, and then as one
generated function (servo_kernels.period_kernel: the joints read, counts,
switches, the controller's bookkeeping, the speeds), the periods of one call
in one loop with the state in locals: what keeps the env near bare
stepSimulation of the same motion (benchmarks/throughput.py). Under a load
the period is split in two (the deflection needs the joints as sensed).
tests/test_fast_paths.py holds every path to a plain-formula servo, bit for
bit. The period comes from the robot data file's `servo.rate`, the same for an
env, the serial line and the grader (rhino_gym.sim.rig).
"""
from __future__ import annotations

import numpy as np
import pybullet as p

from rhino_gym.controller import CHANNELS, MarkIII
from rhino_gym.sim.servo_kernels import command_kernel, drive_kernel, period_kernel, sense_kernel
from rhino_gym.sim.world import World


class ServoLoop:
    """Couples one World and one MarkIII."""

    def __init__(self, world: World, controller: MarkIII, servo_substeps: int) -> None:
        robot = world.robot
        self.world = world
        self.controller = controller
        self.servo_substeps = servo_substeps
        self.period = servo_substeps * world.time_step
        self._sense_kernel = sense_kernel(robot)
        self._period_kernel = period_kernel(robot)
        self._command_kernel = command_kernel(robot)
        self._drive_kernel = drive_kernel(robot)
        self.joints = world.arm_joints + world.finger_joints
        grip = robot.gripper
        self.forces = [m.max_torque for m in robot.motors] + ([grip.max_force] * 2 if grip else [])
        self.counts = [0] * 8  # encoder counts from hard home, by channel
        self._velocities: list[float] | None = None
        self._drive: list[int] = [0] * 8  # the drive the motor speeds were last set from
        self._positions: list[float] = []  # joints as last sensed (nothing moves in between)
        self._phi: tuple[float, ...] = ()
        self.pushes: list[tuple[str, tuple[float, float, float]]] = []
        self.tool_force = (0.0, 0.0, 0.0)  # N, world frame, at the tool tip: every substep
        self.deflection = [0.0] * 8  # counts the loads deflect each motor, by channel
        self._motor_index = [(k, CHANNELS.index(m.channel), 1.0 / m.stiffness, m.saturation_counts)
                             for k, m in enumerate(robot.motors)]
        self._to_motor_torque = np.linalg.inv(robot.coupling).T  # tau_phi = C^-T tau_q
        self.sync()

    @property
    def targets(self) -> list[int]:
        """Counts each motor is driven toward: encoder + drive error (before any deflection)."""
        return [count + error for count, error in zip(self.counts, self._drive)]

    def loaded(self) -> bool:
        """Whether loads deflect the motors now (pushes, a tool force, or a deflection that
        the next period undoes): then the speeds need the joints as sensed."""
        return bool(self.pushes) or any(self.tool_force) or any(self.deflection)

    def sync(self) -> None:
        """Re-read the encoders without reporting motion (after a teleport or reset)."""
        self._velocities = None
        self._period(0.0, report=False)

    def update(self, dt: float) -> None:
        """One servo period: report encoder motion over dt, then set the motor speeds."""
        self._period(dt, report=True)

    def _period(self, dt: float, report: bool) -> None:
        if self.loaded():
            self._sense(dt, report)
            self._command(dt if dt > 0 else self.period)
            return
        world, controller = self.world, self.controller
        self.counts, self._drive, self._phi, self._positions, velocities = self._period_kernel(
            p.getJointStates(world.arm, self.joints, physicsClientId=world.client), self.counts,
            controller.switch_closed, controller.process if report else None, controller.drive,
            dt, 1.0 / (dt if dt > 0 else self.period))
        if velocities != self._velocities:
            self._set_speeds(velocities)

    def _sense(self, dt: float, report: bool) -> None:
        """Encoders from the joints and the switches, then the controller's bookkeeping."""
        world = self.world
        controller = self.controller
        counts, moved, self._phi, self._positions = self._sense_kernel(
            p.getJointStates(world.arm, self.joints, physicsClientId=world.client),
            self.counts, controller.switch_closed)
        self.counts = counts
        if report:
            controller.process(dt, moved)

    def loads(self) -> list[tuple[str, tuple[float, float, float]]]:
        """Every outside force on the arm now: the pushes and the tool-tip force."""
        if any(self.tool_force):
            return [*self.pushes, ("tool_tip", self.tool_force)]
        return self.pushes

    def _load_deflection(self) -> list[float]:
        """Counts each motor yields to the loads: tau_phi / stiffness, within the torque limit."""
        loads = self.loads()
        if not loads:
            return [0.0] * 8
        world, cid = self.world, self.world.client
        n = len(world.arm_joints)
        torque = np.zeros(n)
        zeros = [0.0] * len(self._positions)
        for link, force in loads:
            index = world.links[link]
            state = p.getLinkState(world.arm, index, physicsClientId=cid)
            # the link frame's origin (where World.push applies the force), seen from the com
            origin, _ = p.invertTransform(state[2], state[3])
            linear, _ = p.calculateJacobian(world.arm, index, list(origin), list(self._positions),
                                            zeros, zeros, physicsClientId=cid)
            torque += np.asarray(linear)[:, :n].T @ np.asarray(force, dtype=float)  # N m
        motor_torque = self._to_motor_torque @ torque
        deflection = [0.0] * 8
        thermal = self.controller.thermal()
        for k, channel, compliance, limit in self._motor_index:
            if not thermal[channel]:  # a motor that is off drives nothing, and yields nothing
                deflection[channel] = max(-limit, min(limit, motor_torque[k] * compliance))
        return deflection

    def _command(self, period: float) -> None:
        """Speeds that land each motor on its target count (encoder + drive error, moved by
        the loads' deflection) one period from now, from the joints as last sensed."""
        drive = self.controller.drive()
        self._drive = drive
        if self.loaded():
            self.deflection = self._load_deflection()
            targets = [count + error + bend
                       for count, error, bend in zip(self.counts, drive, self.deflection)]
            velocities = self._command_kernel(self._phi, targets, self._positions, 1.0 / period)
        else:
            velocities = self._drive_kernel(self._phi, self.counts, drive, self._positions,
                                            1.0 / period)
        if velocities != self._velocities:
            self._set_speeds(velocities)

    def _set_speeds(self, velocities: list[float]) -> None:
        world = self.world
        p.setJointMotorControlArray(world.arm, self.joints, p.VELOCITY_CONTROL,
                                    targetVelocities=velocities, forces=self.forces,
                                    physicsClientId=world.client)
        self._velocities = velocities

    def run(self, substeps: int) -> None:
        """Advance the physics by `substeps`, with a servo update every servo period."""
        if self.controller.drive() != self._drive:  # commands since the last update: act now
            self._command(min(self.servo_substeps, substeps) * self.world.time_step)
        if self.loaded():
            self._run_loaded(substeps)
        else:
            self._run_free(substeps)

    def _run_loaded(self, substeps: int) -> None:
        world = self.world
        loads = self.loads()  # nothing changes them until run returns
        done = 0
        while done < substeps:
            chunk = min(self.servo_substeps, substeps - done)
            for _ in range(chunk):
                for link, force in loads:
                    world.push(link, force)
                p.stepSimulation(physicsClientId=world.client)
            done += chunk
            self.update(chunk * world.time_step)

    def _run_free(self, substeps: int) -> None:
        """`_run_loaded` with no loads: the same periods (physics substeps, then the period
        kernel's update, then the speeds if they changed), with the state in locals between
        them and each pybullet call bound once."""
        world, controller = self.world, self.controller
        cid, arm, joints, forces = world.client, world.arm, self.joints, self.forces
        step, read, drive_motors = p.stepSimulation, p.getJointStates, p.setJointMotorControlArray
        kernel, velocity_control = self._period_kernel, p.VELOCITY_CONTROL
        closed, process, drive = controller.switch_closed, controller.process, controller.drive
        counts, velocities = self.counts, self._velocities
        whole, rest = divmod(substeps, self.servo_substeps)
        for periods, chunk in ((whole, self.servo_substeps), (1 if rest else 0, rest)):
            dt = chunk * world.time_step
            inv = 1.0 / dt if periods else 0.0
            substep_range = range(chunk)
            for _ in range(periods):
                for _ in substep_range:
                    step(physicsClientId=cid)
                counts, self._drive, self._phi, self._positions, speeds = kernel(
                    read(arm, joints, physicsClientId=cid), counts, closed, process, drive, dt, inv)
                self.counts = counts
                if speeds != velocities:
                    drive_motors(arm, joints, velocity_control, targetVelocities=speeds,
                                 forces=forces, physicsClientId=cid)
                    self._velocities = velocities = speeds
