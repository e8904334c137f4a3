# ARS (sb3-contrib) where rl-zoo3 publishes no section (rl-zoo3 format, one section per env id); rl-zoo3's own
# hyperparams/ars.yml is used for the others (CartPole-v1, Acrobot-v1, MountainCar-v0, Pendulum-v1, ...).
# URIS and the aliased tasks: sb3-contrib's defaults (an MLP policy, 8 directions), untuned. The study (issue 27)
# tunes every cell with optuna.
URIS/TargetFollowing-v0: &defaults
  policy: MlpPolicy
  n_timesteps: !!float 2.5e5
URIS/TargetFollowingFixed-v0: *defaults
URIS/TargetFollowingChase-v0: *defaults
URIS/TargetFollowingContinuous-v0: *defaults
Aliased/ShortCorridor-v0: *defaults
Aliased/Gridworld-v0: *defaults
