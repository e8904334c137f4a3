name: suite.pendulum
env: Pendulum-v1
env_kwargs: {}
algos:
- label: olpomdp_paper
  algo: olpomdp
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 100000.0
    learning_rate: 7.863137905061008e-06
    beta: 0.9987211791878469
    policy_kwargs: dict(net_arch=[64, 64])
  n_timesteps: 102400
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/olpomdp_paper.yml [Pendulum-v1] (tuned: suite_tuning)'
  entry: olpomdp_paper
- label: olpomdp_variant
  algo: olpomdp
  hyperparams:
    policy: MlpPolicy
    n_envs: 256
    n_timesteps: 102400.0
    normalize: dict(norm_obs=True, norm_reward=True)
    baseline: average
    baseline_rate: 1.0
    trace_reset: true
    step_rule: adam
    learning_rate: 0.0016961746387291002
    beta: 0.9958445126102095
    policy_kwargs: dict(net_arch=[16])
  n_timesteps: 102400
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/olpomdp_variant.yml [Pendulum-v1] (tuned: suite_tuning)'
  entry: olpomdp_variant
- label: ars
  algo: ars
  hyperparams:
    n_envs: 1
    n_timesteps: 2000000.0
    policy: MlpPolicy
    normalize: dict(norm_obs=True, norm_reward=False)
    learning_rate: 0.018
    n_delta: 4
    n_top: 1
    delta_std: 0.1
    policy_kwargs: dict(net_arch=[16])
    zero_policy: false
  n_timesteps: 102400
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/ars.yml [Pendulum-v1]
  entry: ars
- label: a2c
  algo: a2c
  hyperparams:
    normalize: true
    n_envs: 8
    n_timesteps: 1000000.0
    policy: MlpPolicy
    ent_coef: 0.0
    max_grad_norm: 0.5
    n_steps: 8
    gae_lambda: 0.9
    vf_coef: 0.4
    gamma: 0.9
    use_rms_prop: true
    normalize_advantage: false
    learning_rate: lin_7e-4
    use_sde: true
    policy_kwargs: dict(log_std_init=-2, ortho_init=False)
  n_timesteps: 102400
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/a2c.yml [Pendulum-v1]
  entry: a2c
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
  n_timesteps: 102400
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/ppo.yml [Pendulum-v1]
  entry: ppo
seeds:
- 0
- 1
- 2
- 3
- 4
eval:
  freq: 5120
  n_episodes: 10
  deterministic: false
threshold: -200.0
hyperparams_dir: /work/main/zoo_configs
eval_env_kwargs: {}
multirun: null
grid: {}
task: pendulum
group: fully observable
random:
  kind: random
  value: null
  name: ''
  episodes: 100
  seed: 0
  env_kwargs: {}
  note: ''
reference:
  kind: number
  value: -150.0
  name: ''
  episodes: 100
  seed: 0
  env_kwargs: {}
  note: a policy that swings up and holds the pendulum (about -150 per episode)
not_applicable:
  dqn: The algorithm only supports (Discrete,) as action spaces but Box(-2.0, 2.0,
    (1,), float32) was provided
  qrdqn: The algorithm only supports (Discrete,) as action spaces but Box(-2.0, 2.0,
    (1,), float32) was provided
left_out:
- ppo_lstm
