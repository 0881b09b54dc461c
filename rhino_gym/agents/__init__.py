"""Learning agents for rhino-gym: train and evaluate stable-baselines3 agents from YAML
hyperparameters (rl-zoo3 style), the machinery behind `rhino-gym train`, `rhino-gym
evaluate` and baselines/run.py.

The top of the house (it imports the envs, never the other way round): `import rhino_gym`
does not import it, so the envs need neither torch nor stable-baselines3.

    from rhino_gym.agents import train, evaluate
    result = train("RhinoGym/Reach-v0", algo="sac", seed=0)
    evaluate(result.model_path, "RhinoGym/Reach-v0", episodes=20, gif="out/reach.gif")
"""
from rhino_gym.agents.envs import CURVE_SEED, EVAL_SEED, make_env
from rhino_gym.agents.evaluate import evaluate, load_agent
from rhino_gym.agents.hyperparams import AgentError, algo_names, config, default_algo
from rhino_gym.agents.train import TrainResult, train

__all__ = ["train", "evaluate", "load_agent", "TrainResult", "AgentError", "config",
           "default_algo", "algo_names", "make_env", "CURVE_SEED", "EVAL_SEED"]
