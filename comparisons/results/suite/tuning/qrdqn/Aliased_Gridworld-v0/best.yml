entry: qrdqn
algo: qrdqn
env: Aliased/Gridworld-v0
tuned on:
  task: gridworld
  env_kwargs: {}
  shared with: []
section: qrdqn.yml [Aliased/Gridworld-v0]
budget:
  trials: 8
  env steps per trial: 50000
  evaluations per trial: 4
  episodes per evaluation: 20
  greedy evaluation: true
  sampler: tpe
  pruner: median
best:
  trial: 4
  value: -5.45
  params:
    one_minus_gamma: 0.010425133113482024
    batch_size_pow: 3
    learning_rate: 1.157183531722448e-05
    train_freq: 3
    subsample_steps: 2
    exploration_final_eps: 0.06544026895198062
    exploration_fraction: 0.34579454058989023
    target_update_interval: 1
    net_arch: small
    n_quantiles: 30
  user_attrs:
    gamma: 0.989574866886518
    batch_size: 8
