"""The base environment: a Rhino XR-3 in its workcell, driven by controller strings.

Tasks (GRASP, HOME, ...) subclass RhinoEnv and fill in four hooks: the layout
drawn from the seed, the task's own features, the reward, and the success and
failure tests. Everything else (stepping, observations, rendering, info) lives
here once.

Action: one step takes a string of one or more controller commands separated
by CR (LF and CRLF work too), executed in order at the start of the step; the
empty string just waits. Then the sim runs one control period (default 50 ms of
sim time, 6 physics substeps of 1/120 s). With action_mode="counts" the
action is instead a Box of six numbers in [-1, 1] for channels F, E, D, C, B,
A (for learning agents): a = 1 moves a motor as far as it can travel in one
control period at full speed, so the error counters never pile up and an
action of zero stops the arm within a step.

Observation: obs_mode="controller" gives only what a program on the serial line
sees: the reply bytes of this step's commands, as a string. obs_mode="state"
gives a flat numeric Dict for learning (see _state_space).

Version History:
* v0: initial release.
"""
from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from rhino_gym.controller import MarkIII, Result, ServoTiming, split_commands
from rhino_gym.render import draw_status
from rhino_gym.robots import RobotSpec, load_robot
from rhino_gym.sim import TIME_STEP, ServoLoop, World
from rhino_gym.status import StatusOptions, fault_channels, status_line
from rhino_gym.workcells import Block, WorkcellSpec, load_workcell

COMMAND_CHARSET = "".join(chr(c) for c in range(32, 127)) + "\r\n"
REPLY_CHARSET = "".join(chr(c) for c in range(32, 128))
COUNTS_CHANNELS = "FEDCBA"
MAX_COMMAND_LENGTH = 512


@dataclass
class Layout:
    """Where a task puts the world at reset: arm joint angles, finger closure, blocks."""

    q: np.ndarray
    finger: float = 0.0  # cm closed from fully open
    blocks: tuple[Block, ...] = ()


@dataclass
class StepRecord:
    """What the commands of one step did, for `info`."""

    commands: list[str] = field(default_factory=list)
    replies: bytes = b""
    errors: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)


