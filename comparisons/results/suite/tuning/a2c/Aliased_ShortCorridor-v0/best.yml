entry: a2c
algo: a2c
env: Aliased/ShortCorridor-v0
tuned on:
  task: corridor
  env_kwargs: {}
  shared with: []
section: a2c.yml [Aliased/ShortCorridor-v0]
budget:
  trials: 8
  env steps per trial: 50000
  evaluations per trial: 4
  episodes per evaluation: 20
  greedy evaluation: false
  sampler: tpe
  pruner: median
best:
  trial: 1
  value: -9.65
  params:
    n_steps: 512
    one_minus_gamma: 0.008579567837713563
    one_minus_gae_lambda: 0.00022637229697395497
    learning_rate: 0.00029680927283562777
    max_grad_norm: 0.5437005885953788
    ent_coef: 0.040990424822804454
    net_arch: small
    activation_fn: relu
  user_attrs:
    gamma: 0.9914204321622865
