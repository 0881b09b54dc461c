"""`rhino-gym demo pick`: the PICK reference taking blocks from the gravity feeder, as a GIF.

Runs the reference solution (projects/pick/reference, in the source checkout only) on
Pick-v0 through an in-process line, one env step per send, and films it from beyond the
table's far edge: the feeder on the left, the targets on the right, the arm behind them. A
frame every `every` env steps is a time lapse (the slow approaches are most of the time).
"""
from __future__ import annotations

from pathlib import Path

import gymnasium
import numpy as np
import pybullet as p

from rhino_gym.envs.line import EnvLine
from rhino_gym.render import draw_status, save_gif

EYE = (0.74, -0.06, 0.46)  # m: the demo camera, beyond the table's far edge
LOOK_AT = (0.21, -0.01, 0.11)
FOV = 52.0  # degrees, vertical


def _reference():
    try:
        from rhino_gym.projects.pick.reference import solution
    except ImportError:
        raise SystemExit("the pick demo runs the PICK reference solution, which ships only in "
                         "the source checkout (projects/pick/reference)") from None
    return solution


class FilmingLine(EnvLine):
    """An EnvLine that keeps a captioned frame every `every` steps."""

    def __init__(self, env: gymnasium.Env, every: int, size: tuple[int, int], seed: int) -> None:
        super().__init__(env)
        self.every, self.size, self.seed = every, size, seed
        self.frames: list[np.ndarray] = []
        self.film()

    def send(self, commands: str) -> bytes:
        reply = super().send(commands)
        if self.steps % self.every == 0:
            self.film()
        return reply

    def film(self) -> None:
        world = self.env.unwrapped.rig.world
        width, height = self.size
        view = p.computeViewMatrix(EYE, LOOK_AT, [0, 0, 1], physicsClientId=world.client)
        projection = p.computeProjectionMatrixFOV(FOV, width / height, 0.05, 5.0,
                                                  physicsClientId=world.client)
        _, _, rgba, _, _ = p.getCameraImage(width, height, view, projection,
                                            renderer=p.ER_TINY_RENDERER,
                                            physicsClientId=world.client)
        frame = np.asarray(rgba, np.uint8).reshape(height, width, 4)[..., :3]
        info = self.info or {}
        placed = sum(info.get("filled", []))
        held = info.get("held")
        caption = (f"PICK seed {self.seed}  t={self.env.unwrapped.rig.time:5.1f}s  "
                   f"placed {placed}/3" + (f"  holding {held}" if held else ""))
        self.frames.append(draw_status(frame, caption))


def main(out_path: str | Path = "out/pick_demo.gif", seed: int = 0, every: int = 12,
         size: tuple[int, int] = (320, 240), fps: int = 12) -> Path:
    """Run the reference on seed `seed` and write the GIF; returns its path."""
    from rhino_gym.projects.pick.checker import job

    solution = _reference()
    env = gymnasium.make("RhinoGym/Pick-v0")
    try:
        env.reset(seed=seed)
        text, context = job(seed)
        line = FilmingLine(env, every, size, seed)
        solution.pick(line, text)
        for _ in range(int(fps)):  # hold the last picture a second
            line.film()
        info = line.info
    finally:
        env.close()
    path = save_gif(line.frames, out_path, fps=fps)
    verdict = "done" if info.get("is_success") else "NOT done"
    print(f"PICK seed {seed} ({context['arrangement']}): {verdict} at {info.get('time', 0):.1f} s "
          f"of sim time, {len(line.frames)} frames")
    print(f"GIF of the run: {Path(path).resolve()}")
    return Path(path)


if __name__ == "__main__":
    main()
