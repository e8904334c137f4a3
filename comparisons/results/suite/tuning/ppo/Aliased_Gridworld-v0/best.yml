entry: ppo
algo: ppo
env: Aliased/Gridworld-v0
tuned on:
  task: gridworld
  env_kwargs: {}
  shared with: []
section: ppo.yml [Aliased/Gridworld-v0]
budget:
  trials: 8
  env steps per trial: 50000
  evaluations per trial: 4
  episodes per evaluation: 20
  greedy evaluation: false
  sampler: tpe
  pruner: median
best:
  trial: 2
  value: -3.25
  params:
    batch_size_pow: 5
    n_steps_pow: 8
    one_minus_gamma: 0.005347084697914041
    one_minus_gae_lambda: 0.0001515920461138471
    learning_rate: 0.00034217652568599953
    ent_coef: 0.0004948403294040553
    clip_range: 0.4
    n_epochs: 10
    max_grad_norm: 0.6550904853612189
    net_arch: small
    activation_fn: tanh
  user_attrs:
    gamma: 0.994652915302086
    n_steps: 256
    batch_size: 32
