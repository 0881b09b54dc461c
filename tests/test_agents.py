"""rhino_gym.agents: the YAML hyperparameters, train / save / load / evaluate for each kind of
algorithm, the GIF, the CLI end to end, and the baselines' report. Short real runs."""
from __future__ import annotations

import importlib.util
import json
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import gymnasium
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("yaml")

import rhino_gym  # noqa: E402,F401
from rhino_gym.agents import AgentError, evaluate, train  # noqa: E402
from rhino_gym.agents.curve import read_curve  # noqa: E402
from rhino_gym.agents.evaluate import infer_algo  # noqa: E402
from rhino_gym.agents.envs import make_env  # noqa: E402
from rhino_gym.agents.hyperparams import (all_entries, config, default_algo,  # noqa: E402
                                          parse_literal, resolve)
from rhino_gym.cli import main  # noqa: E402

REPO = Path(__file__).resolve().parents[1]

GOAL_ENV = "RhinoGym/Reach-v0"  # obs_mode="goal" in its YAML entry: SAC + HER
TINY_SAC = dict(learning_starts=60, batch_size=32, buffer_size=2000,
                env_kwargs={"max_episode_steps": 25})


def load_script(name: str):
    path = REPO / "baselines" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"baselines_{name}", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


# -- hyperparameters ---------------------------------------------------------------------

def test_every_yaml_entry_parses_and_names_a_registered_env_it_can_make():
    pytest.importorskip("panda_gym")
    import panda_gym  # noqa: F401

    entries = all_entries()
    assert {algo for _, algo in entries} == {"sac", "tqc", "ppo"}
    for env_id, algo in entries:
        cfg = config(env_id, algo)
        assert env_id in gymnasium.registry, env_id
        assert cfg.n_timesteps > 0 and cfg.policy in ("MlpPolicy", "MultiInputPolicy")
        kwargs = resolve(cfg.model_kwargs)
        assert isinstance(kwargs.get("policy_kwargs", {}), dict)
        if cfg.uses_her:
            assert cfg.algo in ("sac", "tqc")
            if env_id.startswith("RhinoGym/"):  # a setup id registers its keywords itself
                made = {**gymnasium.spec(env_id).kwargs, **cfg.env_kwargs}
                assert made["obs_mode"] == "goal", env_id
    for peer, ours in (("PandaReach-v3", "RhinoGym/Reach-v0"),
                       ("PandaPickAndPlace-v3", "RhinoGym/Pick-v0")):
        for algo in ("sac", "tqc"):  # side by side: the same algorithm and budget
            assert config(peer, algo).n_timesteps == config(ours, algo).n_timesteps


def test_yaml_env_kwargs_make_the_envs():
    made = {env_id: config(env_id, algo) for env_id, algo in all_entries()
            if env_id.startswith("RhinoGym/")}
    from rhino_gym.agents import make_env

    for env_id, cfg in made.items():
        env = make_env(env_id, cfg.env_kwargs)
        try:
            if cfg.uses_her:
                assert set(env.observation_space.spaces) == {"observation", "achieved_goal",
                                                             "desired_goal"}
            steps = cfg.env_kwargs.get("max_episode_steps")
            if steps:
                assert env.spec.max_episode_steps == steps
        finally:
            env.close()


def test_python_source_in_the_yaml_is_read_without_eval():
    assert parse_literal("dict(net_arch=[64, 64], n_critics=1)") == {"net_arch": [64, 64],
                                                                     "n_critics": 1}
    assert parse_literal("dict(pi=dict(a=-1.5), f=nn.ReLU)") == {"pi": {"a": -1.5},
                                                                 "f": "nn.ReLU"}
    assert parse_literal("auto") == "auto"
    for bad in ("__import__('os').system('true')", "dict(**x)", "os.getcwd", "nn.Module"):
        with pytest.raises(AgentError):
            parse_literal(bad)
    from torch import nn

    kwargs = resolve({"policy_kwargs": "dict(activation_fn=nn.Tanh)", "learning_rate": "lin_1e-3"})
    assert kwargs["policy_kwargs"]["activation_fn"] is nn.Tanh
    assert kwargs["learning_rate"](0.5) == pytest.approx(5e-4)


