entry: a2c
algo: a2c
env: Aliased/Gridworld-v0
tuned on:
  task: gridworld
  env_kwargs: {}
  shared with: []
section: a2c.yml [Aliased/Gridworld-v0]
budget:
  trials: 8
  env steps per trial: 50000
  evaluations per trial: 4
  episodes per evaluation: 20
  greedy evaluation: false
  sampler: tpe
  pruner: median
best:
  trial: 4
  value: -5.1
  params:
    n_steps: 64
    one_minus_gamma: 0.002901732282076393
    one_minus_gae_lambda: 0.06761945377551887
    learning_rate: 0.00016991249648918815
    max_grad_norm: 1.54150100638904
    ent_coef: 0.0006324137519055397
    net_arch: medium
    activation_fn: relu
  user_attrs:
    gamma: 0.9970982677179236
