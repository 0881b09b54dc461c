# TQC (sb3-contrib) hyperparameters, rl-zoo3 style (see sac.yml for the keys).
#
# From rl-zoo3's tqc.yml (DLR-RM/rl-baselines3-zoo), "HER Robotics GoalEnvs":
# PandaReach as there (net_arch [64, 64], n_critics 1); PandaPickAndPlace's
# &her-defaults cut to what 2 CPU cores can train (see sac.yml: two layers of 256,
# batch 256, 200k steps instead of 512 x 3, batch 2048, 1M).

.reach: &reach
  n_timesteps: !!float 2e4
  policy: 'MultiInputPolicy'
  buffer_size: 1000000
  ent_coef: 'auto'
  batch_size: 256
  gamma: 0.95
  learning_rate: !!float 1e-3
  learning_starts: 1000
  normalize: true
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: "dict(goal_selection_strategy='future', n_sampled_goal=4)"
  policy_kwargs: "dict(net_arch=[64, 64], n_critics=1)"

PandaReach-v3:
  <<: *reach

RhinoGym/Reach-v0:
  <<: *reach
  env_kwargs:
    obs_mode: goal
    action_mode: tool
    reward_type: sparse
    max_episode_steps: 100

.her: &her
  n_timesteps: !!float 2e5
  policy: 'MultiInputPolicy'
  buffer_size: 1000000
  batch_size: 256
  gamma: 0.95
  learning_rate: !!float 1e-3
  tau: 0.05
  learning_starts: 1000
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: "dict(goal_selection_strategy='future', n_sampled_goal=4)"
  policy_kwargs: "dict(net_arch=[256, 256], n_critics=2)"

PandaPickAndPlace-v3:
  <<: *her

RhinoGym/Pick-v0:
  <<: *her
  env_kwargs:
    obs_mode: goal
    action_mode: tool
    reward_type: sparse
    max_episode_steps: 1200

# rl-zoo3's TQC PyBullet defaults (as SAC's in sac.yml).
RhinoGym/Torque-v0:
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  learning_rate: !!float 7.3e-4
  buffer_size: 300000
  batch_size: 256
  ent_coef: 'auto'
  gamma: 0.98
  tau: 0.02
  train_freq: 64
  gradient_steps: 64
  learning_starts: 10000
  use_sde: true
  normalize: "dict(norm_obs=True, norm_reward=False)"
  policy_kwargs: "dict(log_std_init=-3, net_arch=[400, 300])"
