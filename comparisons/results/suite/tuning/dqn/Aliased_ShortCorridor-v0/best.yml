entry: dqn
algo: dqn
env: Aliased/ShortCorridor-v0
tuned on:
  task: corridor
  env_kwargs: {}
  shared with: []
section: dqn.yml [Aliased/ShortCorridor-v0]
budget:
  trials: 8
  env steps per trial: 50000
  evaluations per trial: 4
  episodes per evaluation: 20
  greedy evaluation: true
  sampler: tpe
  pruner: median
best:
  trial: 0
  value: -500.0
  params:
    one_minus_gamma: 0.0022881136684755237
    batch_size_pow: 9
    learning_rate: 0.0002437679519894711
    train_freq: 6
    subsample_steps: 3
    exploration_final_eps: 0.12917882261333122
    exploration_fraction: 0.21879360563134626
    target_update_interval: 6353
    net_arch: small
  user_attrs:
    gamma: 0.9977118863315245
    batch_size: 512
