"""`rhino-gym demo thread`: the THREAD reference passing the rod through the openings, as a GIF.

Replays the recorded run of the THREAD reference program (projects/thread/reference:
straight lines by bounded deviation, streamed as relative moves) on the grader's kind of
SimDevice for Thread-v0 (fast mode, line time counted, the judge watching every servo
period) over a DeviceLine; the device's after_period hook draws a frame every few periods
from a camera aimed at the board, with a caption of the sim time, the openings threaded and
the touches. Seed 0 is docs/thread_demo.gif.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from rhino_gym.demos.recording import TIME_DIGITS, replay_on_device, replay_to_gif
from rhino_gym.render import draw_status
from rhino_gym.serial.device import SimDevice
from rhino_gym.sim.camera import FilmCamera

ENV = "RhinoGym/Thread-v0"
CM = 0.01
SIZE = (320, 240)  # GIF pixels: small enough for a few hundred KB
EYE = np.array([-10.0, -50.0, 65.0])  # cm: the camera, behind and to the right of the base
FRAME_EVERY = 15  # servo periods between frames (0.25 s of sim time)
FPS = 10  # the GIF plays at 2.5 times the sim's speed


def make_device(seed: int) -> SimDevice:
    """The device the reference is recorded on and replayed on."""
    return SimDevice.for_env(ENV, seed=seed, mode="fast")


def outcome(judge) -> dict:
    """What the demo reports of a run (the device's judge as it ended): threaded or not, how
    many openings, how many touches, when."""
    tracker = judge.tracker
    return {"success": bool(judge.is_success()), "threaded": tracker.next,
            "openings": len(tracker.openings), "touches": len(tracker.touches),
            "time": round(judge.rig.time, TIME_DIGITS)}


def camera(judge) -> FilmCamera:
    """Looking down at the board from above the arm's right shoulder, so every frame shows
    its hole and the rod is seen going in."""
    centres = np.array([opening.centre for opening in judge.board.openings])
    return FilmCamera(eye=tuple(EYE * CM), target=tuple(centres.mean(axis=0) * CM), fov=42.0,
                      size=SIZE)


def _frame(judge, film: FilmCamera) -> np.ndarray:
    tracker = judge.tracker
    caption = (f"THREAD t={judge.rig.time:5.1f}s  threaded {tracker.next}/{len(tracker.openings)}"
               f"  touches {len(tracker.touches)}")
    return draw_status(film.shoot(judge.rig.world.client), caption)


def replay(recording: dict) -> tuple[list[np.ndarray], dict]:
    """A recorded run: its frames and its outcome."""
    device = make_device(recording["seed"])
    try:
        judge = device.judge
        film = camera(judge)
        frames = [_frame(judge, film)]
        periods = [0]

        def draw() -> None:
            periods[0] += 1
            if periods[0] % FRAME_EVERY == 0:
                frames.append(_frame(judge, film))

        device.after_period = draw
        replay_on_device(device, recording)
        return frames, outcome(judge)
    finally:
        device.close()


def verdict(seed: int, result: dict) -> str:
    state = "threaded" if result["success"] else "NOT threaded"
    return (f"THREAD seed {seed}: {state} ({result['threaded']} of {result['openings']}, "
            f"{result['touches']} touches)")


def run(out: Path, seed: int, quiet: bool) -> list[Path]:
    """Write the GIF of the recorded run on `seed`'s board to `out`; returns [its path]."""
    return replay_to_gif("thread", out, seed, replay, verdict, FPS)
