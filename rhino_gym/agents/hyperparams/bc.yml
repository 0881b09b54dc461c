# Behaviour cloning of each setup's expert, with DAgger rounds (rhino_gym.agents.imitate).
#
# demo_episodes: the expert's own episodes first recorded (on training seeds);
# dagger_rounds x dagger_episodes: episodes the cloned policy then drives itself, every
# state it visits labelled by the expert; gradient_steps: Adam steps after each round
# (minibatches of batch_size from all labels so far); net_arch: the policy's hidden layers.
# dagger_rounds: 0 is plain behaviour cloning. select_best: keep the rounds' best policy
# (judged by its own learner episodes on training seeds; the last one's on dagger_episodes
# more), as DAgger's paper does, not the last fitted: the fits of a round swing widely.
defaults:
  demo_episodes: 50
  dagger_rounds: 4
  dagger_episodes: 20
  gradient_steps: 2000
  batch_size: 256
  learning_rate: !!float 1e-3
  net_arch: [256, 256]
  select_best: true
  anneal: false

# Rate's paths differ every seed (lines and circles at any pose) and its episodes are short
# (12 to 75 steps): the defaults (about 3,000 labels) cloned a policy that strayed past the
# 0.5 cm band on new paths (30% with the last fit kept, 75% with the best of 5 rounds);
# 200 demonstrations and 6 rounds of 50 (8,460 labels, 4,000 steps a fit): 100%, every
# round's policy 44 to 50 of 50 on training seeds.
RhinoGym/RateGoal-v0:
  demo_episodes: 200
  dagger_rounds: 6
  dagger_episodes: 50
  gradient_steps: 4000

# Stiff's episodes are 12 steps (0.4 s each) and its pushes differ every seed: the defaults
# (1,181 labels) gave 80%; the same 200 demonstrations and 6 rounds of 50 as Rate: 95%.
RhinoGym/StiffTool-v0:
  demo_episodes: 200
  dagger_rounds: 6
  dagger_episodes: 50
  gradient_steps: 4000

# HomeCounts-v0 with its SwitchEdges memory and the observation-driven expert (search, scan,
# centre): the defaults gave 15% (3 of 20; each failure one or two motors a few counts off);
# 200 demonstrations, 6 rounds of 50 and a 512x512 network fitted 10,000 steps a round: 85%.
RhinoGym/HomeCounts-v0:
  demo_episodes: 200
  dagger_rounds: 6
  dagger_episodes: 50
  gradient_steps: 10000
  net_arch: [512, 512]

# VPickGoal-v0 with block_positions and grip_yaw and the Markov expert: the defaults gave 0%
# (the clone closing and letting go at the wrong heights), 200 demonstrations and 6 rounds of
# 50 5%; 1,000 demonstrations, 8 rounds of 100 and a 512x512 network fitted 10,000 steps a
# round: 85% (the rounds' policies 21, 6, 21, 43, 41, 43, 46, 52 and 79 of 100 on training
# seeds: still rising at the last).
RhinoGym/VPickGoal-v0:
  demo_episodes: 1000
  dagger_rounds: 8
  dagger_episodes: 100
  gradient_steps: 10000
  net_arch: [512, 512]

# ThreadGoal-v0 with route_guidance and the state-driven expert: the defaults and Rate's
# recipe gave 0%; 600 demonstrations, 6 rounds of 100 and a 512x512 network fitted 10,000
# steps a round at a constant rate: 40% (the rounds' policies 2, 1, 31, 0, 0, 39 and 13 of
# 100 on training seeds: each fit stopped anywhere in its minibatch noise, and the tip
# wandered 0.3-0.7 cm at an opening's mouth, which leaves 0.6). The rate annealed to 0
# within each fit and 8 rounds: 85% (the rounds' policies 7, 10, 60, 73, 85, 88, 92, 87, 95).
RhinoGym/ThreadGoal-v0:
  demo_episodes: 600
  dagger_rounds: 8
  dagger_episodes: 100
  gradient_steps: 10000
  net_arch: [512, 512]
  anneal: true

# PickGoal-v0 with block_guidance and the state-driven expert (its first, a phase machine,
# gave 0% with the defaults): 400 demonstrations, 5 rounds of 80, a 512x512 network fitted
# 8,000 steps a round, the rate annealed: still 0% (every round's policy 0 of 80 training
# seeds). The clone reaches the pick point and grips, but as it backs out and turns the tool
# from the chute's pitch to straight down, at full pitch and roll rates, the block shifts
# in the fingers, the two-finger contact the expert reads as "held" flickers off for a
# step, and the expert's label there is "open": the block is dropped. Next to try: "held"
# read from the block between the fingers (VPick's), the turn made gently.
RhinoGym/PickGoal-v0:
  demo_episodes: 400
  dagger_rounds: 5
  dagger_episodes: 80
  gradient_steps: 8000
  net_arch: [512, 512]
  anneal: true
