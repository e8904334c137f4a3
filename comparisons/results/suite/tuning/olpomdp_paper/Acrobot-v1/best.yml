entry: olpomdp_paper
algo: olpomdp
env: Acrobot-v1
tuned on:
  task: acrobot
  env_kwargs: {}
  shared with: []
section: olpomdp_paper.yml [Acrobot-v1]
budget:
  trials: 8
  env steps per trial: 100000
  evaluations per trial: 4
  episodes per evaluation: 10
  greedy evaluation: false
  sampler: tpe
  pruner: median
best:
  trial: 7
  value: -455.0
  params:
    learning_rate: 1.5024531368947443e-05
    one_minus_beta: 0.007588016904933157
    net_arch: paper
  user_attrs: {}
