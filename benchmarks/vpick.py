"""VPICK's reference on 50 seeds: how often it succeeds, how long it takes in sim and wall time.

Each seed runs the reference program (projects/vpick/reference) in-process over the grader's
own SimDevice (fast mode, the line's time per character, the grading profile of environment
commands), through rhino_gym.grading.inprocess.grade_in_process; the figures are the grade,
the task's success test, the named block's final distance from the target, the tries the
program needed (it looks again from home after each), drops, and the sim and wall time of
each run.

    python benchmarks/vpick.py [--seeds 50]
"""
from __future__ import annotations

import argparse
import contextlib
import importlib.util
import io
import time
from pathlib import Path

import numpy as np

from _results import write_results
from rhino_gym.grading.inprocess import grade_in_process

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "benchmarks" / "results" / "vpick.json"


def reference():
    spec = importlib.util.spec_from_file_location("vpick_reference",
                                                  REPO / "projects/vpick/reference/solution.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run(seeds: int) -> dict:
    program, rows = reference(), []
    start = time.perf_counter()
    for seed in range(seeds):
        kept: dict = {}

        def keep(device, context) -> None:
            task = device.judge
            kept.update(sim_time=float(device.rig.time), success=bool(task.is_success()),
                        block=task.block, miss=float(task.placement()[0]),
                        dropped=task.dropped_at is not None, moved=max(task.moved().values()))

        began = time.perf_counter()
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):
            report = grade_in_process("vpick", program, seed, keep=keep)
        wall = time.perf_counter() - began
        tries = printed.getvalue().count("from the target after try")
        rows.append({"seed": seed, "score": float(report.score), "wall_s": round(wall, 3),
                     "tries": tries, **{k: (round(v, 4) if isinstance(v, float) else v)
                                        for k, v in kept.items()}})
    total = time.perf_counter() - start
    by_block = {name: sum(r["block"] == name for r in rows) for name in ("bar", "cube", "small")}
    return {
        "seeds": seeds,
        "success": int(sum(r["success"] for r in rows)),
        "full_marks": int(sum(r["score"] == 10 for r in rows)),
        "mean_score": float(np.mean([r["score"] for r in rows])),
        "named_blocks": by_block,
        "placement_error_cm": {"mean": float(np.mean([r["miss"] for r in rows])),
                               "max": float(max(r["miss"] for r in rows))},
        "worst_other_block_moved_cm": float(max(r["moved"] for r in rows)),
        "runs_needing_a_second_try": int(sum(r["tries"] > 1 for r in rows)),
        "drops": int(sum(r["dropped"] for r in rows)),
        "sim_time_s": {"mean": float(np.mean([r["sim_time"] for r in rows])),
                       "max": float(max(r["sim_time"] for r in rows))},
        "wall_time_s": {"total": round(total, 2), "mean_per_seed": round(total / seeds, 3),
                        "max_per_seed": float(max(r["wall_s"] for r in rows))},
        "runs": rows,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50)
    args = parser.parse_args()
    result = run(args.seeds)
    print(f"VPICK reference, {result['seeds']} seeds: {result['success']} successes, "
          f"{result['full_marks']} full marks (mean {result['mean_score']:.2f} / 10)")
    print(f"  named: {result['named_blocks']}; placement error mean "
          f"{result['placement_error_cm']['mean']:.2f} cm, max {result['placement_error_cm']['max']:.2f} cm; "
          f"{result['runs_needing_a_second_try']} runs needed a second try, {result['drops']} drops")
    sim, wall = result["sim_time_s"], result["wall_time_s"]
    print(f"  sim time mean {sim['mean']:.1f} s (max {sim['max']:.1f} s); wall {wall['total']:.1f} s "
          f"in all, {wall['mean_per_seed']:.2f} s a seed (max {wall['max_per_seed']:.2f} s)")
    write_results(result, OUT)


if __name__ == "__main__":
    main()
