# DQN on the URIS target-following task (rl-zoo3 format). Tuned by hand: see comparisons/results/dps_vs_value/README.md.
URIS/TargetFollowing-v0: &uris
  policy: MlpPolicy
  n_timesteps: !!float 1e5
  learning_rate: !!float 1e-3
  buffer_size: 50000
  learning_starts: 1000
  batch_size: 64
  gamma: 0.99
  train_freq: 4
  gradient_steps: 1
  target_update_interval: 1000
  exploration_fraction: 0.2
  exploration_final_eps: 0.05
  policy_kwargs: "dict(net_arch=[64, 64])"
URIS/TargetFollowingFixed-v0: *uris
URIS/TargetFollowingChase-v0: *uris
