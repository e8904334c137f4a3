entry: a2c
algo: a2c
env: URIS/TargetFollowing-v0
tuned on:
  task: uris
  env_kwargs: {}
  shared with:
  - uris_no_rates
  - uris_noisy
section: a2c.yml [URIS/TargetFollowing-v0]
budget:
  trials: 8
  env steps per trial: 200000
  evaluations per trial: 4
  episodes per evaluation: 10
  greedy evaluation: false
  sampler: tpe
  pruner: median
best:
  trial: 0
  value: -500.0
  params:
    n_steps: 64
    one_minus_gamma: 0.016181912728325778
    one_minus_gae_lambda: 0.07780155576901421
    learning_rate: 7.626239435868428e-05
    max_grad_norm: 1.6459325647405298
    ent_coef: 5.0380727944402004e-05
    net_arch: medium
    activation_fn: relu
  user_attrs:
    gamma: 0.9838180872716742
