# DQN on the URIS target-following task (rl-zoo3 format, one section per env id).
# Tuned by hand on URIS/TargetFollowing-v0 (see comparisons/results/dps_vs_value/README.md): the reward is
# -1 per step until the robot is within 1 unit of the target and a uniform-random policy never gets
# there in 500 steps, so the usual epsilon 1.0 -> 0.05 schedule never sees a reward (-500 after 50k steps).
# Starting from a low epsilon (0.1 -> 0.01) lets the greedy policy of the changing Q-network do the
# exploring (it drives in persistent directions); with it DQN reached about -150 after 100k steps.
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 200000 env steps on task uris (shared with uris_no_rates, uris_noisy), sampler tpe, pruner median;
#   best: trial 8, last evaluation -119.8 (10 episodes, greedy actions); record: comparisons/results/suite/tuning/dqn/URIS_TargetFollowing-v0/
URIS/TargetFollowing-v0:
  policy: MlpPolicy
  n_timesteps: 150000.0
  buffer_size: 100000
  learning_starts: 1000
  exploration_initial_eps: 0.1
  learning_rate: 0.0003091962989857713
  train_freq: 4
  exploration_final_eps: 0.1843899139137469
  exploration_fraction: 0.1546671151898897
  target_update_interval: 52
  gamma: 0.9833973904097527
  batch_size: 32
  gradient_steps: 1
  policy_kwargs: dict(net_arch=[256, 256])
URIS/TargetFollowingFixed-v0:
  policy: MlpPolicy
  n_timesteps: !!float 1.5e5
  learning_rate: !!float 1e-3
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 64
  gamma: 0.99
  train_freq: 4
  gradient_steps: 1
  target_update_interval: 500
  exploration_initial_eps: 0.1
  exploration_fraction: 0.1
  exploration_final_eps: 0.01
  policy_kwargs: "dict(net_arch=[64, 64])"
URIS/TargetFollowingChase-v0:
  policy: MlpPolicy
  n_timesteps: !!float 1.5e5
  learning_rate: !!float 1e-3
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 64
  gamma: 0.99
  train_freq: 4
  gradient_steps: 1
  target_update_interval: 500
  exploration_initial_eps: 0.1
  exploration_fraction: 0.1
  exploration_final_eps: 0.01
  policy_kwargs: "dict(net_arch=[64, 64])"

# The aliased tasks (envs/aliased_tasks): SB3's defaults, untuned (a smaller replay buffer for DQN); the study
# (issue 27) tunes every cell with optuna.
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 50000 env steps on task corridor, sampler tpe, pruner median;
#   best: trial 0, last evaluation -500 (20 episodes, greedy actions); record: comparisons/results/suite/tuning/dqn/Aliased_ShortCorridor-v0/
Aliased/ShortCorridor-v0:
  policy: MlpPolicy
  n_timesteps: 100000.0
  buffer_size: 50000
  learning_rate: 0.0002437679519894711
  train_freq: 6
  exploration_final_eps: 0.12917882261333122
  exploration_fraction: 0.21879360563134626
  target_update_interval: 6353
  gamma: 0.9977118863315245
  batch_size: 512
  gradient_steps: 2
  policy_kwargs: dict(net_arch=[64, 64])
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 50000 env steps on task gridworld, sampler tpe, pruner median;
#   best: trial 1, last evaluation -5.45 (20 episodes, greedy actions); record: comparisons/results/suite/tuning/dqn/Aliased_Gridworld-v0/
Aliased/Gridworld-v0:
  policy: MlpPolicy
  n_timesteps: 100000.0
  buffer_size: 50000
  learning_rate: 0.0013484213759752304
  train_freq: 1
  exploration_final_eps: 0.017425859940308142
  exploration_fraction: 0.01010919872016286
  target_update_interval: 3394
  gamma: 0.9979576185974335
  batch_size: 128
  gradient_steps: 1
  policy_kwargs: dict(net_arch=[400, 300])
