entry: ppo
algo: ppo
env: URIS/TargetFollowing-v0
tuned on:
  task: uris
  env_kwargs: {}
  shared with:
  - uris_no_rates
  - uris_noisy
section: ppo.yml [URIS/TargetFollowing-v0]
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
  value: -100.6
  params:
    batch_size_pow: 6
    n_steps_pow: 10
    one_minus_gamma: 0.003112561709090181
    one_minus_gae_lambda: 0.004311710058685493
    learning_rate: 9.437183529913972e-05
    ent_coef: 0.0003320922888698158
    clip_range: 0.3
    n_epochs: 20
    max_grad_norm: 0.4207612989364078
    net_arch: medium
    activation_fn: relu
  user_attrs:
    gamma: 0.9968874382909099
    n_steps: 1024
    batch_size: 64
