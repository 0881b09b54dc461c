"""Behaviour cloning and DAgger (rhino_gym.agents.imitate, `rhino-gym train ID --algo bc`):
the cloned policy acts like its expert, is saved as a model `evaluate` reproduces, learns from
a Minari dataset as from recorded episodes, and clear errors for what it cannot do."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import gymnasium
import numpy as np
import pytest

import rhino_gym  # noqa: F401
from rhino_gym.agents.evaluate import evaluate
from rhino_gym.agents.hyperparams import AgentError
from rhino_gym.agents.imitate import clone, roll_out, settings_for
from rhino_gym.experts import expert_for

REACH = "RhinoGym/ReachGoal-v0"
TINY = {"demo_episodes": 4, "dagger_rounds": 1, "dagger_episodes": 2, "gradient_steps": 300}
RHINO_GYM = str(Path(sys.executable).parent / "rhino-gym")


def expert_gap(model_dir: Path, seeds: list[int]) -> float:
    """Mean |policy action - expert action| over the expert's own states on `seeds`."""
    from rhino_gym.agents.evaluate import load_agent

    model, normalizer, _, _ = load_agent(model_dir, REACH)
    env = gymnasium.make(REACH)
    demos = roll_out(env, expert_for(REACH), seeds)
    env.close()
    observations, actions = demos.take(np.arange(len(demos)))
    predicted, _ = model.predict(normalizer.normalize_obs(observations), deterministic=True)
    return float(np.abs(predicted - actions).mean())


@pytest.mark.slow
def test_a_clone_acts_nearer_its_expert_than_an_unfitted_policy_and_evaluate_reproduces_it(
        tmp_path):
    fitted = clone(REACH, seed=1, out_dir=tmp_path / "fitted", eval_episodes=3,
                   progress_bar=False, overrides=TINY)
    blank = clone(REACH, seed=1, out_dir=tmp_path / "blank", eval_episodes=0, progress_bar=False,
                  overrides={**TINY, "dagger_rounds": 0, "gradient_steps": 0})
    seeds = [5_000_000, 5_000_001]  # states neither saw
    assert expert_gap(tmp_path / "fitted", seeds) < 0.6 * expert_gap(tmp_path / "blank", seeds)
    assert [r["round"] for r in fitted.rounds] == [0, 1]
    assert fitted.rounds[1]["labelled_steps"] > fitted.rounds[0]["labelled_steps"]
    meta = json.loads((tmp_path / "fitted" / "model.json").read_text())
    assert meta["method"] == "dagger" and meta["env_id"] == REACH
    assert meta["settings"]["demo_episodes"] == 4 and meta["vecnormalize"] == "vecnormalize.pkl"
    again = evaluate(tmp_path / "fitted", REACH, episodes=3)
    assert again["success_rate"] == fitted.evaluation["success_rate"]
    assert again["mean_return"] == pytest.approx(fitted.evaluation["mean_return"])


@pytest.mark.slow
def test_anneal_takes_each_fits_learning_rate_down_to_zero_and_the_clone_still_learns():
    """anneal: a cosine from learning_rate to 0 within each fit (restarting every round); the
    fit's error on all its labels falls as with the constant rate."""
    import torch
    from stable_baselines3 import PPO

    from rhino_gym.agents.imitate import fit, standardiser

    env = gymnasium.make(REACH)
    demos = roll_out(env, expert_for(REACH), [11, 12, 13])
    normalizer = standardiser(REACH, demos)
    observations, actions = demos.take(np.arange(len(demos)))

    def error(model) -> float:
        predicted, _ = model.predict(normalizer.normalize_obs(observations), deterministic=True)
        return float(np.square(predicted - actions).mean())

    errors, rates = {}, {}
    for anneal in (False, True):
        torch.manual_seed(0)
        model = PPO("MultiInputPolicy", env, seed=0, device="cpu")
        before = error(model)
        settings = settings_for(REACH, {"gradient_steps": 600, "anneal": anneal})
        fit(model, normalizer, demos, settings, np.random.default_rng(0))
        errors[anneal] = (before, error(model))
        rates[anneal] = model.policy._bc_optimizer.param_groups[0]["lr"]
    env.close()
    assert rates[False] == settings["learning_rate"]
    assert 0 < rates[True] < 1e-4 * settings["learning_rate"]
    for before, after in errors.values():
        assert after < 0.5 * before, errors
    assert settings_for(REACH)["anneal"] is False  # the default: every row as it was measured


