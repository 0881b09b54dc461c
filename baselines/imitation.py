"""Behaviour cloning + DAgger of every setup's expert, judged on 20 fresh seeds: the BC rows.

    python baselines/imitation.py                         # every setup with an expert
    python baselines/imitation.py --env RhinoGym/RateGoal-v0 --seed 1
    python baselines/imitation.py --report                # the table from the models on disk

Each row is `rhino-gym train ID --algo bc --seed S` (rhino_gym.agents.imitate.clone with
hyperparams/bc.yml's settings): its model goes to out/train/<setup>_bc/seed<S>/ (not in
git), its model.json holds the run's settings, rounds and evaluation, and
`rhino-gym evaluate out/train/<setup>_bc/seed<S> ID` reproduces the success. This script
gathers those model.json files into baselines/results/imitation.json, prints the table and
puts it between baselines/README.md's imitation markers (`--report` only gathers, for runs
made with `rhino-gym train`).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "imitation.json"
README = HERE / "README.md"
MARKERS = ("<!-- imitation:start -->", "<!-- imitation:end -->")
MODELS = Path("out") / "train"


def model_dir(env_id: str, seed: int) -> Path:
    from rhino_gym.agents.train import slug

    return MODELS / f"{slug(env_id)}_bc" / f"seed{seed}"


def row(meta: dict) -> dict:
    """One table row from a model.json that `clone` wrote."""
    rounds = meta["rounds"]
    evaluation = meta["evaluation"] or {}
    return {"env_id": meta["env_id"], "seed": meta["seed"], "method": meta["method"],
            "dagger_rounds": len(rounds) - 1, "labelled_steps": meta["labelled_steps"],
            "chosen_round": meta.get("chosen_round", len(rounds) - 1),
            "policy_successes": [r.get("policy_successes") for r in rounds],
            "demo_episodes": rounds[0]["episodes"], "wall_seconds": meta["wall_seconds"],
            "success_rate": evaluation.get("success_rate"),
            "episodes": evaluation.get("episodes"), "mean_return": evaluation.get("mean_return"),
            "std_return": evaluation.get("std_return"),
            "failed_seeds": evaluation.get("failed_seeds", []),
            "learner_successes_by_round": [r.get("learner_successes") for r in rounds[1:]],
            "settings": meta["settings"]}


def table(rows: list[dict]) -> str:
    """One line a setup: its seeds' successes side by side, their mean and spread."""
    import statistics

    lines = ["| setup | method | seeds | labelled steps | wall a seed | success a seed (20 fresh seeds each) | mean ± sd | return |",
             "|---|---|---:|---:|---:|---|---:|---:|"]
    by_setup: dict[str, list[dict]] = {}
    for r in rows:
        by_setup.setdefault(r["env_id"], []).append(r)
    for env_id, group in by_setup.items():
        group = sorted(group, key=lambda r: r["seed"])
        rates = [r["success_rate"] for r in group]
        spread = statistics.pstdev(rates) if len(rates) > 1 else 0.0
        rounds = sorted({r["dagger_rounds"] for r in group})
        demos = sorted({r["demo_episodes"] for r in group})
        method = (f"BC ({'/'.join(map(str, demos))} demos) + "
                  f"{'/'.join(map(str, rounds))} DAgger rounds")
        if any((r.get("settings") or {}).get("anneal") for r in group):
            method += ", rate annealed"
        steps = "/".join(f"{r['labelled_steps']:,}" for r in group)
        wall = statistics.mean(r["wall_seconds"] for r in group) / 60
        each = ", ".join(f"{rate:.0%}" for rate in rates)
        ret = statistics.mean(r["mean_return"] for r in group)
        lines.append(f"| `{env_id}` | {method} | {len(group)} | {steps} | {wall:.0f} min | {each} | "
                     f"{statistics.mean(rates):.0%} ± {spread:.0%} | {ret:.2f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--env", action="append", help="setup ids (default: every expert's)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--report", action="store_true", help="only gather the models on disk")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    from rhino_gym.experts import EXPERTS

    envs = args.env or list(EXPERTS)
    if not args.report:
        import torch

        from rhino_gym.agents.imitate import clone

        torch.set_num_threads(1)
        for env_id in envs:
            result = clone(env_id, args.seed, model_dir(env_id, args.seed))
            print(f"{env_id}: {result.evaluation['success_rate']:.0%} in "
                  f"{result.wall_seconds:.0f} s", flush=True)
    rows = []
    for env_id in EXPERTS:
        for path in sorted(model_dir(env_id, 0).parent.glob("seed*/model.json")):
            rows.append(row(json.loads(path.read_text())))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(rows, indent=2) + "\n")
    print(table(rows))
    if args.out == RESULTS:
        write_readme(table(rows))
    return rows


def write_readme(text: str, readme: Path = README) -> None:
    """The table between baselines/README.md's imitation markers."""
    page = readme.read_text()
    head, rest = page.split(MARKERS[0], 1)
    _, tail = rest.split(MARKERS[1], 1)
    readme.write_text(f"{head}{MARKERS[0]}\n{text}\n{MARKERS[1]}{tail}")


if __name__ == "__main__":
    main()
