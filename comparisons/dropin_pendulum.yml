# OLPOMDP as a drop-in on a standard Box-action env: OLPOMDP's Gaussian policy (as in zoo_configs/olpomdp.yml before the suite study: 256
# envs, VecNormalize, OLGARB, trace reset, Adam; the best of ~30 settings tried, which does not solve the task)
# vs PPO (rl-zoo3's own tuned Pendulum hyperparameters: 4 envs, gSDE), 3 seeds.
#   sb3-olpomdp compare comparisons/dropin_pendulum.yml --out runs/dropin_pendulum --jobs 2
#   sb3-olpomdp report runs/dropin_pendulum
name: dropin_pendulum
env: Pendulum-v1
env_kwargs: {}
algos:                              # OLPOMDP's settings as its results were made with (zoo_configs/olpomdp.yml until
  olpomdp:                          # the suite study's tuned variant replaced that section)
    n_envs: 256
    normalize: "dict(norm_obs=True, norm_reward=True)"
    learning_rate: !!float 3e-4
    beta: 0.98
    baseline: average
    baseline_rate: 1.0
    trace_reset: true
    step_rule: adam
    policy_kwargs: "dict(net_arch=[64])"
  ppo: {}
seeds: 3
n_timesteps: {olpomdp: 5120000, ppo: 100000}
eval: {freq: 10240, n_episodes: 5, deterministic: false}
threshold: -200                     # our choice: gymnasium registers no reward_threshold for Pendulum-v1
