"""THREAD's measures: the reference (straight lines by bounded deviation) on 50 seeds.

The reference program (projects/thread/reference) runs in-process on the
grader's own SimDevice on each seed's board (rhino_gym.grading.inprocess: the
task watching every servo period, each command's line time counted). The
figures: how many seeds it threads in order with no touch (and full marks),
the worst distance of the true tool tip from the line through an opening
while the rod's tip is near its plane (the grade's measure), the sim time to
the last opening, and the wall time per seed. `--joint` also runs the wrong
program of tests/submissions (joint-space moves between the lines' ends) for
comparison.

    python benchmarks/thread.py [--seeds 50] [--joint]
"""
from __future__ import annotations

import argparse
import importlib.util
import time
from pathlib import Path

import numpy as np

from _results import write_results
from rhino_gym.grading.inprocess import grade_in_process
from rhino_gym.projects.thread import checker

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "benchmarks" / "results" / "thread.json"


def load(path: Path, name: str):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def joint_program(folder: Path):
    """The reference with tests/submissions/thread_joint_moves.tail.py appended."""
    reference = (REPO / "projects/thread/reference/solution.py").read_text()
    body, main, entry = reference.partition('\nif __name__ == "__main__":')
    path = folder / "thread_joint_moves.py"
    path.write_text(body + (REPO / "tests/submissions/thread_joint_moves.tail.py").read_text()
                    + main + entry)
    return load(path, "thread_joint_moves")


def figures(program, seeds: int) -> dict:
    rows = []

    def keep(device, context):
        rig, tracker = device.rig, device.judge.tracker
        tips = np.array(rig.record.tips)
        openings = [checker.parse_opening(text) for text in context["openings"]]
        strays = [checker.deviation(tips, openings[k], when) for k, when in enumerate(tracker.threaded)]
        rows[-1].update(threaded=tracker.next, touches=len(tracker.touches),
                        touched_frames=len({t.opening for t in tracker.touches}),
                        worst_cm=max((s for s in strays if s is not None), default=None),
                        done_s=tracker.threaded[-1] if tracker.complete else None)

    for seed in range(seeds):
        rows.append({"seed": seed})
        started = time.perf_counter()
        report = grade_in_process("thread", program, seed, keep=keep)
        rows[-1].update(score=report.score, wall_s=time.perf_counter() - started)
    clean = [r for r in rows if r["threaded"] == checker.OPENINGS and r["touches"] == 0]
    worst = [r["worst_cm"] for r in rows if r["worst_cm"] is not None]
    done = [r["done_s"] for r in rows if r["done_s"] is not None]
    return {
        "seeds": seeds,
        "threaded_without_contact": len(clean),
        "full_marks": sum(r["score"] == 10 for r in rows),
        "seeds_with_a_touch": sum(r["touches"] > 0 for r in rows),
        "frames_touched": sum(r["touched_frames"] for r in rows),
        "worst_tip_deviation_cm": max(worst) if worst else None,
        "median_worst_tip_deviation_cm": float(np.median(worst)) if worst else None,
        "mean_time_to_thread_all_s": float(np.mean(done)) if done else None,
        "longest_time_to_thread_all_s": max(done) if done else None,
        "mean_wall_time_per_seed_s": float(np.mean([r["wall_s"] for r in rows])),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--joint", action="store_true",
                        help="also run the joint-space-move program for comparison")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    started = time.perf_counter()
    reference = load(REPO / "projects/thread/reference/solution.py", "thread_reference")
    result = {"reference": figures(reference, args.seeds),
              "measure": f"tool tip from the line through each opening while the rod's tip is "
                         f"within {checker.NEAR_BEFORE:g} cm before its plane to "
                         f"{checker.NEAR_AFTER:g} cm past it, at the servo rate (60 Hz)",
              "target": "every seed threaded in order without a touch, deviation <= "
                        f"{checker.STRAIGHT_FULL} cm"}
    ref = result["reference"]
    result["target_met"] = (ref["threaded_without_contact"] == args.seeds
                            and ref["worst_tip_deviation_cm"] <= checker.STRAIGHT_FULL)
    print(f"THREAD reference: {ref['threaded_without_contact']}/{args.seeds} threaded without a "
          f"touch ({ref['full_marks']} full marks); worst tip deviation "
          f"{ref['worst_tip_deviation_cm']:.3f} cm (median of the seeds' worst "
          f"{ref['median_worst_tip_deviation_cm']:.3f}); all threaded in "
          f"{ref['mean_time_to_thread_all_s']:.1f} s of sim time on average "
          f"(longest {ref['longest_time_to_thread_all_s']:.1f}); "
          f"{ref['mean_wall_time_per_seed_s']:.2f} s wall per seed")
    if args.joint:
        import tempfile

        with tempfile.TemporaryDirectory() as folder:
            joint = figures(joint_program(Path(folder)), args.seeds)
        result["joint_space_moves"] = joint
        print(f"joint-space moves: {joint['threaded_without_contact']}/{args.seeds} without a touch; "
              f"{joint['seeds_with_a_touch']} seeds touched ({joint['frames_touched']} frames); worst "
              f"tip deviation {joint['worst_tip_deviation_cm']:.3f} cm")
    result["wall_seconds"] = round(time.perf_counter() - started, 1)
    write_results(result, args.out)


if __name__ == "__main__":
    main()
