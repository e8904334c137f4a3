# PPO on the URIS target-following task (rl-zoo3 format). Tuned by hand: see comparisons/results/dps_vs_value/README.md.
URIS/TargetFollowing-v0: &uris
  policy: MlpPolicy
  n_timesteps: !!float 1e5
  n_envs: 4
  n_steps: 256
  batch_size: 256
  n_epochs: 4
  learning_rate: !!float 1e-3
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64])"
URIS/TargetFollowingFixed-v0: *uris
URIS/TargetFollowingChase-v0: *uris
URIS/TargetFollowingContinuous-v0: *uris