class RhinoEnv(gym.Env):
    """A Rhino XR-3 and its Mark III controller in a PyBullet workcell."""

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 20}

    def __init__(self, obs_mode: str = "controller", action_mode: str = "text",
                 render_mode: str | None = None, control_period: float = 0.05,
                 robot: str | RobotSpec = "rhino_xr3", workcell: str | WorkcellSpec = "default") -> None:
        if obs_mode not in ("controller", "state"):
            raise ValueError(f"obs_mode must be 'controller' or 'state', got {obs_mode!r}")
        if action_mode not in ("text", "counts"):
            raise ValueError(f"action_mode must be 'text' or 'counts', got {action_mode!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, "
                             f"got {render_mode!r}")
        substeps = round(control_period / TIME_STEP)
        if substeps < 1 or abs(substeps * TIME_STEP - control_period) > 1e-9:
            raise ValueError(f"control_period must be a whole number of {TIME_STEP:.6f} s "
                             f"physics substeps (1/{round(1 / TIME_STEP)} s), got {control_period}")
        self.obs_mode, self.action_mode, self.render_mode = obs_mode, action_mode, render_mode
        self.robot = robot if isinstance(robot, RobotSpec) else load_robot(robot)
        self.workcell = workcell if isinstance(workcell, WorkcellSpec) else load_workcell(workcell)
        self.control_period, self.substeps = control_period, substeps
        gui = render_mode == "human" and bool(os.environ.get("DISPLAY"))
        self.world = World(self.robot, self.workcell, gui=gui)
        servo = self.robot.servo
        channels = "".join(m.channel for m in self.robot.motors)
        if self.robot.gripper is not None:
            channels += self.robot.gripper.channel
        self.controller = MarkIII(channels, ServoTiming(servo.stall_min_error, servo.stall_detect,
                                                        servo.thermal_limit))
        self.servo = ServoLoop(self.world, self.controller, servo_substeps=substeps)
        self.status_options = StatusOptions()
        self.action_space = (spaces.Text(MAX_COMMAND_LENGTH, min_length=0, charset=COMMAND_CHARSET)
                             if action_mode == "text" else
                             spaces.Box(-1.0, 1.0, (len(COUNTS_CHANNELS),), np.float32))
        self.observation_space = (spaces.Text(MAX_COMMAND_LENGTH, min_length=0, charset=REPLY_CHARSET)
                                  if obs_mode == "controller" else self._state_space())
        self._record = StepRecord()
        self._counts_per_step = self._full_speed_counts(control_period)
        self._start_counts = [0] * 8
        self._last_command = self._last_error = ""
        self._events_seen = 0
        self._step_events: list = []
        self._status_text = -1  # the GUI's status-line item, once drawn

    def _full_speed_counts(self, period: float) -> np.ndarray:
        """Counts each of F, E, D, C, B, A travels in one control period at full speed."""
        speeds = {m.channel: m.max_speed / m.rad_per_count for m in self.robot.motors}
        grip = self.robot.gripper
        if grip is not None:
            speeds[grip.channel] = grip.max_speed / grip.cm_per_count
        return np.array([max(1.0, speeds.get(c, 0.0) * period) for c in COUNTS_CHANNELS])

    # -- hooks for tasks ---------------------------------------------------------------------
    def _layout(self, rng: np.random.Generator) -> Layout:
        """The world at reset, drawn from the seeded generator."""
        return Layout(self.robot.q_home.copy())

    def _task_space(self) -> spaces.Box:
        return spaces.Box(-np.inf, np.inf, (0,), np.float32)

    def _task_features(self) -> np.ndarray:
        return np.zeros(0, np.float32)

    def _reward(self, success: bool) -> float:
        """This step's reward; `success` is this step's _is_success(), computed once."""
        return 0.0

    def _is_success(self) -> bool:
        return False

    def _failure(self) -> str | None:
        """A reason the episode cannot succeed any more, or None."""
        return None

    # -- gymnasium API -----------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        # A full rebuild (about 2 ms) rather than restoreState: restoreState leaves
        # solver warm-start data behind, and seeded episodes then drift apart.
        self.world.rebuild()
        layout = self._layout(self.np_random)
        self.world.place_blocks(layout.blocks)
        self.world.set_arm(layout.q, layout.finger)
        self.controller.reset_all()
        self.controller.time = 0.0
        self.controller.clear_events()
        self._events_seen = 0
        self.servo.sync()
        self._start_counts = list(self.servo.counts)
        self._last_command = self._last_error = ""
        self._record = StepRecord()
        self._step_events = []
        self._status_text = -1  # the rebuild removed the GUI's text
        self._on_reset()
        return self._observation(), self._info()

    def _on_reset(self) -> None:
        """Tasks reset their own bookkeeping here."""

    def _observe_events(self, events: list) -> None:
        """Tasks watch the controller's events of each step here (stalls, faults)."""

    def execute(self, command: str) -> Result:
        """Run one controller command now; the status line remembers it (or its error)."""
        result = self.controller.execute(command)
        self._last_command = command
        self._last_error = result.error or ""
        return result

    def advance(self, substeps: int) -> list:
        """Run the physics and servo for `substeps`; the task sees the controller's events."""
        self.servo.run(substeps)
        events = self.new_events()
        self._observe_events(events)
        return events

    def is_success(self) -> bool:
        """The task's success test, now (what a grader judges)."""
        return self._is_success()

    def step(self, action):
        commands = split_commands(self._action_text(action))
        record = StepRecord(commands)
        execute, replies = self.controller.execute, bytearray()
        result = None
        for command in commands:
            result = execute(command)
            replies += result.reply
            if result.error:
                record.errors.append(result.error)
            if result.warning:
                record.warnings.append(result.warning)
        if result is not None:  # the status line shows the last command, or its error
            self._last_command, self._last_error = result.command, result.error or ""
        record.replies = bytes(replies)
        self._record = record
        self._step_events = self.advance(self.substeps)
        success = self._is_success()
        failure = self._failure()
        reward = self._reward(success)
        info = self._info(success=success, failure=failure)
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, bool(success or failure), False, info

    def _action_text(self, action) -> str:
        if self.action_mode == "counts":
            scaled = np.clip(np.asarray(action, dtype=float), -1.0, 1.0) * self._counts_per_step
            return "\r".join(f"{c}{n:+d}" for c, n in zip(COUNTS_CHANNELS, np.round(scaled).astype(int))
                              if n)
        if isinstance(action, bytes):
            return action.decode("latin-1")
        if not isinstance(action, str):
            raise TypeError(f"action must be a str of controller commands, got {type(action).__name__}")
        return action

    # -- observations and info ---------------------------------------------------------------
    def _state_space(self) -> spaces.Dict:
        box = lambda low, high: spaces.Box(low, high, (8,), np.float32)  # noqa: E731
        travel = self.robot.gripper.travel if self.robot.gripper else 0.0
        return spaces.Dict({
            "encoder": box(-1e6, 1e6),
            "error": box(-128, 127),
            "switches": box(0, 1),
            "inputs": box(0, 1),
            "stalled": box(0, 1),
            "thermal": box(0, 1),
            "gripper": spaces.Box(-0.5, travel + 0.5, (1,), np.float32),
            "task": self._task_space(),
        })

    def encoder_counts(self) -> list[int]:
        """Encoder counts since reset: all a real controller knows of where the arm is."""
        return [now - start for now, start in zip(self.servo.counts, self._start_counts)]

    def _observation(self):
        if self.obs_mode == "controller":
            return self._record.replies.decode("latin-1")
        c = self.controller
        f32 = lambda values: np.asarray(values, dtype=np.float32)  # noqa: E731
        return {
            "encoder": f32(self.encoder_counts()),
            "error": f32(c.errors()),
            "switches": f32(c.switch_bits()),
            "inputs": f32(c.inputs),
            "stalled": f32(c.stalled()),
            "thermal": f32(c.thermal()),
            "gripper": f32([self.world.finger_closure()]),
            "task": self._task_features().astype(np.float32),
        }

    def new_events(self) -> list:
        """Controller events since the last call (stalls, faults, overflows, errors)."""
        total = self.controller.event_total
        fresh = total - self._events_seen
        if not fresh:
            return []
        self._events_seen = total
        events = self.controller.events
        return list(events)[-min(fresh, len(events)):]

    def _info(self, success: bool | None = None, failure: str | None = None) -> dict[str, Any]:
        c = self.controller
        record = self._record
        return {
            "replies": record.replies,
            "commands": record.commands,  # a fresh record each step: no copies needed
            "protocol_errors": record.errors,
            "warnings": record.warnings,
            "events": [(e.time, e.kind, e.channel, e.message) for e in self._step_events],
            "faults": dict(zip(("stalled", "thermal"), fault_channels(c))),
            "status": self.status(),
            "time": c.time,
            "is_success": bool(self._is_success() if success is None else success),
            "failure": failure,
        }

    def status(self) -> str:
        """The one-line status text of the original simulator."""
        return status_line(self.controller, self.status_options, self._last_command,
                           self._last_error)

    # -- pictures ----------------------------------------------------------------------------
    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self.render_mode == "rgb_array":
            return draw_status(self.world.view_image(), self.status())
        if self.world.gui:  # the status line over the PyBullet window's scene
            self._status_text = self.world.show_text(self.status(), self._status_text)
        else:  # "human" without a display: the status line on the terminal
            sys.stdout.write("\r" + self.status()[:150].ljust(150))
            sys.stdout.flush()
        return None

    def overhead_image(self) -> np.ndarray:
        """The overhead camera's grayscale picture (height x width uint8)."""
        return self.world.overhead_image()

    def close(self) -> None:
        if getattr(self, "world", None) is not None:
            self.world.close()
            self.world = None  # type: ignore[assignment]
