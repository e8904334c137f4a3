name: suite.cartpole
env: CartPole-v1
env_kwargs: {}
algos:
- label: olpomdp_paper
  algo: olpomdp
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 100000.0
    learning_rate: 1.5537958112065037e-06
    beta: 0.9949379885815028
    policy_kwargs: dict(net_arch=[16])
  n_timesteps: 100000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/olpomdp_paper.yml [CartPole-v1] (tuned: suite_tuning)'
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
    learning_rate: 0.0016961746387291002
    beta: 0.9958445126102095
    policy_kwargs: dict(net_arch=[16])
  n_timesteps: 100000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/olpomdp_variant.yml [CartPole-v1] (tuned: suite_tuning)'
  entry: olpomdp_variant
- label: ars
  algo: ars
  hyperparams:
    n_envs: 1
    n_timesteps: 50000.0
    policy: LinearPolicy
    n_delta: 2
  n_timesteps: 100000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/ars.yml [CartPole-v1]
  entry: ars
- label: a2c
  algo: a2c
  hyperparams:
    n_envs: 8
    n_timesteps: 500000.0
    policy: MlpPolicy
    ent_coef: 0.0
  n_timesteps: 100000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/a2c.yml [CartPole-v1]
  entry: a2c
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
  n_timesteps: 100000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/ppo.yml [CartPole-v1]
  entry: ppo
- label: dqn
  algo: dqn
  hyperparams:
    n_timesteps: 50000.0
    policy: MlpPolicy
    learning_rate: 0.0023
    batch_size: 64
    buffer_size: 100000
    learning_starts: 1000
    gamma: 0.99
    target_update_interval: 10
    train_freq: 256
    gradient_steps: 128
    exploration_fraction: 0.16
    exploration_final_eps: 0.04
    policy_kwargs: dict(net_arch=[256, 256])
  n_timesteps: 100000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/dqn.yml [CartPole-v1]
  entry: dqn
- label: qrdqn
  algo: qrdqn
  hyperparams:
    n_timesteps: 50000.0
    policy: MlpPolicy
    learning_rate: 0.0023
    batch_size: 64
    buffer_size: 100000
    learning_starts: 1000
    gamma: 0.99
    target_update_interval: 10
    train_freq: 256
    gradient_steps: 128
    exploration_fraction: 0.16
    exploration_final_eps: 0.04
    policy_kwargs: dict(net_arch=[256, 256], n_quantiles=10)
  n_timesteps: 100000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: rl-zoo3 2.9.2/qrdqn.yml [CartPole-v1]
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
threshold: 475.0
hyperparams_dir: /work/main/zoo_configs
eval_env_kwargs: {}
multirun: null
grid: {}
task: cartpole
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
  value: 475.0
  name: ''
  episodes: 100
  seed: 0
  env_kwargs: {}
  note: ''
not_applicable: {}
left_out:
- ppo_lstm
