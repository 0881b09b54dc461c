"""PICK's measures: the reference (projects/pick/reference) on 50 seeds, in-process on the
grader's own SimDevice and judge (rhino_gym.grading.inprocess), without the sandbox.

For each seed: the grade, the cycle time (sim seconds from the start to every target filled
and the arm clear), the tool tip's fastest near the part and between the parts (from the
encoder counts, 0.25 s windows; "between" while carrying a part), how far each block came to
rest from its target, and the
wall time. Rows and stacks are counted apart.

    python benchmarks/pick.py [--seeds 50]
"""
from __future__ import annotations

import argparse
import importlib.util
import time
from pathlib import Path

import numpy as np

from _results import write_results
from rhino_gym.grading.inprocess import grade_in_process
from rhino_gym.projects.pick import checker

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "benchmarks" / "results" / "pick.json"


def reference():
    spec = importlib.util.spec_from_file_location("pick_reference",
                                                  REPO / "projects/pick/reference/solution.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def figures(seeds: int) -> dict:
    program, rows = reference(), []
    for seed in range(seeds):
        kept: dict = {}

        def keep(device, context):
            rig, task = device.rig, device.judge
            times, tips, grip, speeds = checker.tip_speeds(rig)
            near = checker.near_part(times, tips, grip, task.feeder.pick_centre,
                                     context["targets"], task.fill_times)
            kept["near"] = float(speeds[near].max())
            kept["between"] = float(speeds[~near & (grip >= checker.GRIP_CLOSED)].max())
            kept["misses"] = [float(np.linalg.norm(task.centre(name) - np.array(t[:3])))
                              for name, t in zip(task.on_targets(), context["targets"])
                              if name is not None]
            kept["arrangement"] = context["arrangement"]
            kept["sim"] = rig.time

        start = time.perf_counter()
        report = grade_in_process("pick", program, seed, keep=keep)
        wall = time.perf_counter() - start
        cycle = next(t for t in report.tests if t.name == checker.CYCLE).output
        done = float(cycle.split("t = ")[1].split(" s")[0]) if "Job done" in cycle else None
        rows.append({"seed": seed, "score": report.score, "arrangement": kept["arrangement"],
                     "cycle_s": done, "near_cm_s": kept["near"], "between_cm_s": kept["between"],
                     "worst_miss_cm": max(kept["misses"], default=None), "sim_s": kept["sim"],
                     "wall_s": wall})
        print(f"seed {seed:2d} {kept['arrangement']:5s} {report.score:4.1f}/10 cycle "
              f"{done if done is None else round(done, 1)} s, near {kept['near']:.2f} cm/s, "
              f"between {kept['between']:.2f} cm/s, {wall:.2f} s wall")
    cycles = [r["cycle_s"] for r in rows if r["cycle_s"] is not None]
    by_kind = {kind: [r["cycle_s"] for r in rows if r["arrangement"] == kind and r["cycle_s"]]
               for kind in ("row", "stack")}
    return {
        "seeds": seeds,
        "success": sum(r["cycle_s"] is not None for r in rows),
        "full_marks": sum(r["score"] == 10 for r in rows),
        "rows": len(by_kind["row"]), "stacks": len(by_kind["stack"]),
        "mean_cycle_s": float(np.mean(cycles)) if cycles else None,
        "cycle_s_range": [min(cycles), max(cycles)] if cycles else None,
        "mean_cycle_s_row": float(np.mean(by_kind["row"])) if by_kind["row"] else None,
        "mean_cycle_s_stack": float(np.mean(by_kind["stack"])) if by_kind["stack"] else None,
        "fastest_near_part_cm_s": max(r["near_cm_s"] for r in rows),
        "slowest_peak_between_cm_s": min(r["between_cm_s"] for r in rows),
        "worst_block_miss_cm": max(r["worst_miss_cm"] for r in rows if r["worst_miss_cm"] is not None),
        "mean_wall_s_per_seed": float(np.mean([r["wall_s"] for r in rows])),
        "limits": {"near_part_cm_s": checker.SLOW_LIMIT, "between_cm_s": checker.FAST_MIN,
                   "cycle_full_s": checker.CYCLE_FULL, "placed_within_cm": 0.75},
        "per_seed": rows,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50)
    args = parser.parse_args()
    start = time.perf_counter()
    result = figures(args.seeds)
    result["wall_seconds"] = time.perf_counter() - start
    write_results(result, OUT)
    print(f"PICK: {result['success']}/{result['seeds']} done ({result['full_marks']} full marks), "
          f"mean cycle {result['mean_cycle_s']:.1f} s, {result['wall_seconds']:.0f} s wall")


if __name__ == "__main__":
    main()
