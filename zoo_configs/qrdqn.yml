# QR-DQN (sb3-contrib) where rl-zoo3 publishes no section (rl-zoo3 format, one section per env id); rl-zoo3's own
# hyperparams/qrdqn.yml is used for the others (CartPole-v1, Acrobot-v1, MountainCar-v0, ...).
# URIS: DQN's hand-tuned URIS settings (zoo_configs/dqn.yml: a low epsilon, since a uniform-random policy never
# reaches the target), untuned for QR-DQN. The aliased tasks: sb3-contrib's defaults (a smaller buffer), untuned.
# Everywhere 25 quantiles, as rl-zoo3's Acrobot-v1 and MountainCar-v0 sections (sb3-contrib's default of 200 makes
# each update's quantile loss a 200 x 200 table per sample, ~8x the cost).
# The study (issue 27) tunes every cell with optuna.
URIS/TargetFollowing-v0: &uris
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
URIS/TargetFollowingFixed-v0: *uris
URIS/TargetFollowingChase-v0: *uris
Aliased/ShortCorridor-v0: &aliased
  policy: MlpPolicy
  n_timesteps: !!float 1e5
  buffer_size: 50000
  policy_kwargs: "dict(n_quantiles=25)"
Aliased/Gridworld-v0: *aliased
