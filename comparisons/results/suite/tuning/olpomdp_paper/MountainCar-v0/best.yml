entry: olpomdp_paper
algo: olpomdp
env: MountainCar-v0
tuned on:
  task: mountaincar
  env_kwargs: {}
  shared with: []
section: olpomdp_paper.yml [MountainCar-v0]
budget:
  trials: 8
  env steps per trial: 120000
  evaluations per trial: 4
  episodes per evaluation: 10
  greedy evaluation: false
  sampler: tpe
  pruner: median
best:
  trial: 0
  value: -200.0
  params:
    learning_rate: 0.0005547119471592127
    one_minus_beta: 0.04420424869770288
    net_arch: paper
  user_attrs: {}
