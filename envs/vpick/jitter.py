"""The knocked camera: each seed moves VPick's camera a little from where the workcell file
puts it, so that a program that trusts the file misses and must calibrate."""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from rhino_gym.vision import PinholeCamera
from rhino_gym.workcells import Camera

SHIFT = (2.5, 3.5)  # cm the camera (and its aim) moves sideways
LIFT = 3.0  # cm the camera moves up or down, at most
TILT = 1.5  # cm its aim point moves beyond that, at most (about a degree of tilt)
TURN = math.radians(2.0)  # its turn about the line of sight, at most
MISS = 1.5  # cm: the file's camera misses at least this much at the named block


def knocked(camera: Camera, rng: np.random.Generator) -> Camera:
    """The camera as a knock leaves it: moved sideways with its aim, a little up or down,
    leaning a little and turned a little about its line of sight."""
    heading = rng.uniform(0.0, 2 * math.pi)
    shift = rng.uniform(*SHIFT)
    dx, dy = shift * math.cos(heading), shift * math.sin(heading)
    lean, lean_heading = TILT * math.sqrt(rng.uniform()), rng.uniform(0.0, 2 * math.pi)
    tilt = (lean * math.cos(lean_heading), lean * math.sin(lean_heading))
    turn = rng.uniform(-TURN, TURN)
    up = np.array(camera.up, float)
    c, s = math.cos(turn), math.sin(turn)
    up = (c * up[0] - s * up[1], s * up[0] + c * up[1], up[2])
    position = (camera.position[0] + dx, camera.position[1] + dy,
                camera.position[2] + rng.uniform(-LIFT, LIFT))
    target = (camera.target[0] + dx + tilt[0], camera.target[1] + dy + tilt[1], camera.target[2])
    return dataclasses.replace(camera, position=position, target=target,
                               up=tuple(float(v) for v in up))


def nominal_miss(nominal: Camera, actual: Camera, point: tuple[float, float, float]) -> float:
    """How far (cm) the file's camera puts a point that the actual camera sees: the pixel it
    shows at, carried back to the point's height through the nominal camera."""
    seen = PinholeCamera.from_spec(actual).project(np.array(point, float))
    guess = PinholeCamera.from_spec(nominal).pixel_to_plane(seen, point[2])
    return float(np.hypot(*(guess - np.array(point[:2]))))
