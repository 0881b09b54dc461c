"""Reach's models judged at the lab's own accuracy, 0.5 cm, beside the 1 cm they trained for.

    python baselines/lab_accuracy.py         # after baselines/run.py --env RhinoGym/Reach-v0
    python baselines/lab_accuracy.py --bc    # after baselines/imitation.py (ReachGoal-v0's clones)

The models train with `distance_threshold=1.0` (sac.yml says why); the INVKIN lab
asks 0.5 cm. Each seed's model is evaluated again on the same 20 fresh seeds with
the threshold at 0.5 cm (an episode then ends only within 0.5 cm), and the figures
go to baselines/results/reach-v0_sac/lab_accuracy.json (the SAC models) or
baselines/results/imitation_lab_accuracy.json (the clones).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from rhino_gym.agents import evaluate

HERE = Path(__file__).resolve().parent
OUT_DIR = HERE.parent / "out"
SETS = {  # name: (the seeds' model folders, the id they are judged on, the results file)
    "sac": (OUT_DIR / "baselines" / "reach-v0_sac", "RhinoGym/Reach-v0",
            HERE / "results" / "reach-v0_sac" / "lab_accuracy.json"),
    "bc": (OUT_DIR / "train" / "reachgoal-v0_bc", "RhinoGym/ReachGoal-v0",
           HERE / "results" / "imitation_lab_accuracy.json"),
}


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--bc", action="store_true", help="judge ReachGoal-v0's clones")
    runs, env_id, out = SETS["bc" if parser.parse_args(argv).bc else "sac"]
    figures = {}
    for model in sorted(runs.glob("seed*/model.zip")):
        result = evaluate(model, env_id, episodes=20, env_kwargs={"distance_threshold": 0.5})
        figures[model.parent.name] = {key: result[key] for key in
                                      ("success_rate", "mean_return", "mean_length", "seed")}
        print(f"{model.parent.name}: {result['success_rate']:.0%} within 0.5 cm on 20 fresh seeds")
    rates = [f["success_rate"] for f in figures.values()]
    summary = {"env_id": env_id, "distance_threshold_cm": 0.5, "episodes_per_seed": 20,
               "per_seed": figures, "mean_success_rate": sum(rates) / len(rates) if rates else None}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(summary, indent=2) + "\n")
    return summary


if __name__ == "__main__":
    main()
