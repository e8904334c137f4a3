entry: olpomdp_paper
algo: olpomdp
env: Aliased/ShortCorridor-v0
tuned on:
  task: corridor
  env_kwargs: {}
  shared with: []
section: olpomdp_paper.yml [Aliased/ShortCorridor-v0]
budget:
  trials: 8
  env steps per trial: 50000
  evaluations per trial: 4
  episodes per evaluation: 20
  greedy evaluation: false
  sampler: tpe
  pruner: median
best:
  trial: 6
  value: -9.75
  params:
    learning_rate: 1.2061779723407113e-06
    one_minus_beta: 0.4377317157090801
    net_arch: paper
  user_attrs: {}
