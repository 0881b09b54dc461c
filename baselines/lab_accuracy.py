"""Reach-v0's baseline models judged at the lab's own accuracy, 0.5 cm, beside the 1 cm they trained for.

    python baselines/lab_accuracy.py      # after baselines/run.py --env RhinoGym/Reach-v0

The models train with `distance_threshold=1.0` (sac.yml says why); the INVKIN lab
asks 0.5 cm. Each seed's model is evaluated again on the same 20 fresh seeds with
the threshold at 0.5 cm (an episode then ends only within 0.5 cm), and the figures
go to baselines/results/reach-v0_sac/lab_accuracy.json.
"""
from __future__ import annotations

import json
from pathlib import Path

from rhino_gym.agents import evaluate

HERE = Path(__file__).resolve().parent
RUNS = HERE.parent / "out" / "baselines" / "reach-v0_sac"
OUT = HERE / "results" / "reach-v0_sac" / "lab_accuracy.json"


def main() -> dict:
    figures = {}
    for model in sorted(RUNS.glob("seed*/model.zip")):
        result = evaluate(model, "RhinoGym/Reach-v0", episodes=20,
                          env_kwargs={"distance_threshold": 0.5})
        figures[model.parent.name] = {key: result[key] for key in
                                      ("success_rate", "mean_return", "mean_length", "seed")}
        print(f"{model.parent.name}: {result['success_rate']:.0%} within 0.5 cm on 20 fresh seeds")
    rates = [f["success_rate"] for f in figures.values()]
    summary = {"distance_threshold_cm": 0.5, "episodes_per_seed": 20, "per_seed": figures,
               "mean_success_rate": sum(rates) / len(rates) if rates else None}
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(summary, indent=2) + "\n")
    return summary


if __name__ == "__main__":
    main()
