entry: qrdqn
algo: qrdqn
env: URIS/TargetFollowing-v0
tuned on:
  task: uris
  env_kwargs: {}
  shared with:
  - uris_no_rates
  - uris_noisy
section: qrdqn.yml [URIS/TargetFollowing-v0]
budget:
  trials: 8
  env steps per trial: 200000
  evaluations per trial: 4
  episodes per evaluation: 10
  greedy evaluation: true
  sampler: tpe
  pruner: median
best:
  trial: 8
  value: -399.7
  params:
    one_minus_gamma: 0.0018906573504441741
    batch_size_pow: 5
    learning_rate: 6.766269923773129e-05
    train_freq: 9
    subsample_steps: 8
    exploration_final_eps: 0.1426469145145693
    exploration_fraction: 0.26293628313967987
    target_update_interval: 92
    net_arch: medium
    n_quantiles: 64
  user_attrs:
    gamma: 0.9981093426495559
    batch_size: 32
