"""`rhino-gym demo pick`: the PICK reference taking blocks from the gravity feeder, as a GIF.

Replays the recorded run of the PICK reference solution (projects/pick/reference) on Pick-v0,
one env step per send, filmed from beyond the table's far edge: the feeder on the left, the
targets on the right, the arm behind them. A frame every `EVERY` env steps is a time lapse
(the slow approaches are most of the time). Seed 0 (a stack) is docs/pick_demo.gif.
"""
from __future__ import annotations

from pathlib import Path

import gymnasium
import numpy as np

from rhino_gym.demos.recording import TIME_DIGITS, replay_on_env, replay_to_gif
from rhino_gym.envs.line import EnvLine
from rhino_gym.render import draw_status
from rhino_gym.sim.camera import FilmCamera

ENV = "RhinoGym/Pick-v0"
EVERY = 12  # env steps between frames
FPS = 12
CAMERA = FilmCamera(eye=(0.74, -0.06, 0.46), target=(0.21, -0.01, 0.11), fov=52.0,
                    size=(320, 240))  # beyond the table's far edge


def make_env() -> gymnasium.Env:
    """The env the reference is recorded on and replayed on."""
    return gymnasium.make(ENV)


def outcome(line: EnvLine) -> dict:
    """What the demo reports of a run: done or not, when, how many blocks placed."""
    info = line.info
    return {"success": bool(info.get("is_success")), "time": round(float(info.get("time", 0.0)), TIME_DIGITS),
            "placed": int(sum(info.get("filled", [])))}


def _frame(line: EnvLine, seed: int) -> np.ndarray:
    rig = line.env.unwrapped.rig
    info = line.info or {}
    held = info.get("held")
    caption = (f"PICK seed {seed}  t={rig.time:5.1f}s  placed {sum(info.get('filled', []))}/3"
               + (f"  holding {held}" if held else ""))
    return draw_status(CAMERA.shoot(rig.world.client), caption)


def replay(recording: dict) -> tuple[list[np.ndarray], dict]:
    """A recorded run: its frames (the last held a second) and its outcome."""
    seed = recording["seed"]
    env = make_env()
    try:
        env.reset(seed=seed)
        frames = [_frame(EnvLine(env), seed)]

        def film(line: EnvLine) -> None:
            if line.steps % EVERY == 0:
                frames.append(_frame(line, seed))

        line = replay_on_env(env, recording, film)
        frames += [_frame(line, seed) for _ in range(FPS)]  # hold the last picture a second
        return frames, outcome(line)
    finally:
        env.close()


def verdict(seed: int, result: dict) -> str:
    from rhino_gym.projects.pick.checker import job

    state = "done" if result["success"] else "NOT done"
    return (f"PICK seed {seed} ({job(seed)[1]['arrangement']}): {state} at "
            f"{result['time']:.1f} s of sim time, {result['placed']} of 3 placed")


def run(out: Path, seed: int, quiet: bool) -> list[Path]:
    """Write the GIF of the recorded run on `seed` to `out`; returns [its path]."""
    return replay_to_gif("pick", out, seed, replay, verdict, FPS)
