"""Gymnasium registration of every rhino-gym environment, in one table."""
from __future__ import annotations

import gymnasium

ENVS = {
    "RhinoGym/Grasp-v0": ("rhino_gym.envs.grasp:GraspEnv", 200),
    "RhinoGym/Home-v0": ("rhino_gym.envs.home:HomeEnv", 1200),
    "RhinoGym/Manual-v0": ("rhino_gym.envs.manual:ManualEnv", 2400),
    "RhinoGym/Reach-v0": ("rhino_gym.envs.reach:ReachEnv", 400),
}


def register_envs() -> None:
    """Register each env once; safe to call again."""
    for env_id, (entry_point, max_steps) in ENVS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point, max_episode_steps=max_steps)
