name: dropin_pendulum
env: Pendulum-v1
env_kwargs: {}
algos:
- label: olpomdp
  algo: olpomdp
  hyperparams:
    policy: MlpPolicy
    n_envs: 256
    n_timesteps: 5120000.0
    normalize: dict(norm_obs=True, norm_reward=True)
    learning_rate: 0.0003
    beta: 0.98
    baseline: average
    baseline_rate: 1.0
    trace_reset: true
    step_rule: adam
    policy_kwargs: dict(net_arch=[64])
  n_timesteps: 5120000
  engine: sb3
- label: ppo
  algo: ppo
  hyperparams:
    n_envs: 4
    n_timesteps: 100000.0
    policy: MlpPolicy
    n_steps: 1024
    gae_lambda: 0.95
    gamma: 0.9
    n_epochs: 10
    ent_coef: 0.0
    learning_rate: 0.001
    clip_range: 0.2
    use_sde: true
    sde_sample_freq: 4
  n_timesteps: 100000
  engine: sb3
seeds:
- 0
- 1
- 2
eval:
  freq: 10240
  n_episodes: 5
  deterministic: false
threshold: -200.0
hyperparams_dir: /work/main/zoo_configs
eval_env_kwargs: {}
