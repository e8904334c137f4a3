entry: olpomdp_variant
algo: olpomdp
env: Aliased/Gridworld-v0
tuned on:
  task: gridworld
  env_kwargs: {}
  shared with: []
section: olpomdp_variant.yml [Aliased/Gridworld-v0]
budget:
  trials: 8
  env steps per trial: 50000
  evaluations per trial: 4
  episodes per evaluation: 20
  greedy evaluation: false
  sampler: tpe
  pruner: median
best:
  trial: 4
  value: -18.8
  params:
    learning_rate: 3.985289249491629e-06
    one_minus_beta: 0.00019882734492288775
    net_arch: small
  user_attrs: {}
