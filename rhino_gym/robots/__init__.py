"""Robot data files (TOML) and their validating loader.

`load_robot("rhino_xr3")` reads the shipped file; a path loads a student's or
instructor's own copy. Angles come out in radians, lengths in cm (except the
[[link]] dynamics, which come out in SI units: kg, m, kg m^2).

Schema (see docs/kinematics.md, "Other robots"):

* top level: `name`; `controller = "mark3" | "torque" | "position"` (default
  "mark3"); `gravity = [gx, gy, gz]` (m/s^2, base coordinates, default
  [0, 0, -9.81]).
* `[[dh]]` rows (standard DH): `joint`, `d`, `a` (cm), `alpha` (deg), `home`
  (deg, or cm for a prismatic joint); `type = "revolute" | "prismatic"`
  (default revolute); `theta` (deg, the fixed joint angle of a prismatic joint,
  default 0). A mark3 robot also names the `motor` of each row; a torque or
  position robot gives `limits` (on q: deg, or cm for prismatic),
  `max_torque` (N m, or N) and `max_velocity` (deg/s, or cm/s).
* mark3 only: `[coupling]`, `[motors.X]` (each with `stiffness`, N m per count of
  error), `[gripper]` (optional), `[servo]`.
  Other controllers have none of those (the coupling may be given, default
  the identity).
* `[[link]]` (optional, one per DH row): `mass` (kg), `com` (cm, DH frame i),
  `inertia = [ixx, iyy, izz, ixy, ixz, iyz]` (kg m^2, about the centre of
  mass, frame i axes), `viscous` (N m s/rad), `coulomb` (N m); both friction
  terms default to 0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rhino_gym.datafile import DataFileError, Reader, read_toml, resolve

ROBOT_DIR = Path(__file__).parent

CONTROLLERS = ("mark3", "torque", "position")
JOINT_TYPES = ("revolute", "prismatic")
DEFAULT_GRAVITY = (0.0, 0.0, -9.81)  # m/s^2, base coordinates


def _frozen(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class DHRow:
    """One standard-DH row. theta_i = q_i (revolute) or theta (prismatic, d_i = d + q_i).

    Units: d, a in cm; alpha, theta, home in rad (home in cm for a prismatic
    joint). limits are on q (rad, or cm for prismatic); max_torque in N m (N
    for prismatic); max_velocity in rad/s (cm/s for prismatic). The last three
    are None on a mark3 robot, whose limits and torques are on its motors.
    """

    joint: str
    motor: str
    d: float
    a: float
    alpha: float
    home: float
    type: str = "revolute"
    theta: float = 0.0
    limits: tuple[float, float] | None = None
    max_torque: float | None = None
    max_velocity: float | None = None

    @property
    def prismatic(self) -> bool:
        return self.type == "prismatic"


@dataclass(frozen=True)
class LinkInertia:
    """The rigid body joint i moves, in DH frame i. SI units (converted by the loader)."""

    mass: float  # kg
    com: np.ndarray  # (3,) metres! centre of mass in DH frame i (the file gives cm)
    inertia: np.ndarray  # (3, 3) kg m^2, about the centre of mass, frame i axes
    viscous: float = 0.0  # N m s/rad (N s/m for a prismatic joint)
    coulomb: float = 0.0  # N m (N for a prismatic joint)


@dataclass(frozen=True)
class Motor:
    """One arm motor: counts are measured from hard home on the motor angle."""

    channel: str
    axis: int
    rad_per_count: float
    max_speed: float  # rad/s of motor angle
    limits: tuple[float, float]  # absolute motor angle, rad
    switch_window: tuple[int, int]  # counts from hard home
    max_torque: float  # N m
    stiffness: float  # N m of motor torque per count of error: the servo's proportional drive

    @property
    def stiffness_per_rad(self) -> float:
        """N m per rad of motor angle."""
        return self.stiffness / self.rad_per_count

    @property
    def saturation_counts(self) -> float:
        """The error at which the drive reaches the motor's torque limit."""
        return self.max_torque / self.stiffness


