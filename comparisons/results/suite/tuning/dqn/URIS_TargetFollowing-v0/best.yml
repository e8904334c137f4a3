entry: dqn
algo: dqn
env: URIS/TargetFollowing-v0
tuned on:
  task: uris
  env_kwargs: {}
  shared with:
  - uris_no_rates
  - uris_noisy
section: dqn.yml [URIS/TargetFollowing-v0]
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
  value: -119.8
  params:
    one_minus_gamma: 0.016602609590247303
    batch_size_pow: 5
    learning_rate: 0.0003091962989857713
    train_freq: 4
    subsample_steps: 4
    exploration_final_eps: 0.1843899139137469
    exploration_fraction: 0.1546671151898897
    target_update_interval: 52
    net_arch: medium
  user_attrs:
    gamma: 0.9833973904097527
    batch_size: 32
