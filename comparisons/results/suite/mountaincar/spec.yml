name: suite.mountaincar
env: MountainCar-v0
env_kwargs: {}
algos:
- label: olpomdp_paper
  algo: olpomdp
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 100000.0
    learning_rate: 0.0005547119471592127
    beta: 0.9557957513022971
    policy_kwargs: dict(net_arch=[3])
  n_timesteps: 120000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/olpomdp_paper.yml [MountainCar-v0] (tuned: suite_tuning)'
  entry: olpomdp_paper
- label: olpomdp_variant
  algo: olpomdp
  hyperparams:
    policy: MlpPolicy
    n_envs: 4
    n_timesteps: 100000.0
    baseline: average
    baseline_rate: 0.001
    trace_reset: true
    step_rule: adam
    learning_rate: 0.0005547119471592127
    beta: 0.9557957513022971
    policy_kwargs: dict(net_arch=[3])
  n_timesteps: 120000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/olpomdp_variant.yml [MountainCar-v0] (tuned: suite_tuning)'
  entry: olpomdp_variant
- label: ars
  algo: ars
  hyperparams:
    n_envs: 1
    n_timesteps: 500000.0
    policy: MlpPolicy
    normalize: dict(norm_obs=True, norm_reward=False)
    learning_rate: 0.018
    n_delta: 8
    n_top: 1
    delta_std: 0.1
    policy_kwargs: dict(net_arch=[16])
    zero_policy: false
  n_timesteps: 120000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/ars.yml [MountainCar-v0]
  entry: ars
- label: a2c
  algo: a2c
  hyperparams:
    normalize: true
    n_envs: 16
    n_timesteps: 1000000.0
    policy: MlpPolicy
    ent_coef: 0.0
  n_timesteps: 120000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/a2c.yml [MountainCar-v0]
  entry: a2c
- label: ppo
  algo: ppo
  hyperparams:
    normalize: true
    n_envs: 16
    n_timesteps: 1000000.0
    policy: MlpPolicy
    n_steps: 16
    gae_lambda: 0.98
    gamma: 0.99
    n_epochs: 4
    ent_coef: 0.0
  n_timesteps: 120000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/ppo.yml [MountainCar-v0]
  entry: ppo
- label: dqn
  algo: dqn
  hyperparams:
    n_timesteps: 120000.0
    policy: MlpPolicy
    learning_rate: 0.004
    batch_size: 128
    buffer_size: 10000
    learning_starts: 1000
    gamma: 0.98
    target_update_interval: 600
    train_freq: 16
    gradient_steps: 8
    exploration_fraction: 0.2
    exploration_final_eps: 0.07
    policy_kwargs: dict(net_arch=[256, 256])
  n_timesteps: 120000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/dqn.yml [MountainCar-v0]
  entry: dqn
- label: qrdqn
  algo: qrdqn
  hyperparams:
    n_timesteps: 120000.0
    policy: MlpPolicy
    learning_rate: 0.004
    batch_size: 128
    buffer_size: 10000
    learning_starts: 1000
    gamma: 0.98
    target_update_interval: 600
    train_freq: 16
    gradient_steps: 8
    exploration_fraction: 0.2
    exploration_final_eps: 0.07
    policy_kwargs: dict(net_arch=[256, 256], n_quantiles=25)
  n_timesteps: 120000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/qrdqn.yml [MountainCar-v0]
  entry: qrdqn
seeds:
- 0
- 1
- 2
- 3
- 4
eval:
  freq: 6000
  n_episodes: 10
  deterministic:
    default: false
    dqn: true
    qrdqn: true
threshold: -110.0
hyperparams_dir: /work/main/zoo_configs
eval_env_kwargs: {}
multirun: null
grid: {}
task: mountaincar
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
  kind: reward_threshold
  value: -110.0
  name: ''
  episodes: 100
  seed: 0
  env_kwargs: {}
  note: ''
not_applicable: {}
left_out:
- ppo_lstm