def test_defaults_and_unknown_names_are_clear():
    assert default_algo("RhinoGym/Reach-v0") == "sac"
    assert default_algo("RhinoGym/Grasp-v0") == "ppo"  # a Discrete choice of commands
    with pytest.raises(AgentError, match="unknown algorithm 'dqn'"):
        config("RhinoGym/Reach-v0", "dqn")
    with pytest.raises(AgentError, match="no ppo hyperparameters for RhinoGym/Pick-v0"):
        config("RhinoGym/Pick-v0", "ppo")
    with pytest.raises(AgentError, match="unknown env"):
        train("RhinoGym/Nope-v0", timesteps=10)
    assert config("RhinoGym/Reach-v0", "sac", {"env_kwargs": {"max_episode_steps": 7}}).env_kwargs[
        "obs_mode"] == ("goal")  # env_kwargs overrides merge


# -- train, save, load, evaluate ---------------------------------------------------------

@pytest.fixture(scope="module")
def sac_her(tmp_path_factory):
    out = tmp_path_factory.mktemp("sac_her")
    result = train(GOAL_ENV, "sac", seed=3, timesteps=300, out_dir=out / "run", eval_episodes=2,
                   progress_bar=False, curve_episodes=2, eval_freq=150, threads=1,
                   curve_path=out / "elsewhere" / "curve.csv", **TINY_SAC)
    return result


@pytest.mark.slow
def test_sac_her_trains_saves_its_curve_and_metadata(sac_her):
    out = Path(sac_her.out_dir)
    assert sac_her.timesteps == 300 and sac_her.algo == "sac"
    assert {"model.zip", "model.json", "vecnormalize.pkl", "curve.csv", "curve.json"} <= {
        p.name for p in out.iterdir()}
    assert [p["timesteps"] for p in sac_her.curve] == [0, 150, 300]
    copy = read_curve(out.parent / "elsewhere" / "curve.csv")
    assert [p["success_rate"] for p in copy] == [p["success_rate"] for p in sac_her.curve]
    assert all(0.0 <= p["success_rate"] <= 1.0 and p["episodes"] == 2 for p in sac_her.curve)
    meta = json.loads((out / "model.json").read_text())
    assert meta["algo"] == "sac" and meta["env_id"] == GOAL_ENV
    assert meta["hyperparams"]["replay_buffer_class"] == "HerReplayBuffer"
    assert meta["train_seeds"] == [3]
    assert min(meta["curve_seeds"]) > max(meta["train_seeds"])
    assert sac_her.evaluation["episodes"] == 2
    assert min(e["seed"] for e in sac_her.evaluation["per_episode"]) > max(meta["curve_seeds"])
    assert infer_algo(out / "model.zip") == "sac"  # without model.json too


@pytest.mark.slow
def test_sac_her_loads_with_its_env_and_evaluates_deterministically(sac_her, tmp_path):
    gif = tmp_path / "episode.gif"
    first = evaluate(sac_her.model_path, GOAL_ENV, episodes=3, gif=gif)
    second = evaluate(Path(sac_her.model_path).parent, GOAL_ENV, episodes=3)
    assert first["episodes"] == 3 == len(first["per_episode"])
    assert 0.0 <= first["success_rate"] <= 1.0
    keys = ("success_rate", "mean_return", "std_return", "mean_length")
    assert {k: first[k] for k in keys} == {k: second[k] for k in keys}
    import imageio.v2 as imageio

    frames = imageio.mimread(gif)
    assert len(frames) == first["gif_frames"] == first["per_episode"][0]["length"] + 1
    assert frames[0].ndim == 3 and frames[0].shape[0] > 100
    assert first["gif_episode"]["return"] == first["per_episode"][0]["return"]


