# OLPOMDP as a drop-in on a standard env: OLPOMDP (zoo_configs/olpomdp.yml: trace reset + Adam) vs PPO
# (rl-zoo3's own tuned CartPole hyperparameters), 3 seeds, 200k env steps each.
#   sb3-olpomdp compare comparisons/dropin_cartpole.yml --out runs/dropin_cartpole --jobs 2
#   sb3-olpomdp report runs/dropin_cartpole
name: dropin_cartpole
env: CartPole-v1
env_kwargs: {}
algos: [olpomdp, ppo]
seeds: 3
n_timesteps: 200000
eval: {freq: 10000, n_episodes: 5, deterministic: false}
threshold: 475                      # CartPole-v1's "solved" return
