name: suite.acrobot
env: Acrobot-v1
env_kwargs: {}
algos:
- label: olpomdp_paper
  algo: olpomdp
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 100000.0
    learning_rate: 1.5024531368947443e-05
    beta: 0.9924119830950668
    policy_kwargs: dict(net_arch=[3])
  n_timesteps: 100000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/olpomdp_paper.yml [Acrobot-v1] (tuned: suite_tuning)'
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
  n_timesteps: 100000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/olpomdp_variant.yml [Acrobot-v1] (tuned: suite_tuning)'
  entry: olpomdp_variant
- label: ars
  algo: ars
  hyperparams:
    n_envs: 1
    n_timesteps: 500000.0
    policy: MlpPolicy
    normalize: dict(norm_obs=True, norm_reward=False)
    learning_rate: 0.018
    n_delta: 4
    n_top: 1
    delta_std: 0.1
    policy_kwargs: dict(net_arch=[16])
    zero_policy: false
  n_timesteps: 100000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/ars.yml [Acrobot-v1]
  entry: ars
- label: a2c
  algo: a2c
  hyperparams:
    normalize: true
    n_envs: 16
    n_timesteps: 500000.0
    policy: MlpPolicy
    ent_coef: 0.0
  n_timesteps: 100000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/a2c.yml [Acrobot-v1]
  entry: a2c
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
  n_timesteps: 100000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/ppo.yml [Acrobot-v1]
  entry: ppo
- label: dqn
  algo: dqn
  hyperparams:
    n_timesteps: 100000.0
    policy: MlpPolicy
    learning_rate: 0.00063
    batch_size: 128
    buffer_size: 50000
    learning_starts: 0
    gamma: 0.99
    target_update_interval: 250
    train_freq: 4
    gradient_steps: -1
    exploration_fraction: 0.12
    exploration_final_eps: 0.1
    policy_kwargs: dict(net_arch=[256, 256])
  n_timesteps: 100000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/dqn.yml [Acrobot-v1]
  entry: dqn
- label: qrdqn
  algo: qrdqn
  hyperparams:
    n_timesteps: 100000.0
    policy: MlpPolicy
    learning_rate: 0.00063
    batch_size: 128
    buffer_size: 50000
    learning_starts: 0
    gamma: 0.99
    target_update_interval: 250
    train_freq: 4
    gradient_steps: -1
    exploration_fraction: 0.12
    exploration_final_eps: 0.1
    policy_kwargs: dict(net_arch=[256, 256], n_quantiles=25)
  n_timesteps: 100000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/qrdqn.yml [Acrobot-v1]
  entry: qrdqn
seeds:
- 0
- 1
- 2
- 3
- 4
eval:
  freq: 5000
  n_episodes: 10
  deterministic:
    default: false
    dqn: true
    qrdqn: true
threshold: -100.0
hyperparams_dir: /work/main/zoo_configs
eval_env_kwargs: {}
multirun: null
grid: {}
task: acrobot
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
  value: -100.0
  name: ''
  episodes: 100
  seed: 0
  env_kwargs: {}
  note: ''
not_applicable: {}
left_out:
- ppo_lstm
