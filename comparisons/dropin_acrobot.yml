# OLPOMDP as a drop-in on a standard env: OLPOMDP (as in zoo_configs/olpomdp.yml before the suite study: trace reset + Adam, 4 envs)
# vs PPO (rl-zoo3's own tuned Acrobot hyperparameters: 16 envs, VecNormalize), 3 seeds, 200k env steps.
#   sb3-olpomdp compare comparisons/dropin_acrobot.yml --out runs/dropin_acrobot --jobs 2
#   sb3-olpomdp report runs/dropin_acrobot
name: dropin_acrobot
env: Acrobot-v1
env_kwargs: {}
algos:                              # OLPOMDP's settings as its results were made with (zoo_configs/olpomdp.yml until
  olpomdp:                          # the suite study's tuned variant replaced that section): hand-tuned, 4 envs
    n_envs: 4
    learning_rate: !!float 1e-4
    beta: 0.99
    trace_reset: true
    step_rule: adam
    policy_kwargs: "dict(net_arch=[64])"
  ppo: {}
seeds: 3
n_timesteps: 200000
eval: {freq: 10000, n_episodes: 5, deterministic: false}
threshold: -100                     # Acrobot-v1's reward threshold (gymnasium registry)
