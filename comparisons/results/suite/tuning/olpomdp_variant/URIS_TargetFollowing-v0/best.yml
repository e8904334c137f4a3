entry: olpomdp_variant
algo: olpomdp
env: URIS/TargetFollowing-v0
tuned on:
  task: uris
  env_kwargs: {}
  shared with:
  - uris_no_rates
  - uris_noisy
section: olpomdp_variant.yml [URIS/TargetFollowing-v0]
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
    learning_rate: 0.0005547119471592127
    one_minus_beta: 0.04420424869770288
    net_arch: paper
  user_attrs: {}
