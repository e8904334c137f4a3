entry: olpomdp_variant
algo: olpomdp
env: Aliased/ShortCorridor-v0
tuned on:
  task: corridor
  env_kwargs: {}
  shared with: []
section: olpomdp_variant.yml [Aliased/ShortCorridor-v0]
budget:
  trials: 8
  env steps per trial: 50000
  evaluations per trial: 4
  episodes per evaluation: 20
  greedy evaluation: false
  sampler: tpe
  pruner: median
best:
  trial: 0
  value: -11.1
  params:
    learning_rate: 0.0005547119471592127
    one_minus_beta: 0.04420424869770288
    net_arch: paper
  user_attrs: {}
