"""Chapter 6's measures: the RATE reference on 50 seeds and the STIFF law at 50 poses.

RATE: the reference rate controller (projects/rate/reference) runs in-process
on the grader's own SimDevice (fast mode: each command's characters take their
time on the line) on each seed's hidden path, transit and singular chord,
through rhino_gym.grading.inprocess.grade_in_process; the figures are
the worst distance of the true tool tip from the path at the servo rate, the
speed over 0.5 s windows, and the full grade. STIFF: at 50 comfortable poses
a 10 N force in a random direction comes on at the tool tip; the tip's
measured deflection is compared with J K^-1 J^T F. `--picture` draws the
tracked path against the planned one and the tracking error over time.

    python benchmarks/chapter6.py [--seeds 50] [--picture docs/rate_tracking.png]
"""
from __future__ import annotations

import argparse
import importlib.util
import time
from pathlib import Path

import numpy as np

from _results import write_results
from rhino_gym.envs.stiff import comfortable_pose
from rhino_gym.grading.inprocess import grade_in_process
from rhino_gym.kinematics import deflection
from rhino_gym.projects.rate import checker as rate
from rhino_gym.projects.stiff.checker import measure
from rhino_gym.robots import load_robot
from rhino_gym.sim import Rig

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "benchmarks" / "results" / "chapter6.json"


def reference():
    spec = importlib.util.spec_from_file_location("rate_reference",
                                                  REPO / "projects/rate/reference/solution.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def rate_figures(seeds: int) -> tuple[dict, dict]:
    program, rows, kept = reference(), [], {}

    def keep(device, context):
        kept["tips"], kept["paths"] = np.array(device.rig.record.tips), context["paths"]

    for seed in range(seeds):
        report = grade_in_process("rate", program, seed, keep=keep if seed == 0 else None)
        if seed == 0:
            kept["report"] = report
        tests = {t.name: t.output.splitlines()[0] for t in report.tests}
        worst = float(tests[rate.TRACK].split(": ")[1].split(" cm")[0])
        low, high = (float(v) for v in tests[rate.SPEED].split("ran from ")[1].split(" cm/s")[0].split(" to "))
        rows.append({"seed": seed, "score": report.score, "worst_cm": worst, "speed_low": low,
                     "speed_high": high})
    result = {
        "seeds": seeds,
        "full_marks": sum(r["score"] == 10 for r in rows),
        "worst_tracking_error_cm": max(r["worst_cm"] for r in rows),
        "median_worst_tracking_error_cm": float(np.median([r["worst_cm"] for r in rows])),
        "speed_window_cm_s": [min(r["speed_low"] for r in rows), max(r["speed_high"] for r in rows)],
        "target": "tracking error <= 0.2 cm at 5 cm/s on every seed",
        "target_met": all(r["worst_cm"] <= 0.2 for r in rows),
    }
    return result, kept


def stiff_figures(poses: int, seed: int = 1) -> dict:
    robot, rng, errors, sizes = load_robot(), np.random.default_rng(seed), [], []
    rig = Rig(robot)
    try:
        for _ in range(poses):
            q = comfortable_pose(rng, robot)
            direction = rng.normal(size=3)
            force = 10.0 * direction / np.linalg.norm(direction)
            measured, _ = measure(rig, q, force)
            predicted = deflection(q, force, robot)
            sizes.append(float(np.linalg.norm(predicted)))
            errors.append(float(np.linalg.norm(measured - predicted)))
    finally:
        rig.close()
    relative = np.array(errors) / np.array(sizes)
    one_count = 0.1135 * np.pi / 180 * 45.72  # cm: one count of E at full reach
    return {"poses": poses, "force_newtons": 10.0,
            "deflection_cm": [min(sizes), max(sizes)],
            "worst_relative_error": float(relative.max()),
            "median_relative_error": float(np.median(relative)),
            "worst_error_cm": float(max(errors)),
            "within_10_percent_or_one_count": int(np.sum((relative <= 0.10) | (np.array(errors) <= one_count))),
            "target": f"measured within 10% (or one count's worth, {one_count:.3f} cm) of J K^-1 J^T F"}


def picture(kept: dict, out: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tips, paths = kept["tips"], [rate.parse_path(p) for p in kept["paths"]]
    phases = rate.phases(tips, paths)
    fig, (top, error) = plt.subplots(1, 2, figsize=(11, 4.6))
    names = ("the task's path", "transit", "chord past the base axis")
    colours = ("tab:blue", "tab:grey", "tab:red")
    for (first, last, _), path, name, colour in zip(phases, paths, names, colours):
        planned = path.point(np.linspace(0, path.length, 400))
        top.plot(planned[:, 0], planned[:, 1], "--", color=colour, lw=1, label=f"planned: {name}")
        top.plot(tips[first:last, 1], tips[first:last, 2], color=colour, lw=2, alpha=0.6)
        distance = path.closest(tips[first:last, 1:])[1] * 10  # mm
        error.plot(tips[first:last, 0], distance, color=colour, label=name)
    top.plot([0], [0], "k+", ms=12)
    top.annotate("base axis", (0, 0), textcoords="offset points", xytext=(6, -12))
    top.set(xlabel="x (cm)", ylabel="y (cm)", title="Tool tip seen from above: planned (dashed), "
            "tracked (solid)", aspect="equal")
    top.legend(fontsize=8, loc="best")
    error.axhline(2.0, color="k", lw=0.8, ls=":")
    error.annotate("0.2 cm: RATE's full-credit tolerance", (0.02, 0.93), xycoords="axes fraction", fontsize=8)
    error.set(xlabel="sim time (s)", ylabel="distance from the path (mm)",
              title="Tracking error at the servo rate (60 Hz)")
    error.legend(fontsize=8)
    fig.suptitle("RATE reference, seed 0: 5 cm/s, damped least squares, steps scaled to the motors' speed")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"picture written to {out}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--poses", type=int, default=50)
    parser.add_argument("--picture", type=Path)
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    started = time.perf_counter()
    rate_result, kept = rate_figures(args.seeds)
    print(f"RATE reference: {rate_result['full_marks']}/{args.seeds} full marks; worst tracking error "
          f"{rate_result['worst_tracking_error_cm']:.3f} cm (median of the seeds' worst "
          f"{rate_result['median_worst_tracking_error_cm']:.3f}); speed over 0.5 s windows "
          f"{rate_result['speed_window_cm_s'][0]:.2f}-{rate_result['speed_window_cm_s'][1]:.2f} cm/s")
    stiff_result = stiff_figures(args.poses)
    print(f"STIFF: at {args.poses} poses, 10 N: measured deflection {stiff_result['deflection_cm'][0]:.2f}-"
          f"{stiff_result['deflection_cm'][1]:.2f} cm, worst error {stiff_result['worst_relative_error']:.1%} "
          f"(median {stiff_result['median_relative_error']:.1%}) of J K^-1 J^T F; "
          f"{stiff_result['within_10_percent_or_one_count']}/{args.poses} within 10% or one count")
    if args.picture:
        picture(kept, args.picture)
    write_results({"rate": rate_result, "stiff": stiff_result,
                   "wall_seconds": time.perf_counter() - started}, args.out)


if __name__ == "__main__":
    main()
