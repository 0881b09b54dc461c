# PPO hyperparameters, rl-zoo3 style (see sac.yml for the keys).
#
# From rl-zoo3's ppo.yml PyBullet defaults (DLR-RM/rl-baselines3-zoo: the
# HalfCheetahBulletEnv-v0 / ReacherBulletEnv-v0 family: normalize, n_steps 512,
# batch 128, gae_lambda 0.9, gamma 0.99, n_epochs 20, ent_coef 0, sde, lr 3e-5 there),
# with two envs (the 2 cores) instead of 16 and SB3's default learning rate 3e-4
# instead of 3e-5 for the smaller budgets here. The RhinoGym state Dicts are scaled by the env
# (normalize=True); VecNormalize still normalises the rewards.

.bullet: &bullet
  n_envs: 2
  policy: 'MultiInputPolicy'
  normalize: "dict(norm_obs=False, norm_reward=True)"
  batch_size: 128
  n_steps: 512
  gamma: 0.99
  gae_lambda: 0.9
  n_epochs: 20
  ent_coef: 0.0
  sde_sample_freq: 4
  max_grad_norm: 0.5
  vf_coef: 0.5
  learning_rate: !!float 3e-4
  use_sde: true
  clip_range: 0.4
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]))"

# Close on the block and clear the stall: 200 steps (10 s). GRASP is won by `AX` (stop
# the gripper motor), which no Box action can send, so the agent picks one of four
# controller strings each step (rhino_gym.envs.wrappers.CommandChoice): wait, close,
# open, stop. A Discrete action, so no gSDE; a small entropy bonus keeps it trying AX.
RhinoGym/Grasp-v0:
  n_envs: 2
  policy: 'MultiInputPolicy'
  n_timesteps: !!float 5e4
  n_steps: 256
  batch_size: 128
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  learning_rate: !!float 3e-4
  policy_kwargs: "dict(net_arch=[64, 64])"
  env_kwargs:
    obs_mode: state
    normalize: true
    command_choice: ["", "A+5", "A-5", "AX"]

# Find every limit switch and stop at hard home: 1200 steps (60 s). 30k steps here
# (25 episodes): what 2 cores held beside the other baselines, not a budget that solves it.
RhinoGym/Home-v0:
  <<: *bullet
  n_timesteps: !!float 3e4
  env_kwargs:
    obs_mode: state
    action_mode: counts
    normalize: true

# Hold the tool tip at rest against a hidden 10 N push: 100 steps (5 s); tool actions (the
# tip's velocity is what compensates a deflection), the state Dict scaled. 30k steps.
RhinoGym/Stiff-v0:
  <<: *bullet
  n_timesteps: !!float 3e4
  env_kwargs:
    obs_mode: state
    action_mode: tool
    normalize: true

# The old baseline (baselines/train_ppo.py): Reach in state mode with the dense reward.
RhinoGym/Reach-v0:
  <<: *bullet
  n_timesteps: !!float 1e6
  env_kwargs:
    obs_mode: state
    action_mode: tool
    reward_type: dense
    normalize: true

# The planar arm under joint torques, its observation scaled by the env (normalize=True);
# VecNormalize scales the rewards. 50k steps (83 episodes of 3 s).
RhinoGym/Torque-v0:
  <<: *bullet
  policy: 'MlpPolicy'
  n_timesteps: !!float 5e4
  env_kwargs:
    normalize: true
