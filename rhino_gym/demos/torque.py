"""`rhino-gym demo torque`: the chapter 7 controllers on the planar arm, as pictures.

Replays the torques the TORQUE reference controllers (projects/torque/reference: single-axis
PID, PD plus gravity, computed torque) gave in closed loop on the PyBullet arm, step for
step, and draws what a student would rather look at than read: the three step responses on
one figure, computed torque's tracking error over time, the phase portrait of the unforced
arm near its equilibria, and a GIF of the arm under PD-gravity (docs/torque_*.png,
docs/torque_pd_gravity.gif). The chapter library has PD-gravity
(rhino_gym.dynamics.control) but not the other two, whose code is the project's answer; the
arm's start and goal are fixed, so there is one recording, seed 0.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from rhino_gym.demos.recording import load, report_outcome
from rhino_gym.render import save_gif
from rhino_gym.sim import TorqueArm
from rhino_gym.trajectory import quintic

ROBOT = "planar2"
START = np.array([-math.pi / 2 - 0.6, 0.5])  # rad: left of hanging down, elbow bent
GOAL = np.array([-math.pi / 2 + 0.5, -0.4])
PERIOD = 0.005  # s between controller calls
SECONDS = 3.0  # each run
QUINTIC_SECONDS = 1.5  # computed torque tracks a quintic from START to GOAL this long
CONTROLLERS = ("pid", "pd_gravity", "computed_torque")
FILMED = "pd_gravity"
FRAME_EVERY = 8  # controller steps between frames

TorqueAt = Callable[[int, float, np.ndarray, np.ndarray], Sequence[float]]


def reference_path():
    """The quintic computed torque tracks (q, q', q'' at t)."""
    return quintic(START, GOAL, QUINTIC_SECONDS)


def drive(arm: TorqueArm, torque_at: TorqueAt, frames: list | None = None
          ) -> tuple[np.ndarray, np.ndarray]:
    """One closed-loop run from START: torque_at(step, t, q, q') every PERIOD for SECONDS;
    the times and q after each step (a frame every FRAME_EVERY steps into `frames`)."""
    arm.reset(START)
    times, qs = [], []
    step = 0
    while arm.time < SECONDS - 1e-9:
        q, qd = arm.state()
        arm.step(np.asarray(torque_at(step, arm.time, q, qd)), PERIOD)
        times.append(arm.time)
        qs.append(arm.state()[0])
        if frames is not None and step % FRAME_EVERY == 0:
            frames.append(arm.view_image(240, 240))
        step += 1
    return np.array(times), np.array(qs)


def replay(arm: TorqueArm, recording: dict, frames: list | None = None
           ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every controller's recorded run on `arm`, in order, its torques given again step by
    step: {controller: (times, q)} (frames of the FILMED one into `frames`)."""
    runs = {}
    for name in CONTROLLERS:
        torques = recording["torques"][name]
        runs[name] = drive(arm, lambda step, t, q, qd: torques[step],
                           frames if name == FILMED else None)
    return runs


def outcome(runs: dict[str, tuple[np.ndarray, np.ndarray]]) -> dict:
    """What the demo reports of the runs: each controller's last q (rad)."""
    return {name: [float(v) for v in q[-1]] for name, (_, q) in runs.items()}


def verdict(seed: int, result: dict) -> str:
    errors = ", ".join(f"{name.replace('_', '-')} " + " ".join(
        f"{math.degrees(goal - value):+.2f}" for value, goal in zip(q, GOAL))
        for name, q in result.items())
    return f"TORQUE seed {seed}: {SECONDS:g} s each; last error from the goal (deg): {errors}"


def run(out: Path, seed: int, quiet: bool) -> list[Path]:
    """Write the plots and the GIF into the folder `out`; return their paths."""
    recording = load("torque", seed)
    try:
        import matplotlib
    except ImportError:
        raise SystemExit("rhino-gym demo torque draws with matplotlib: "
                         "pip install matplotlib (or 'rhino-gym[rtb]')") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    arm = TorqueArm(ROBOT)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    try:
        frames: list = []
        runs = replay(arm, recording, frames)
        fig, axes = plt.subplots(2, 1, figsize=(7, 5.5), dpi=110, sharex=True)
        for name, style in (("pid", "-"), ("pd_gravity", "--")):
            times, q = runs[name]
            for joint, ax in enumerate(axes):
                ax.plot(times, np.degrees(q[:, joint]), style, label=name.replace("_", "-"))
        path = reference_path()
        times, q = runs["computed_torque"]
        ref = np.array([path.position(t) for t in times])
        for joint, ax in enumerate(axes):
            ax.plot(times, np.degrees(q[:, joint]), ":", label="computed torque (quintic)")
            ax.axhline(math.degrees(GOAL[joint]), color="grey", lw=0.8)
            ax.set_ylabel(f"q{joint + 1} (deg)")
        axes[0].legend(fontsize=8)
        axes[0].set_title("Planar arm: step responses and a tracked quintic")
        axes[1].set_xlabel("time (s)")
        fig.tight_layout()
        paths.append(out / "torque_step_responses.png")
        fig.savefig(paths[-1])
        plt.close(fig)

        fig, ax = plt.subplots(figsize=(7, 3.2), dpi=110)
        ax.plot(times, np.degrees(q - ref))
        ax.set_xlabel("time (s)")
        ax.set_ylabel("tracking error (deg)")
        ax.set_title("Computed torque: error while tracking the quintic")
        ax.legend(["q1", "q2"])
        fig.tight_layout()
        paths.append(out / "torque_tracking_error.png")
        fig.savefig(paths[-1])
        plt.close(fig)

        fig, ax = plt.subplots(figsize=(5.5, 4.5), dpi=110)
        for offset in (0.2, 0.5, 0.9, 1.4):  # the unforced arm released near hanging down
            arm.reset([-math.pi / 2 + offset, 0.0])
            trace = []
            while arm.time < 3.0:
                arm.step([0.0, 0.0], 0.005)
                q, qd = arm.state()
                trace.append((q[0], qd[0]))
            trace = np.array(trace)
            ax.plot(np.degrees(trace[:, 0]), np.degrees(trace[:, 1]), lw=0.9)
        ax.plot([-90], [0], "ko", label="hanging down (stable)")
        ax.legend(fontsize=8, loc="upper right")
        ax.set_xlabel("q1 (deg)")
        ax.set_ylabel("q1' (deg/s)")
        ax.set_title("Unforced arm near its stable equilibrium (hanging down)")
        fig.tight_layout()
        paths.append(out / "torque_phase_portrait.png")
        fig.savefig(paths[-1])
        plt.close(fig)

        paths.append(save_gif(frames, out / "torque_pd_gravity.gif", fps=25))
    finally:
        arm.close()
    result = outcome(runs)
    report_outcome(recording, result, verdict(seed, result))
    return paths
