name: dropin_dict
env: DropIn/BitFlipping-v0
env_kwargs: {}
algos:
- label: olpomdp
  algo: olpomdp
  hyperparams:
    policy: MultiInputPolicy
    n_timesteps: 10240.0
    learning_rate: 0.001
    beta: 0.9
    trace_reset: true
    baseline: average
    step_rule: adam
  n_timesteps: 10240
  engine: sb3
- label: ppo
  algo: ppo
  hyperparams:
    policy: MultiInputPolicy
    n_timesteps: 10240.0
  n_timesteps: 10240
  engine: sb3
seeds:
- 0
- 1
- 2
eval:
  freq: 1024
  n_episodes: 20
  deterministic: true
threshold: -1.5
hyperparams_dir: /work/wt12/zoo_configs
eval_env_kwargs: {}