@pytest.mark.slow
def test_ppo_on_a_state_env_trains_loads_and_evaluates(tmp_path):
    result = train("RhinoGym/Home-v0", "ppo", seed=1, timesteps=256, out_dir=tmp_path,
                   eval_episodes=2, progress_bar=False, threads=1, n_envs=2, n_steps=64,
                   batch_size=64, n_epochs=2, curve_episodes=1,
                   env_kwargs={"max_episode_steps": 30})
    assert result.algo == "ppo" and result.timesteps == 256
    assert len(list((tmp_path / "monitor").glob("*.monitor.csv"))) == 2  # two processes
    (tmp_path / "model.json").rename(tmp_path / "elsewhere.json")  # infer from the zip
    with pytest.raises(AgentError, match="observation space"):  # raw counts, not scaled
        evaluate(result.model_path, "RhinoGym/Home-v0", episodes=1, algo="ppo",
                 env_kwargs={"obs_mode": "state", "action_mode": "counts", "normalize": False})
    again = evaluate(result.model_path, "RhinoGym/Home-v0", episodes=2,
                     env_kwargs={"obs_mode": "state", "action_mode": "counts",
                                 "normalize": True, "max_episode_steps": 30})
    assert again["algo"] == "ppo" and again["episodes"] == 2
    assert again["mean_return"] == result.evaluation["mean_return"]
    assert again["mean_length"] == 30.0


@pytest.mark.slow
def test_grasp_trains_on_a_discrete_choice_of_controller_strings(tmp_path):
    """Grasp's YAML wraps the text env in CommandChoice: the model's action is Discrete(4)
    and evaluation rebuilds the same wrapper from the saved env_kwargs."""
    result = train("RhinoGym/Grasp-v0", "ppo", seed=0, timesteps=128, out_dir=tmp_path,
                   eval_episodes=1, progress_bar=False, threads=1, n_envs=1, n_steps=64,
                   batch_size=64, n_epochs=1, curve_episodes=1,
                   env_kwargs={"max_episode_steps": 20})
    again = evaluate(result.model_path, "RhinoGym/Grasp-v0", episodes=1)
    assert again["episodes"] == 1 and again["env_kwargs"]["command_choice"] == ["", "A+5", "A-5", "AX"]
    with pytest.raises(AgentError, match="command_choice for RhinoGym/Grasp-v0"):
        make_env("RhinoGym/Grasp-v0", {"command_choice": ["A+5", "A\x00"]})


@pytest.mark.slow
def test_tqc_is_an_option(tmp_path):
    pytest.importorskip("sb3_contrib")
    result = train(GOAL_ENV, "tqc", timesteps=100, out_dir=tmp_path, eval_episodes=1,
                   progress_bar=False, curve_episodes=1, threads=1, **TINY_SAC)
    assert infer_algo(Path(result.model_path)) == "tqc"
    assert evaluate(result.model_path, GOAL_ENV, episodes=1)["algo"] == "tqc"


def test_a_missing_model_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="no model at"):
        evaluate(tmp_path / "nothing.zip", "RhinoGym/Reach-v0")
    bad = tmp_path / "bad.zip"
    with zipfile.ZipFile(bad, "w") as archive:
        archive.writestr("data", "{}")
    with pytest.raises(AgentError, match="cannot tell the algorithm"):
        evaluate(bad, "RhinoGym/Reach-v0")


# -- the CLI -----------------------------------------------------------------------------

