# Issue 5's convergence study: OLPOMDP (paper-faithful, and its best variant found so far) against DQN and
# PPO on the URIS fixed protocol (target at (0, 0), robot at a corner (+-20, +-20), 28 units away), 10 seeds.
# OLPOMDP runs on the fused engine (one learner per run, numba), DQN and PPO on SB3 with the hyperparameters
# of zoo_configs/ (tuned on the random protocol, see comparisons/results/dps_vs_value/).
#   sb3-olpomdp compare comparisons/convergence.yml --out runs/convergence --jobs 2
#   sb3-olpomdp report runs/convergence
name: convergence
env: URIS/TargetFollowingFixed-v0
env_kwargs: {}
algos:
  olpomdp_paper: {algo: olpomdp}    # alpha 1e-5, beta 0.999, 4-3-4 tanh net, SB3 init (zoo_configs/olpomdp.yml)
  olpomdp_olgarb_adam:              # OLGARB baseline + Adam, PyTorch's default init (state-dependent start)
    algo: olpomdp
    learning_rate: !!float 1e-3
    beta: 0.99
    baseline: average
    step_rule: adam
    policy_kwargs: "dict(net_arch=[3], ortho_init=False)"
  olpomdp_best:                     # the variant of convergence_random_starts.yml, trained from these starts
    algo: olpomdp
    learning_rate: !!float 5e-5
    beta: 0.998
    baseline: average
    baseline_rate: !!float 1e-3
    trace_reset: true
    step_rule: adam
    policy_kwargs: "dict(net_arch=[3], ortho_init=False, obs_scale=[0.05, 0.3183099, 0.3333333, 0.3333333])"
  dqn: {}
  ppo: {}
engine: {olpomdp_paper: fused, olpomdp_olgarb_adam: fused, olpomdp_best: fused}
seeds: 10
n_timesteps: {olpomdp_paper: 5000000, olpomdp_olgarb_adam: 5000000, olpomdp_best: 10000000, dqn: 200000,
              ppo: 200704}
eval: {freq: 10000, n_episodes: 10, deterministic: false}
# -150: the paper's first milestone (issue 4's "episodes to -150"); the pursuit controller scores about
# -110 on this protocol.
threshold: -150
