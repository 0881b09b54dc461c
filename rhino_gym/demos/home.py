"""`rhino-gym demo home` (and `make demo`): the HOME reference homing the arm, as a GIF.

Replays the recorded run of the HOME reference solution (projects/home/reference: every
limit switch found at once from an unknown pose, controller strings only) on Home-v0, one
env step per send, printing the status line and keeping a frame every few steps. Seed 7 is
docs/home_demo.gif.
"""
from __future__ import annotations

from pathlib import Path

import gymnasium
import numpy as np

from rhino_gym.demos.recording import TIME_DIGITS, replay_on_env, replay_to_gif
from rhino_gym.envs.line import EnvLine

ENV = "RhinoGym/Home-v0"
EVERY = 4  # env steps between frames
FPS = 10


def make_env() -> gymnasium.Env:
    """The env the reference is recorded on and replayed on."""
    return gymnasium.make(ENV, render_mode="rgb_array")


def outcome(line: EnvLine) -> dict:
    """What the demo reports of a run: homed or not, when, in how many steps."""
    info = line.info
    return {"success": bool(info.get("is_success")), "time": round(float(info.get("time", 0.0)), TIME_DIGITS),
            "steps": line.steps}


def replay(recording: dict, quiet: bool = True) -> tuple[list[np.ndarray], dict]:
    """A recorded run: its frames and its outcome (the status line printed with each frame
    unless `quiet`)."""
    env = make_env()
    try:
        env.reset(seed=recording["seed"])
        frames = [env.render()]

        def film(line: EnvLine) -> None:
            if line.steps % EVERY == 0:
                frames.append(env.render())
                if not quiet:
                    print(line.info["status"], flush=True)

        line = replay_on_env(env, recording, film)
        frames.append(env.render())
        return frames, outcome(line)
    finally:
        env.close()


def verdict(seed: int, result: dict) -> str:
    state = "homed" if result["success"] else "NOT homed"
    return (f"HOME seed {seed}: {state} in {result['time']:.2f} s of sim time "
            f"({result['steps']} steps)")


def run(out: Path, seed: int, quiet: bool) -> list[Path]:
    """Write the GIF of the recorded run on `seed` to `out`; returns [its path]."""
    def replay_printing(recording: dict) -> tuple[list[np.ndarray], dict]:
        return replay(recording, quiet)

    return replay_to_gif("home", out, seed, replay_printing, verdict, FPS)