def test_the_same_seed_clones_the_same_policy(tmp_path):
    runs = [clone(REACH, seed=2, out_dir=tmp_path / str(k), eval_episodes=2, progress_bar=False,
                  overrides={**TINY, "dagger_rounds": 0, "gradient_steps": 50})
            for k in range(2)]
    assert runs[0].rounds[0]["loss"] == runs[1].rounds[0]["loss"]
    assert runs[0].evaluation["mean_return"] == runs[1].evaluation["mean_return"]


@pytest.mark.slow
def test_a_clone_starts_from_a_minari_dataset(tmp_path):
    pytest.importorskip("minari")
    from rhino_gym.datasets.collect import collect

    made = collect(REACH, 3, out=tmp_path / "datasets")
    result = clone(REACH, seed=0, out_dir=tmp_path / "bc", eval_episodes=0,
                   dataset=made.dataset_id, dataset_root=tmp_path / "datasets",
                   progress_bar=False, overrides={**TINY, "dagger_rounds": 0})
    assert result.rounds[0]["episodes"] == 3 and result.labelled_steps == made.steps
    assert result.rounds[0]["expert_successes"] == made.successes


def test_the_best_rounds_policy_is_kept_not_the_last(tmp_path):
    """DAgger keeps the policy its learner episodes judged best (training seeds only): the
    saved model is that round's fit, bit for bit, and model.json names the round."""
    import torch

    import rhino_gym.agents.imitate as imitate

    kept = {}
    select = imitate._select_best

    def spy(model, env, expert, act, rounds, snapshots, seeds, settings, progress):
        chosen = select(model, env, expert, act, rounds, snapshots, seeds, settings, progress)
        kept.update(rounds=[dict(r) for r in rounds], snapshots=snapshots, chosen=chosen)
        return chosen

    imitate._select_best = spy
    try:
        result = clone(REACH, seed=3, out_dir=tmp_path / "bc", eval_episodes=0, progress_bar=False,
                       overrides={**TINY, "dagger_rounds": 2, "gradient_steps": 20})
    finally:
        imitate._select_best = select
    judged = [r["policy_successes"] for r in kept["rounds"]]
    assert len(judged) == 3 and all(isinstance(j, int) for j in judged)
    best = max(judged)
    assert result.chosen_round == kept["chosen"] == max(k for k, j in enumerate(judged) if j == best)
    meta = json.loads((tmp_path / "bc" / "model.json").read_text())
    assert meta["chosen_round"] == result.chosen_round and meta["settings"]["select_best"] is True
    from stable_baselines3 import PPO

    saved = PPO.load(tmp_path / "bc" / "model.zip", device="cpu").policy.state_dict()
    chosen = kept["snapshots"][result.chosen_round]
    assert all(torch.equal(saved[k], chosen[k]) for k in chosen)
    others = [s for k, s in enumerate(kept["snapshots"]) if k != result.chosen_round]
    assert all(any(not torch.equal(saved[k], s[k]) for k in s) for s in others)


