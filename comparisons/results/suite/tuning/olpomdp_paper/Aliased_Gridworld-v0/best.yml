entry: olpomdp_paper
algo: olpomdp
env: Aliased/Gridworld-v0
tuned on:
  task: gridworld
  env_kwargs: {}
  shared with: []
section: olpomdp_paper.yml [Aliased/Gridworld-v0]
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
  value: -13.85
  params:
    learning_rate: 1.3132386271092402e-06
    one_minus_beta: 0.40161274508429373
    net_arch: tiny
  user_attrs: {}
