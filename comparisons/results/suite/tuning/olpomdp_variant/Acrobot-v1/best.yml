entry: olpomdp_variant
algo: olpomdp
env: Acrobot-v1
tuned on:
  task: acrobot
  env_kwargs: {}
  shared with: []
section: olpomdp_variant.yml [Acrobot-v1]
budget:
  trials: 8
  env steps per trial: 100000
  evaluations per trial: 4
  episodes per evaluation: 10
  greedy evaluation: false
  sampler: tpe
  pruner: median
best:
  trial: 0
  value: -126.6
  params:
    learning_rate: 0.0005547119471592127
    one_minus_beta: 0.04420424869770288
    net_arch: paper
  user_attrs: {}
