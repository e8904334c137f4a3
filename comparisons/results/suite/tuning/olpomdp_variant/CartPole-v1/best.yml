entry: olpomdp_variant
algo: olpomdp
env: CartPole-v1
tuned on:
  task: cartpole
  env_kwargs: {}
  shared with: []
section: olpomdp_variant.yml [CartPole-v1]
budget:
  trials: 8
  env steps per trial: 100000
  evaluations per trial: 4
  episodes per evaluation: 10
  greedy evaluation: false
  sampler: tpe
  pruner: median
best:
  trial: 1
  value: 191.3
  params:
    learning_rate: 0.0016961746387291002
    one_minus_beta: 0.004155487389790504
    net_arch: tiny
  user_attrs: {}
