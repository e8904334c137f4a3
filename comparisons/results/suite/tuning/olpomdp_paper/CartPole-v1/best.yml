entry: olpomdp_paper
algo: olpomdp
env: CartPole-v1
tuned on:
  task: cartpole
  env_kwargs: {}
  shared with: []
section: olpomdp_paper.yml [CartPole-v1]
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
  value: 24.2
  params:
    learning_rate: 1.5537958112065037e-06
    one_minus_beta: 0.005062011418497191
    net_arch: tiny
  user_attrs: {}
