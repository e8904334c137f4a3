# dqn's URIS section as it was before the suite study's tuning replaced it in zoo_configs/dqn.yml: what
# comparisons/quick.yml and dps_vs_value.yml ran with (and comparisons/results/dps_vs_value/ was made with).
# DQN on the URIS target-following task (rl-zoo3 format, one section per env id).
# Tuned by hand on URIS/TargetFollowing-v0 (see comparisons/results/dps_vs_value/README.md): the reward is
# -1 per step until the robot is within 1 unit of the target and a uniform-random policy never gets
# there in 500 steps, so the usual epsilon 1.0 -> 0.05 schedule never sees a reward (-500 after 50k steps).
# Starting from a low epsilon (0.1 -> 0.01) lets the greedy policy of the changing Q-network do the
# exploring (it drives in persistent directions); with it DQN reached about -150 after 100k steps.
URIS/TargetFollowing-v0:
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
