name: convergence
env: URIS/TargetFollowingFixed-v0
env_kwargs: {}
algos:
- label: olpomdp_paper
  algo: olpomdp
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 1000000.0
    learning_rate: 1.0e-05
    beta: 0.999
    policy_kwargs: dict(net_arch=[3])
  n_timesteps: 5000000
  engine: fused
- label: olpomdp_olgarb_adam
  algo: olpomdp
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 1000000.0
    learning_rate: 0.001
    beta: 0.99
    policy_kwargs: dict(net_arch=[3], ortho_init=False)
    baseline: average
    step_rule: adam
  n_timesteps: 5000000
  engine: fused
- label: olpomdp_best
  algo: olpomdp
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 1000000.0
    learning_rate: 5.0e-05
    beta: 0.998
    policy_kwargs: dict(net_arch=[3], ortho_init=False, obs_scale=[0.05, 0.3183099,
      0.3333333, 0.3333333])
    baseline: average
    baseline_rate: 0.001
    trace_reset: true
    step_rule: adam
  n_timesteps: 10000000
  engine: fused
- label: dqn
  algo: dqn
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 150000.0
    learning_rate: 0.001
    buffer_size: 100000
    learning_starts: 1000
    batch_size: 64
    gamma: 0.99
    train_freq: 4
    gradient_steps: 1
    target_update_interval: 500
    exploration_initial_eps: 0.1
    exploration_fraction: 0.1
    exploration_final_eps: 0.01
    policy_kwargs: dict(net_arch=[64, 64])
  n_timesteps: 200000
  engine: sb3
- label: ppo
  algo: ppo
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 250000.0
    n_envs: 8
    n_steps: 128
    batch_size: 256
    n_epochs: 10
    learning_rate: 0.001
    gamma: 0.98
    gae_lambda: 0.95
    clip_range: 0.3
    ent_coef: 0.0
    policy_kwargs: dict(net_arch=[64, 64], ortho_init=False)
  n_timesteps: 200704
  engine: sb3
seeds:
- 0
- 1
- 2
- 3
- 4
- 5
- 6
- 7
- 8
- 9
eval:
  freq: 10000
  n_episodes: 10
  deterministic: false
threshold: -150.0
hyperparams_dir: /work/main/zoo_configs
eval_env_kwargs: {}