@pytest.mark.slow
def test_cli_train_then_evaluate_end_to_end(tmp_path):
    run = tmp_path / "run"
    train_cmd = [sys.executable, "-m", "rhino_gym.cli", "train", GOAL_ENV, "--timesteps", "80",
                 "--out", str(run), "--eval-episodes", "2", "--threads", "2",
                 "--set", "learning_starts=40", "--set", "batch_size=16",
                 "--set", "buffer_size=1000",
                 "--set", "env_kwargs={max_episode_steps: 20, reward_type: dense}"]
    done = subprocess.run(train_cmd, capture_output=True, text=True, cwd=tmp_path, timeout=180)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "80 steps" in done.stdout and (run / "model.zip").is_file()
    trained = re.search(r"return (-?[\d.]+ \+- [\d.]+)", done.stdout).group(1)
    gif, results = tmp_path / "x.gif", tmp_path / "e.json"
    evaluate_cmd = [sys.executable, "-m", "rhino_gym.cli", "evaluate", str(run / "model.zip"),
                    GOAL_ENV, "--episodes", "2", "--gif", str(gif), "--json", str(results)]
    done = subprocess.run(evaluate_cmd, capture_output=True, text=True, cwd=tmp_path, timeout=180)
    assert done.returncode == 0, done.stderr[-2000:]
    saved = json.loads(results.read_text())
    assert saved["episodes"] == 2 and saved["algo"] == "sac" and 0 <= saved["success_rate"] <= 1
    assert gif.read_bytes()[:3] == b"GIF" and "GIF of seed" in done.stdout
    # the same fresh seeds, another process and thread count: the same episodes
    assert re.search(r"return (-?[\d.]+ \+- [\d.]+)", done.stdout).group(1) == trained


@pytest.mark.parametrize("argv,message", [
    (["train", "RhinoGym/Nope-v0"], "unknown env 'RhinoGym/Nope-v0'"),
    (["train", "RhinoGym/Reach-v0", "--algo", "dqn"], "unknown algorithm 'dqn'"),
    (["train", "RhinoGym/Manual-v0"], "no hyperparameters for RhinoGym/Manual-v0"),
    (["train", "RhinoGym/Reach-v0", "--set", "nonsense"], "--set takes KEY=VALUE"),
    (["evaluate", "missing/model.zip", "RhinoGym/Reach-v0"], "no model at missing/model.zip"),
])
def test_cli_errors_are_one_line_and_exit_2(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"rhino-gym {argv[0]}: ") and message in err
    assert "\n" not in err and "Traceback" not in err


def test_cli_error_exit_code_from_a_real_process(tmp_path):
    done = subprocess.run([sys.executable, "-m", "rhino_gym.cli", "evaluate", "gone.zip",
                           "RhinoGym/Reach-v0"], capture_output=True, text=True, cwd=tmp_path,
                          timeout=60)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert "rhino-gym evaluate: no model at gone.zip" in done.stderr


