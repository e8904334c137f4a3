entry: olpomdp_variant
algo: olpomdp
env: Pendulum-v1
tuned on:
  task: pendulum
  env_kwargs: {}
  shared with: []
section: olpomdp_variant.yml [Pendulum-v1]
budget:
  trials: 8
  env steps per trial: 102400
  evaluations per trial: 4
  episodes per evaluation: 10
  greedy evaluation: false
  sampler: tpe
  pruner: median
best:
  trial: 1
  value: -1032.928918
  params:
    learning_rate: 0.0016961746387291002
    one_minus_beta: 0.004155487389790504
    net_arch: tiny
  user_attrs: {}
