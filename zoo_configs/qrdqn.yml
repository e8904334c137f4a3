# QR-DQN (sb3-contrib) where rl-zoo3 publishes no section (rl-zoo3 format, one section per env id); rl-zoo3's own
# hyperparams/qrdqn.yml is used for the others (CartPole-v1, Acrobot-v1, MountainCar-v0, ...).
# URIS: DQN's hand-tuned URIS settings (zoo_configs/dqn.yml: a low epsilon, since a uniform-random policy never
# reaches the target), untuned for QR-DQN. The aliased tasks: sb3-contrib's defaults (a smaller buffer), untuned.
# Everywhere 25 quantiles, as rl-zoo3's Acrobot-v1 and MountainCar-v0 sections (sb3-contrib's default of 200 makes
# each update's quantile loss a 200 x 200 table per sample, ~8x the cost).
# The study (issue 27) tunes every cell with optuna.
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 200000 env steps on task uris (shared with uris_no_rates, uris_noisy), sampler tpe, pruner median;
#   best: trial 8, last evaluation -399.7 (10 episodes, greedy actions); record: comparisons/results/suite/tuning/qrdqn/URIS_TargetFollowing-v0/
URIS/TargetFollowing-v0:
  policy: MlpPolicy
  n_timesteps: 150000.0
  buffer_size: 100000
  learning_starts: 1000
  exploration_initial_eps: 0.1
  learning_rate: 6.766269923773129e-05
  train_freq: 9
  exploration_final_eps: 0.1426469145145693
  exploration_fraction: 0.26293628313967987
  target_update_interval: 92
  gamma: 0.9981093426495559
  batch_size: 32
  gradient_steps: 1
  policy_kwargs: dict(net_arch=[256, 256], n_quantiles=64)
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
  policy_kwargs: "dict(net_arch=[64, 64], n_quantiles=25)"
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
  policy_kwargs: "dict(net_arch=[64, 64], n_quantiles=25)"
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 50000 env steps on task corridor, sampler tpe, pruner median;
#   best: trial 5, last evaluation -500 (20 episodes, greedy actions); record: comparisons/results/suite/tuning/qrdqn/Aliased_ShortCorridor-v0/
Aliased/ShortCorridor-v0:
  policy: MlpPolicy
  n_timesteps: 100000.0
  buffer_size: 50000
  learning_rate: 0.0001415115304824913
  train_freq: 9
  exploration_final_eps: 0.04705198539840729
  exploration_fraction: 0.31573772879319906
  target_update_interval: 23
  gamma: 0.9970810682582562
  batch_size: 8
  gradient_steps: 1
  policy_kwargs: dict(net_arch=[256, 256], n_quantiles=52)
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 50000 env steps on task gridworld, sampler tpe, pruner median;
#   best: trial 4, last evaluation -5.45 (20 episodes, greedy actions); record: comparisons/results/suite/tuning/qrdqn/Aliased_Gridworld-v0/
Aliased/Gridworld-v0:
  policy: MlpPolicy
  n_timesteps: 100000.0
  buffer_size: 50000
  learning_rate: 1.157183531722448e-05
  train_freq: 3
  exploration_final_eps: 0.06544026895198062
  exploration_fraction: 0.34579454058989023
  target_update_interval: 1
  gamma: 0.989574866886518
  batch_size: 8
  gradient_steps: 1
  policy_kwargs: dict(net_arch=[64, 64], n_quantiles=30)
