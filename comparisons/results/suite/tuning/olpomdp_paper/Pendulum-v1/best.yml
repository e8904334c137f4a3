entry: olpomdp_paper
algo: olpomdp
env: Pendulum-v1
tuned on:
  task: pendulum
  env_kwargs: {}
  shared with: []
section: olpomdp_paper.yml [Pendulum-v1]
budget:
  trials: 8
  env steps per trial: 102400
  evaluations per trial: 4
  episodes per evaluation: 10
  greedy evaluation: false
  sampler: tpe
  pruner: median
best:
  trial: 8
  value: -1182.3618929999998
  params:
    learning_rate: 7.863137905061008e-06
    one_minus_beta: 0.0012788208121531075
    net_arch: small
  user_attrs: {}
