"""The numeric observation of a RhinoEnv: the controller's registers and the view's features.

Three forms, one source. `raw` is what `obs_mode="state"` has always given
(counts, 0/1 flags, the task's own units). `normalized` (`normalize=True`)
divides every key by a scale that is a fact of the robot or the project, so each
value lies in [-1, 1]: encoder counts by the motor's travel between its
limits, error counters by the 8-bit counter's 128, gripper closure by the
finger travel, task features by `AgentView.feature_scale()` (lengths by the arm's
reach). Values are clipped to the declared bounds so the bounds are true.
`flat` is the normalized Dict in one vector with only the task's goal-free
features (`AgentView.goal_free_features`), the `observation` entry of
`obs_mode="goal"`: HER swaps the desired goal, so nothing in the observation
may say what the episode's own goal was. The channel orders are in docs/envs.md's channel table.
"""
from __future__ import annotations

import numpy as np
from gymnasium import spaces

from rhino_gym.controller import CHANNELS
from rhino_gym.envs.view import AgentView
from rhino_gym.sim import Rig

ERROR_SCALE = 128.0  # the Mark III's error counters are 8 bits: -128..127
REGISTER_KEYS = ("encoder", "error", "switches", "inputs", "stalled", "thermal", "gripper")


def encoder_scales(rig: Rig) -> np.ndarray:
    """Counts between each channel's motor limits (A..H); 1 where a channel drives nothing.

    Encoder counts since reset lie within +-travel: both poses are inside the limits.
    A motor without limits (the XR-3's wrist roll B turns for ever) is scaled by its
    counts per revolution, so one turn either way reads +-1 (clipped beyond).
    """
    scales = np.ones(len(CHANNELS))
    for motor in rig.robot.motors:
        travel = motor.limits[1] - motor.limits[0]
        span = travel if np.isfinite(travel) else 2.0 * np.pi
        scales[CHANNELS.index(motor.channel)] = span / motor.rad_per_count
    grip = rig.robot.gripper
    if grip is not None:
        scales[CHANNELS.index(grip.channel)] = grip.travel / grip.cm_per_count
    return scales


class StateObservation:
    """Builds the state Dict (raw or normalized) and its flat form for one env's Rig and view."""

    def __init__(self, rig: Rig, view: AgentView, normalize: bool) -> None:
        self.rig, self.view, self.normalize = rig, view, normalize
        self._encoder_scale = encoder_scales(rig).astype(np.float32)
        grip = rig.robot.gripper
        self._travel = grip.travel if grip is not None else 1.0
        self._feature_scale = np.broadcast_to(
            np.asarray(view.feature_scale(), np.float32), view.feature_space().shape).copy()

    # -- spaces ----------------------------------------------------------------------------
    def space(self) -> spaces.Dict:
        """The Dict of register keys and `task`, raw or normalized."""
        n = len(CHANNELS)
        if self.normalize:
            unit = lambda shape: spaces.Box(-1.0, 1.0, shape, np.float32)  # noqa: E731
            features = self.view.feature_space().shape
            return spaces.Dict({**{key: unit((n,)) for key in REGISTER_KEYS[:-1]},
                                "gripper": unit((1,)), "task": unit(features)})
        box = lambda low, high: spaces.Box(low, high, (n,), np.float32)  # noqa: E731
        travel = self.rig.robot.gripper.travel if self.rig.robot.gripper else 0.0
        return spaces.Dict({
            "encoder": box(-1e6, 1e6),
            "error": box(-128, 127),
            "switches": box(0, 1),
            "inputs": box(0, 1),
            "stalled": box(0, 1),
            "thermal": box(0, 1),
            "gripper": spaces.Box(-0.5, travel + 0.5, (1,), np.float32),
            "task": self.view.feature_space(),
        })

    def flat_space(self) -> spaces.Box:
        registers = sum(int(np.prod(box.shape)) for key, box in self.space().items() if key != "task")
        size = registers + len(self.view.goal_free_features())
        return spaces.Box(-1.0, 1.0, (size,), np.float32)

    # -- values ----------------------------------------------------------------------------
    def values(self) -> dict[str, np.ndarray]:
        c, rig = self.rig.controller, self.rig
        f32 = lambda values: np.asarray(values, dtype=np.float32)  # noqa: E731
        observation = {
            "encoder": f32(rig.encoder_counts()),
            "error": f32(c.errors()),
            "switches": f32(c.switch_bits()),
            "inputs": f32(c.inputs),
            "stalled": f32(c.stalled()),
            "thermal": f32(c.thermal()),
            "gripper": f32([rig.world.finger_closure()]),
            "task": self.view.features().astype(np.float32),
        }
        if not self.normalize:
            return observation
        observation["encoder"] /= self._encoder_scale
        observation["error"] /= ERROR_SCALE
        observation["gripper"] /= self._travel
        observation["task"] /= self._feature_scale
        for key, value in observation.items():
            np.clip(value, -1.0, 1.0, out=value)
        return observation

    def flat(self) -> np.ndarray:
        values = self.values()
        values["task"] = values["task"][self.view.goal_free_features()]
        return np.concatenate(list(values.values())).astype(np.float32)
