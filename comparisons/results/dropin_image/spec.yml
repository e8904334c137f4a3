name: dropin_image
env: DropIn/IdentityImage-v0
env_kwargs: {}
algos:
- label: olpomdp
  algo: olpomdp
  hyperparams:
    policy: CnnPolicy
    n_timesteps: 8192.0
    learning_rate: 0.001
    beta: 0.4
    baseline: average
    step_rule: adam
  n_timesteps: 8192
  engine: sb3
- label: ppo
  algo: ppo
  hyperparams:
    policy: CnnPolicy
    n_timesteps: 8192.0
  n_timesteps: 8192
  engine: sb3
seeds:
- 0
- 1
- 2
eval:
  freq: 1024
  n_episodes: 5
  deterministic: true
threshold: 90.0
hyperparams_dir: /work/wt12/zoo_configs
eval_env_kwargs: {}
