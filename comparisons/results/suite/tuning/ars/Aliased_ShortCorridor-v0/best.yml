entry: ars
algo: ars
env: Aliased/ShortCorridor-v0
tuned on:
  task: corridor
  env_kwargs: {}
  shared with: []
section: ars.yml [Aliased/ShortCorridor-v0]
budget:
  trials: 8
  env steps per trial: 50000
  evaluations per trial: 4
  episodes per evaluation: 20
  greedy evaluation: false
  sampler: tpe
  pruner: median
best:
  trial: 0
  value: -500.0
  params:
    n_delta_pow: 4
    learning_rate: 0.00044225442259978486
    delta_std: 0.18480137906077673
    top_frac_size: 0.567639023847052
  user_attrs: {}
