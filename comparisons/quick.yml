# The README's main job: OLPOMDP (paper settings, and the convergence variant on the fused engine) vs DQN vs
# PPO on the URIS task, 3 seeds, small budgets.
# Under 10 minutes on 2 cores with --jobs 2 (measured: 4 min 31 s for compare + report on 2 shared cores;
# an earlier version evaluating every 5k steps took 10 min 10 s while the cores also ran other heavy work):
#   sb3-olpomdp compare comparisons/quick.yml --out runs/quick --jobs 2 && sb3-olpomdp report runs/quick
# The SB3 budgets are far too small for convergence (see dps_vs_value.yml for the full comparison); the fused
# variant's 5M steps take seconds once numba has compiled it (the first run compiles, about a minute).
name: quick
env: URIS/TargetFollowing-v0        # the paper's training protocol: robot and target uniform in [-20, 20]^2
env_kwargs: {}
hyperparams: hyperparams_hand_tuned  # the hand-tuned URIS sections (zoo_configs/ now holds the suite study's tuned
                                    # ones, not yet timed for this job)
algos:                              # hyperparameters from hyperparams_hand_tuned/<algo>.yml, plus the overrides below
  olpomdp: {}                       # the paper's settings
  olpomdp_variant:                  # issue 5's convergence variant on the fused engine (see convergence_random_starts.yml)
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
engine: {olpomdp_variant: fused}
seeds: 3
n_timesteps: {olpomdp: 30000, olpomdp_variant: 5000000, dqn: 30000, ppo: 40960}
eval: {freq: 10000, n_episodes: 5, deterministic: false}
threshold: -130                     # pursuit controller -84 minus a margin (see dps_vs_value.yml)
