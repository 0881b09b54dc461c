"""`rhino-gym demo thread`: a GIF of the THREAD reference passing the rod through the openings.

The reference program (projects/thread/reference: straight lines by bounded
deviation, streamed as relative moves) runs in-process on the grader's kind of
SimDevice for Thread-v0 (fast mode, line time counted, the task watching every
servo period) over a DeviceLine; the device's after_period hook draws a frame
every few periods from a camera aimed at the board, with a caption of the sim
time, the openings threaded and the touches.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as p

from rhino_gym.render import draw_status, save_gif
from rhino_gym.serial.device import SimDevice
from rhino_gym.serial.inprocess import DeviceLine

CM = 0.01
SIZE = (320, 240)  # GIF pixels: small enough for a few hundred KB
EYE = np.array([-10.0, -50.0, 65.0])  # cm: the camera, behind and to the right of the base
FRAME_EVERY = 15  # servo periods between frames (0.25 s of sim time)
FPS = 10  # the GIF plays at 2.5 times the sim's speed


def _reference():
    try:
        from rhino_gym.projects.thread.reference import solution
    except ImportError:
        raise SystemExit("the thread demo runs the THREAD reference solution, which ships only in "
                         "the source checkout (projects/thread/reference): run it from there") from None
    return solution


def _camera(task) -> tuple[list, list]:
    """View and projection matrices looking down at the board from above the arm's right
    shoulder, so every frame shows its hole and the rod is seen going in."""
    centres = np.array([opening.centre for opening in task.board.openings])
    target = centres.mean(axis=0) * CM
    cid = task.rig.world.client
    view = p.computeViewMatrix(list(EYE * CM), list(target), [0, 0, 1], physicsClientId=cid)
    projection = p.computeProjectionMatrixFOV(42, SIZE[0] / SIZE[1], 0.05, 5.0, physicsClientId=cid)
    return view, projection


def _frame(task, view, projection) -> np.ndarray:
    width, height = SIZE
    _, _, rgba, _, _ = p.getCameraImage(width, height, view, projection, renderer=p.ER_TINY_RENDERER,
                                        physicsClientId=task.rig.world.client)
    image = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[..., :3]
    tracker = task.tracker
    caption = (f"THREAD t={task.rig.time:5.1f}s  threaded {tracker.next}/{len(tracker.openings)}"
               f"  touches {len(tracker.touches)}")
    return draw_status(np.ascontiguousarray(image), caption)


def run(seed: int = 0) -> tuple[list[np.ndarray], object]:
    """The reference on `seed`'s board: the frames, and the task as it ended."""
    from rhino_gym.projects.thread import checker

    solution = _reference()
    device = SimDevice.for_env("RhinoGym/Thread-v0", seed=seed, mode="fast")
    try:
        task = device.judge
        view, projection = _camera(task)
        frames = [_frame(task, view, projection)]
        periods = [0]

        def draw() -> None:
            periods[0] += 1
            if periods[0] % FRAME_EVERY == 0:
                frames.append(_frame(task, view, projection))

        device.after_period = draw
        line = DeviceLine(device)
        solution.thread(line, checker.job(seed)[0])
        line.wait(1.0)
        return frames, task
    finally:
        device.close()


def main(out_path: str | Path = "out/thread_demo.gif", seed: int = 0) -> Path:
    """Write the GIF of the reference threading `seed`'s board; returns its path."""
    frames, task = run(seed)
    path = save_gif(frames, out_path, fps=FPS)
    tracker = task.tracker
    verdict = "threaded" if task.is_success() else "NOT threaded"
    print(f"THREAD seed {seed}: {verdict} ({tracker.next} of {len(tracker.openings)}, "
          f"{len(tracker.touches)} touches); GIF of {len(frames)} frames: {Path(path).resolve()}")
    return Path(path)


if __name__ == "__main__":
    import sys

    main(*sys.argv[1:2])
