# ARS (sb3-contrib) where rl-zoo3 publishes no section (rl-zoo3 format, one section per env id); rl-zoo3's own
# hyperparams/ars.yml is used for the others (CartPole-v1, Acrobot-v1, MountainCar-v0, Pendulum-v1, ...).
# URIS and the aliased tasks: sb3-contrib's defaults (an MLP policy, 8 directions), untuned. The study (issue 27)
# tunes every cell with optuna.
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 200000 env steps on task uris (shared with uris_no_rates, uris_noisy), sampler tpe, pruner median;
#   best: trial 0, last evaluation -500 (10 episodes, sampled actions); record: comparisons/results/suite/tuning/ars/URIS_TargetFollowing-v0/
URIS/TargetFollowing-v0:
  policy: MlpPolicy
  n_timesteps: 250000.0
  learning_rate: 0.00044225442259978486
  delta_std: 0.18480137906077673
  n_delta: 16
  n_top: 9
URIS/TargetFollowingFixed-v0:
  policy: MlpPolicy
  n_timesteps: !!float 2.5e5
URIS/TargetFollowingChase-v0:
  policy: MlpPolicy
  n_timesteps: !!float 2.5e5
URIS/TargetFollowingContinuous-v0:
  policy: MlpPolicy
  n_timesteps: !!float 2.5e5
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 50000 env steps on task corridor, sampler tpe, pruner median;
#   best: trial 0, last evaluation -500 (20 episodes, sampled actions); record: comparisons/results/suite/tuning/ars/Aliased_ShortCorridor-v0/
Aliased/ShortCorridor-v0:
  policy: MlpPolicy
  n_timesteps: 250000.0
  learning_rate: 0.00044225442259978486
  delta_std: 0.18480137906077673
  n_delta: 16
  n_top: 9
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 50000 env steps on task gridworld, sampler tpe, pruner median;
#   best: trial 0, last evaluation -43.3 (20 episodes, sampled actions); record: comparisons/results/suite/tuning/ars/Aliased_Gridworld-v0/
Aliased/Gridworld-v0:
  policy: MlpPolicy
  n_timesteps: 250000.0
  learning_rate: 0.00044225442259978486
  delta_std: 0.18480137906077673
  n_delta: 16
  n_top: 9
