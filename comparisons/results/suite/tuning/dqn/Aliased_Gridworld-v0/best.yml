entry: dqn
algo: dqn
env: Aliased/Gridworld-v0
tuned on:
  task: gridworld
  env_kwargs: {}
  shared with: []
section: dqn.yml [Aliased/Gridworld-v0]
budget:
  trials: 8
  env steps per trial: 50000
  evaluations per trial: 4
  episodes per evaluation: 20
  greedy evaluation: true
  sampler: tpe
  pruner: median
best:
  trial: 1
  value: -5.45
  params:
    one_minus_gamma: 0.0020423814025664973
    batch_size_pow: 7
    learning_rate: 0.0013484213759752304
    train_freq: 1
    subsample_steps: 1
    exploration_final_eps: 0.017425859940308142
    exploration_fraction: 0.01010919872016286
    target_update_interval: 3394
    net_arch: big
  user_attrs:
    gamma: 0.9979576185974335
    batch_size: 128