@dataclass(frozen=True)
class Gripper:
    channel: str
    cm_per_count: float
    open_half_gap: float
    travel: float
    max_speed: float  # cm/s per finger
    max_force: float  # N per finger
    switch_window: tuple[int, int]
    finger_length: float


@dataclass(frozen=True)
class Servo:
    rate: float  # Hz: the controller's servo updates per second
    stall_min_error: int  # counts: a smaller error never counts as a stall
    stall_detect: float  # s without encoder motion before a stall is declared
    thermal_limit: float  # s of continuous stall before a thermal fault

    @property
    def period(self) -> float:
        """Seconds between servo updates."""
        return 1.0 / self.rate


@dataclass(frozen=True)
class RobotSpec:
    name: str
    path: Path
    dh: tuple[DHRow, ...]
    coupling: np.ndarray  # phi = C q (the identity for a non-mark3 robot)
    motors: tuple[Motor, ...]  # in axis order; empty for a non-mark3 robot
    gripper: Gripper | None
    servo: Servo | None  # None for a non-mark3 robot
    controller: str = "mark3"  # "mark3" | "torque" | "position"
    gravity: np.ndarray = field(default_factory=lambda: _frozen(np.array(DEFAULT_GRAVITY)))
    links: tuple[LinkInertia, ...] = ()  # one per DH row, or empty

    @property
    def q_home(self) -> np.ndarray:
        return np.array([row.home for row in self.dh])

    @property
    def phi_home(self) -> np.ndarray:
        return self.coupling @ self.q_home

    @property
    def coupling_inverse(self) -> np.ndarray:
        return np.linalg.inv(self.coupling)

    @property
    def prismatic(self) -> np.ndarray:
        """A boolean mask over the joints: True where the joint is prismatic."""
        return np.array([row.prismatic for row in self.dh], dtype=bool)

    @property
    def q_limits(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(lower, upper) on q from the DH rows, or None (a mark3 robot: see its motors)."""
        if any(row.limits is None for row in self.dh):
            return None
        return (np.array([row.limits[0] for row in self.dh]),
                np.array([row.limits[1] for row in self.dh]))

    def motor(self, channel: str) -> Motor:
        for motor in self.motors:
            if motor.channel == channel:
                return motor
        raise KeyError(f"{self.name} has no arm motor on channel {channel}")


def _positive(r: Reader, key: str) -> float:
    value = r.number(key)
    if not 0.0 < value < math.inf:
        raise r.error(key, f"must be positive and finite, got {value}")
    return value


def _read_row(path: Path, row: object, index: int, controller: str) -> DHRow:
    key = f"dh[{index}]"
    if not isinstance(row, dict):
        raise DataFileError(path, key, "must be a table [[dh]]")
    r = Reader(path, row, key)
    kind = r.string("type", "revolute")
    if kind not in JOINT_TYPES:
        raise r.error("type", f"must be one of {', '.join(JOINT_TYPES)}, got {kind!r}")
    prismatic = kind == "prismatic"
    if prismatic and controller == "mark3":
        raise r.error("type", 'a prismatic joint needs controller = "torque" or "position": '
                      "the Mark III's counts are motor angles")
    if not prismatic and "theta" in row:
        raise r.error("theta", "only a prismatic joint has a fixed theta (a revolute one's is q)")
    # Revolute: home, limits in deg -> rad, max_velocity deg/s -> rad/s.
    # Prismatic: home, limits in cm and max_velocity in cm/s, kept as they are.
    to_q = (lambda v: v) if prismatic else math.radians
    home = to_q(r.number("home"))
    limits = max_torque = max_velocity = None
    if controller == "mark3":
        for extra in ("limits", "max_torque", "max_velocity"):
            if extra in row:
                raise r.error(extra, "a mark3 robot's limits, torques and speeds are on its "
                              "motors: put them in [motors.X]")
    else:
        low, high = r.numbers("limits", 2)
        if any(math.isnan(v) for v in (low, high)) or not low < high:
            raise r.error("limits", f"lower limit must be below upper limit, got [{low}, {high}]")
        limits = (to_q(low), to_q(high))
        if not limits[0] <= home <= limits[1]:
            raise r.error("home", "lies outside the limits")
        max_torque = _positive(r, "max_torque")
        max_velocity = to_q(_positive(r, "max_velocity"))
    return DHRow(r.string("joint"), r.string("motor", ""), r.number("d"), r.number("a"),
                 math.radians(r.number("alpha")), home, kind,
                 math.radians(r.number("theta", default=0.0)), limits, max_torque, max_velocity)


def _read_link(path: Path, raw: object, index: int) -> LinkInertia:
    key = f"link[{index}]"
    if not isinstance(raw, dict):
        raise DataFileError(path, key, "must be a table [[link]]")
    r = Reader(path, raw, key)
    mass = r.number("mass", low=0.0)
    if not math.isfinite(mass):
        raise r.error("mass", "must be finite")
    com_cm = np.array(r.numbers("com", 3))
    if not np.all(np.isfinite(com_cm)):
        raise r.error("com", "must be finite")
    com = com_cm * 0.01  # the file gives cm; LinkInertia.com is in metres
    ixx, iyy, izz, ixy, ixz, iyz = r.numbers("inertia", 6)  # kg m^2, kept as they are
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    if not np.all(np.isfinite(inertia)):
        raise r.error("inertia", "must be finite")
    principal = np.linalg.eigvalsh(inertia)
    tol = 1e-9 * max(float(np.abs(principal).sum()), 1e-12)
    if principal[0] < -tol:
        raise r.error("inertia", "is not positive semidefinite: principal moments "
                      f"{', '.join(f'{m:.6g}' for m in principal)} kg m^2")
    if principal[2] > principal[0] + principal[1] + tol:
        raise r.error("inertia", "breaks the triangle inequality: the largest principal "
                      f"moment {principal[2]:.6g} exceeds the sum of the other two "
                      f"({principal[0]:.6g} + {principal[1]:.6g}) kg m^2")
    if mass == 0.0 and principal[2] > tol:
        raise r.error("inertia", "a massless link cannot have inertia")
    viscous = r.number("viscous", low=0.0, default=0.0)
    coulomb = r.number("coulomb", low=0.0, default=0.0)
    return LinkInertia(mass, _frozen(com), _frozen(inertia), viscous, coulomb)


def load_robot(name_or_path: str | Path = "rhino_xr3") -> RobotSpec:
    """Load and validate a robot data file; errors name the file and the key."""
    path = resolve(name_or_path, ROBOT_DIR)
    data = read_toml(path)
    top = Reader(path, data)
    name = top.string("name")
    controller = top.string("controller", "mark3")
    if controller not in CONTROLLERS:
        raise top.error("controller",
                        f"must be one of {', '.join(CONTROLLERS)}, got {controller!r}")
    if "gravity" in data:
        gravity = np.array(top.numbers("gravity", 3))  # m/s^2, base coordinates
        if not np.all(np.isfinite(gravity)):
            raise top.error("gravity", "must be finite")
    else:
        gravity = np.array(DEFAULT_GRAVITY)
    rows_raw = top.raw("dh")
    if not isinstance(rows_raw, list) or not rows_raw:
        raise top.error("dh", "must be a non-empty array of tables [[dh]]")
    rows = [_read_row(path, row, index, controller) for index, row in enumerate(rows_raw)]
    n = len(rows)

    links: tuple[LinkInertia, ...] = ()
    if "link" in data:
        links_raw = data["link"]
        if not isinstance(links_raw, list):
            raise top.error("link", "must be an array of tables [[link]]")
        if len(links_raw) != n:
            raise top.error("link", f"need exactly one [[link]] per DH row: {n} rows, "
                            f"{len(links_raw)} links")
        links = tuple(_read_link(path, raw, index) for index, raw in enumerate(links_raw))

    if controller != "mark3":
        for section in ("motors", "servo", "gripper"):
            if section in data:
                raise top.error(section, f'only a controller = "mark3" robot has [{section}]; '
                                f"this one is {controller!r}")
        coupling = np.eye(n)
        if "coupling" in data:
            coupling = _read_coupling(top, n)
        return RobotSpec(name, path, tuple(rows), coupling, (), None, None, controller,
                         _frozen(gravity), links)

    coupling = _read_coupling(top, n)
    motors = []
    if "motors" in data:
        table = top.sub("motors")
        for channel, _ in table.table.items():
            m = table.sub(channel)
            if channel not in "ABCDEFGH" or len(channel) != 1:
                raise m.error("", "channel must be one letter A-H")
            axis = int(m.number("axis", low=1, high=n))
            limits = m.numbers("limits", 2)
            if limits[0] >= limits[1]:
                raise m.error("limits", "lower limit must be below upper limit")
            window = m.numbers("switch_window", 2)
            if not window[0] <= 0 <= window[1]:
                raise m.error("switch_window", "must contain 0 (hard home)")
            motors.append(Motor(channel, axis, math.radians(m.number("deg_per_count", low=1e-6)),
                                math.radians(m.number("max_speed", low=1e-6)),
                                (math.radians(limits[0]), math.radians(limits[1])),
                                (int(window[0]), int(window[1])), m.number("max_torque", low=0.0),
                                m.number("stiffness", low=1e-9)))
        motors.sort(key=lambda motor: motor.axis)
        if [m.axis for m in motors] != list(range(1, n + 1)):
            raise top.error("motors", f"need exactly one motor per axis 1..{n}")
        for motor, row in zip(motors, rows):
            phi = (coupling @ np.array([r.home for r in rows]))[motor.axis - 1]
            if not motor.limits[0] <= phi <= motor.limits[1]:
                raise top.error(f"motors.{motor.channel}.limits", "hard home lies outside the limits")
            if row.motor and row.motor != motor.channel:
                raise top.error(f"dh[{motor.axis - 1}].motor",
                                f"says {row.motor} but motors.{motor.channel} drives axis {motor.axis}")
    gripper = None
    if "gripper" in data:
        g = top.sub("gripper")
        window = g.numbers("switch_window", 2)
        gripper = Gripper(g.string("channel"), g.number("cm_per_count", low=1e-6),
                          g.number("open_half_gap", low=0.0), g.number("travel", low=0.0),
                          g.number("max_speed", low=1e-6), g.number("max_force", low=0.0),
                          (int(window[0]), int(window[1])), g.number("finger_length", low=0.1))
        if gripper.travel > gripper.open_half_gap:
            raise g.error("travel", "fingers would pass through each other")
        if any(m.channel == gripper.channel for m in motors):
            raise g.error("channel", f"channel {gripper.channel} already drives an arm motor")
    s = top.sub("servo")
    servo = Servo(s.number("rate", low=1.0, high=10_000.0), int(s.number("stall_min_error", low=1)),
                  s.number("stall_detect", low=0.0), s.number("thermal_limit", low=0.0))
    return RobotSpec(name, path, tuple(rows), coupling, tuple(motors), gripper, servo, controller,
                     _frozen(gravity), links)


def _read_coupling(top: Reader, n: int) -> np.ndarray:
    coupling_raw = top.sub("coupling").raw("matrix")
    try:
        coupling = np.array(coupling_raw, dtype=float)
    except (TypeError, ValueError):
        raise top.error("coupling.matrix", "must be a matrix of numbers") from None
    if coupling.shape != (n, n):
        raise top.error("coupling.matrix", f"must be {n}x{n} for {n} DH rows, got {coupling.shape}")
    if abs(np.linalg.det(coupling)) < 1e-9:
        raise top.error("coupling.matrix", "is singular: joint angles could not be recovered")
    return coupling


__all__ = ["DHRow", "LinkInertia", "Motor", "Gripper", "Servo", "RobotSpec", "load_robot",
           "DataFileError", "CONTROLLERS", "JOINT_TYPES"]
