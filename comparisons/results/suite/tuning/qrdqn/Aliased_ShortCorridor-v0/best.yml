entry: qrdqn
algo: qrdqn
env: Aliased/ShortCorridor-v0
tuned on:
  task: corridor
  env_kwargs: {}
  shared with: []
section: qrdqn.yml [Aliased/ShortCorridor-v0]
budget:
  trials: 8
  env steps per trial: 50000
  evaluations per trial: 4
  episodes per evaluation: 20
  greedy evaluation: true
  sampler: tpe
  pruner: median
best:
  trial: 5
  value: -500.0
  params:
    one_minus_gamma: 0.0029189317417438495
    batch_size_pow: 3
    learning_rate: 0.0001415115304824913
    train_freq: 9
    subsample_steps: 8
    exploration_final_eps: 0.04705198539840729
    exploration_fraction: 0.31573772879319906
    target_update_interval: 23
    net_arch: medium
    n_quantiles: 52
  user_attrs:
    gamma: 0.9970810682582562
    batch_size: 8
