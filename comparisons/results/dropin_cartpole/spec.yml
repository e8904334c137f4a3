name: dropin_cartpole
env: CartPole-v1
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
    n_envs: 8
    n_timesteps: 100000.0
    policy: MlpPolicy
    n_steps: 32
    batch_size: 256
    gae_lambda: 0.8
    gamma: 0.98
    n_epochs: 20
    ent_coef: 0.0
    learning_rate: lin_0.001
    clip_range: lin_0.2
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
threshold: 475.0
hyperparams_dir: /work/main/zoo_configs
