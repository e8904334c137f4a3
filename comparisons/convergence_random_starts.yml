# Issue 5's convergence study, second protocol: every method trains from the paper's training starts
# (Sec. 3.1: robot and target uniform in [-20, 20]^2, URIS/TargetFollowing-v0) and is evaluated from the
# fixed protocol's corners (Sec. 4: target at (0, 0), robot at (+-20, +-20), 28 units away), 10 seeds.
# OLPOMDP runs on the fused engine (one learner per run, numba); DQN and PPO on SB3 with the sections
# hand-tuned on this training protocol (hyperparams_hand_tuned/, see comparisons/results/dps_vs_value/).
#   sb3-olpomdp compare comparisons/convergence_random_starts.yml --out runs/convergence_random_starts --jobs 2
#   sb3-olpomdp report runs/convergence_random_starts
name: convergence_random_starts
env: URIS/TargetFollowing-v0
env_kwargs: {}
eval_env_kwargs: {protocol: fixed}
hyperparams: hyperparams_hand_tuned  # what these results were made with (zoo_configs/ now holds the suite's tuned ones)
algos:
  olpomdp_paper: {algo: olpomdp}    # alpha 1e-5, beta 0.999, 4-3-4 tanh net, SB3 init (olpomdp.yml)
  olpomdp_best:                     # the variant: OLGARB (exponential baseline) + Adam + trace reset + input scale
    algo: olpomdp
    learning_rate: !!float 5e-5
    beta: 0.998
    baseline: average
    baseline_rate: !!float 1e-3
    trace_reset: true
    step_rule: adam
    # d / 20 (half the arena), e / pi, d_dot / 3 and e_dot / 3 (the top surge speed); PyTorch's default init
    policy_kwargs: "dict(net_arch=[3], ortho_init=False, obs_scale=[0.05, 0.3183099, 0.3333333, 0.3333333])"
  olpomdp_best_unscaled:            # ablation: the variant on the paper's raw inputs
    algo: olpomdp
    learning_rate: !!float 5e-5
    beta: 0.998
    baseline: average
    baseline_rate: !!float 1e-3
    trace_reset: true
    step_rule: adam
    policy_kwargs: "dict(net_arch=[3], ortho_init=False)"
  olpomdp_best_no_baseline:         # ablation: the variant without OLGARB's baseline (r, not r - b)
    algo: olpomdp
    learning_rate: !!float 5e-5
    beta: 0.998
    trace_reset: true
    step_rule: adam
    policy_kwargs: "dict(net_arch=[3], ortho_init=False, obs_scale=[0.05, 0.3183099, 0.3333333, 0.3333333])"
  dqn: {}
  ppo: {}
engine: {olpomdp_paper: fused, olpomdp_best: fused, olpomdp_best_unscaled: fused, olpomdp_best_no_baseline: fused}
seeds: 10
n_timesteps:
  olpomdp_paper: 50000000          # 100,000 episodes: the paper's own training length
  olpomdp_best: 10000000
  olpomdp_best_unscaled: 10000000
  olpomdp_best_no_baseline: 10000000
  dqn: 200000
  ppo: 200704
eval: {freq: 10000, n_episodes: 10, deterministic: false}
# -150: the paper's first milestone (issue 4's "episodes to -150"); the pursuit controller scores about
# -110 from these starts.
threshold: -150
