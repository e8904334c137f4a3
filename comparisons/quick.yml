# The README's main job: OLPOMDP (paper settings) vs DQN vs PPO on the URIS task, 3 seeds, small budgets.
# Under 10 minutes on 2 cores with --jobs 2 (measured: 4 min 31 s for compare + report on 2 shared cores;
# an earlier version evaluating every 5k steps took 10 min 10 s while the cores also ran other heavy work):
#   sb3-olpomdp compare comparisons/quick.yml --out runs/quick --jobs 2 && sb3-olpomdp report runs/quick
# Budgets are far too small for convergence (see dps_vs_value.yml for the full comparison).
name: quick
env: URIS/TargetFollowing-v0        # the paper's training protocol: robot and target uniform in [-20, 20]^2
env_kwargs: {}
algos: [olpomdp, dqn, ppo]          # hyperparameters from zoo_configs/<algo>.yml
seeds: 3
n_timesteps: {olpomdp: 30000, dqn: 30000, ppo: 40960}
eval: {freq: 10000, n_episodes: 5, deterministic: false}
threshold: -130                     # pursuit controller -84 minus a margin (see dps_vs_value.yml)