def test_bad_requests_are_clear_errors():
    with pytest.raises(AgentError, match="has none"):
        clone("RhinoGym/Reach-v0", progress_bar=False)
    with pytest.raises(AgentError, match="no setting epochs"):
        settings_for(REACH, {"epochs": 3})
    with pytest.raises(AgentError, match="seed must be"):
        clone(REACH, seed=-1, progress_bar=False)
    done = subprocess.run([RHINO_GYM, "train", REACH, "--algo", "bc", "--timesteps", "100"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "bc has no step budget" in done.stderr
    done = subprocess.run([RHINO_GYM, "train", REACH, "--dataset", "x/y/z-v0"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "--dataset is for --algo bc" in done.stderr


@pytest.mark.slow
def test_train_algo_bc_from_the_command_line_writes_a_model_evaluate_reads(tmp_path):
    out = tmp_path / "run"
    done = subprocess.run([RHINO_GYM, "train", REACH, "--algo", "bc", "--out", str(out),
                           "--eval-episodes", "2", "--no-progress",
                           *[f"--set={k}={v}" for k, v in TINY.items()]],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "bc seed 0" in done.stdout and "evaluation on 2 fresh seeds" in done.stdout
    done = subprocess.run([RHINO_GYM, "evaluate", str(out), REACH, "--episodes", "2"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0 and "ppo: success" in done.stdout, done.stderr


@pytest.mark.slow
def test_bc_with_dagger_learns_reach_goal_with_its_yaml_settings(tmp_path):
    result = clone(REACH, seed=0, out_dir=tmp_path / "bc", eval_episodes=20, progress_bar=False)
    assert result.evaluation["success_rate"] >= 0.9  # measured 20/20 (baselines/README.md)


@pytest.mark.slow
def test_the_baselines_table_gathers_the_models_model_json(tmp_path, monkeypatch):
    from conftest import module_of

    imitation = module_of(Path(__file__).resolve().parents[1] / "baselines" / "imitation.py",
                          "imitation")
    monkeypatch.setattr(imitation, "MODELS", tmp_path / "train")
    made = clone(REACH, seed=0, out_dir=imitation.model_dir(REACH, 0), eval_episodes=2,
                 progress_bar=False, overrides={**TINY, "dagger_rounds": 0})
    rows = imitation.main(["--report", "--out", str(tmp_path / "imitation.json")])
    assert [r["env_id"] for r in rows] == [REACH]
    assert rows[0]["success_rate"] == made.evaluation["success_rate"]
    assert rows[0]["method"] == "bc" and rows[0]["labelled_steps"] == made.labelled_steps
    assert json.loads((tmp_path / "imitation.json").read_text()) == rows


def test_the_baselines_table_puts_a_setups_seeds_on_one_line():
    from conftest import module_of

    imitation = module_of(Path(__file__).resolve().parents[1] / "baselines" / "imitation.py",
                          "imitation")
    row = {"env_id": REACH, "dagger_rounds": 4, "demo_episodes": 50, "labelled_steps": 2000,
           "wall_seconds": 60.0, "mean_return": -15.0}
    text = imitation.table([{**row, "seed": 1, "success_rate": 0.5},
                            {**row, "seed": 0, "success_rate": 1.0, "mean_return": -17.0}])
    line = text.splitlines()[2]
    assert line.count(REACH) == 1 and "| 2 |" in line and "100%, 50%" in line
    assert "75% ± 25%" in line and "-16.00" in line and len(text.splitlines()) == 3


def test_the_baselines_table_goes_between_the_readmes_markers_and_nothing_else_moves(tmp_path):
    from conftest import module_of

    imitation = module_of(Path(__file__).resolve().parents[1] / "baselines" / "imitation.py",
                          "imitation")
    start, end = imitation.MARKERS
    readme = tmp_path / "README.md"
    readme.write_text(f"# before\n{start}\nold table\n{end}\nafter\n")
    imitation.write_readme("| new | table |", readme)
    assert readme.read_text() == f"# before\n{start}\n| new | table |\n{end}\nafter\n"


@pytest.mark.slow
@pytest.mark.parametrize("env_id", sorted(__import__("rhino_gym.experts", fromlist=["EXPERTS"]).EXPERTS))
def test_each_setups_bc_settings_train_save_load_and_evaluate(env_id, tmp_path):
    """bc.yml's row for the setup (its network, batch, rate), the data cut to a few episodes:
    the clone is saved, loads and evaluates to the figures the run recorded."""
    short = {"demo_episodes": 2, "dagger_rounds": 1, "dagger_episodes": 1, "gradient_steps": 20}
    settings = settings_for(env_id, short)
    made = clone(env_id, seed=0, out_dir=tmp_path, eval_episodes=1, progress_bar=False,
                 overrides=short)
    meta = json.loads((tmp_path / "model.json").read_text())
    assert meta["env_id"] == env_id and meta["settings"] == settings
    again = evaluate(tmp_path, env_id, episodes=1)
    assert again["success_rate"] == made.evaluation["success_rate"]
    assert again["mean_return"] == pytest.approx(made.evaluation["mean_return"])