def test_importing_rhino_gym_does_not_import_the_agents():
    code = ("import sys, rhino_gym, rhino_gym.cli; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('torch', 'stable_baselines3') or m.startswith('rhino_gym.agents')))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and done.stdout.strip().splitlines()[-1] == "[]"


# -- baselines ---------------------------------------------------------------------------

def test_baselines_plan_pairs_each_env_with_its_peer_at_the_same_budget():
    run = load_script("run")
    jobs = run.plan([("RhinoGym/Reach-v0", "sac"), ("RhinoGym/Grasp-v0", "ppo")], [0, 1],
                    None, peers=True)
    assert [(j.env_id, j.seed) for j in jobs] == [
        ("RhinoGym/Reach-v0", 0), ("PandaReach-v3", 0), ("RhinoGym/Grasp-v0", 0),
        ("RhinoGym/Reach-v0", 1), ("PandaReach-v3", 1), ("RhinoGym/Grasp-v0", 1)]
    assert jobs[0].timesteps == jobs[1].timesteps and jobs[1].peer_of == "RhinoGym/Reach-v0"
    assert jobs[1].result_path == REPO / "baselines/results/pandareach-v3_sac/seed0.json"
    short = run.plan([("RhinoGym/Pick-v0", "sac")], [0], 5000, peers=True)
    assert [(j.env_id, j.timesteps) for j in short] == [("RhinoGym/Pick-v0", 5000),
                                                        ("PandaPickAndPlace-v3", 5000)]


@pytest.mark.slow
def test_baselines_run_trains_a_pair_in_two_processes_and_reports(tmp_path, capsys):
    pytest.importorskip("panda_gym")
    run = load_script("run")
    results = tmp_path / "baselines" / "results"
    argv = ["--env", "RhinoGym/Reach-v0", "--seeds", "0", "--timesteps", "40", "--jobs", "2",
            "--eval-episodes", "1", "--curve-episodes", "1", "--results", str(results)]
    assert run.main(argv) == 0
    for name in ("reach-v0_sac", "pandareach-v3_sac"):
        saved = json.loads((results / name / "seed0.json").read_text())
        assert saved["asked_timesteps"] == 40 and saved["evaluation"]["episodes"] == 1
        assert (results / name / "seed0_curve.csv").is_file()
    assert json.loads((results / "pandareach-v3_sac/seed0.json").read_text())["peer_of"] == (
        "RhinoGym/Reach-v0")
    assert (results / "reach-v0.png").is_file()
    table = (tmp_path / "baselines" / "README.md").read_text()
    assert "`PandaReach-v3` (peer) | SAC | 40 |" in table
    capsys.readouterr()
    assert run.main(argv + ["--list"]) == 0  # done runs are skipped
    assert capsys.readouterr().out.count("done (results exist") == 2


def test_baselines_report_writes_the_table_between_the_markers_and_a_plot(tmp_path):
    report = load_script("report")
    results = tmp_path / "results"
    for env, peer, success in (("RhinoGym/Reach-v0", None, (0.5, 0.7)),
                               ("PandaReach-v3", "RhinoGym/Reach-v0", (1.0, 1.0))):
        folder = results / f"{env.split('/')[-1].lower()}_sac"
        folder.mkdir(parents=True)
        for seed, rate in enumerate(success):
            curve = [{"timesteps": t, "success_rate": rate * t / 100, "mean_return": -t}
                     for t in (0, 50, 100)]
            (folder / f"seed{seed}.json").write_text(json.dumps({
                "env": env, "algo": "sac", "seed": seed, "asked_timesteps": 100,
                "timesteps": 100, "wall_seconds": 90.0, "peer_of": peer, "curve": curve,
                "evaluation": {"episodes": 20, "success_rate": rate, "mean_return": -5.0}}))
    readme = tmp_path / "README.md"
    readme.write_text(f"# B\n\nbefore\n{report.START}\nold\n{report.END}\nafter\n")
    text = report.write_report(results, readme)
    lines = text.splitlines()
    assert lines[2].startswith("| `RhinoGym/Reach-v0` | SAC | 100 | 90 s | 60% ± 10% (20 episodes)")
    assert lines[3].startswith("| `PandaReach-v3` (peer) | SAC | 100 |")
    saved = readme.read_text()
    assert "old" not in saved and "before" in saved and "after" in saved and text in saved
    assert (results / "reach-v0.png").read_bytes()[:4] == b"\x89PNG"
    assert not (results / "pandareach-v3.png").exists()  # the peer is on Reach-v0's axes


def _baseline_runs():
    sys.path.insert(0, str(REPO / "baselines"))
    try:
        from run import DEFAULT_RUNS
    finally:
        sys.path.pop(0)
    return DEFAULT_RUNS


@pytest.mark.slow
@pytest.mark.parametrize("env_id,algo", _baseline_runs())
def test_each_baselines_own_settings_train_save_load_and_evaluate(env_id, algo, tmp_path):
    """Every baseline run.py trains, with its own YAML entry (its env keywords, policy,
    VecNormalize, HER or not), shrunk to a few dozen steps: trained, saved, loaded back
    from the folder alone and evaluated on a fresh seed with the same spaces."""
    small = {"sac": dict(learning_starts=20, batch_size=16, buffer_size=500),
             "ppo": dict(n_steps=32, batch_size=32, n_epochs=1, n_envs=1)}[algo]
    result = train(env_id, algo, seed=0, timesteps=48, out_dir=tmp_path, eval_episodes=0,
                   progress_bar=False, threads=1, curve_episodes=0,
                   env_kwargs={"max_episode_steps": 12}, **small)
    assert (tmp_path / "model.zip").is_file() and (tmp_path / "model.json").is_file()
    again = evaluate(tmp_path / "model.zip", env_id, episodes=1)
    assert again["algo"] == algo and again["episodes"] == 1 and again["mean_length"] <= 12
    assert 0.0 <= again["success_rate"] <= 1.0
