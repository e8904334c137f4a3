name: dropin_acrobot
env: Acrobot-v1
env_kwargs: {}
algos:
- label: olpomdp
  algo: olpomdp
  hyperparams:
    policy: MlpPolicy
    n_envs: 4
    n_timesteps: 200000.0
    learning_rate: 0.0001
    beta: 0.99
    trace_reset: true
    step_rule: adam
    policy_kwargs: dict(net_arch=[64])
  n_timesteps: 200000
  engine: sb3
- label: ppo
  algo: ppo
  hyperparams:
    normalize: true
    n_envs: 16
    n_timesteps: 1000000.0
    policy: MlpPolicy
    n_steps: 256
    gae_lambda: 0.94
    gamma: 0.99
    n_epochs: 4
    ent_coef: 0.0
  n_timesteps: 200000
  engine: sb3
seeds:
- 0
- 1
- 2
eval:
  freq: 10000
  n_episodes: 5
  deterministic: false
threshold: -100.0
hyperparams_dir: /work/main/zoo_configs
