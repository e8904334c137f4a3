name: suite.gridworld
env: Aliased/Gridworld-v0
env_kwargs: {}
algos:
- label: olpomdp_paper
  algo: olpomdp
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 100000.0
    learning_rate: 1.3132386271092402e-06
    beta: 0.5983872549157063
    policy_kwargs: dict(net_arch=[16])
  n_timesteps: 50000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/olpomdp_paper.yml [Aliased/Gridworld-v0] (tuned:
    suite_tuning)'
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
    learning_rate: 3.985289249491629e-06
    beta: 0.9998011726550771
    policy_kwargs: dict(net_arch=[64, 64])
  n_timesteps: 50000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/olpomdp_variant.yml [Aliased/Gridworld-v0] (tuned:
    suite_tuning)'
  entry: olpomdp_variant
- label: ars
  algo: ars
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 250000.0
    learning_rate: 0.00044225442259978486
    delta_std: 0.18480137906077673
    n_delta: 16
    n_top: 9
  n_timesteps: 50000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/ars.yml [Aliased/Gridworld-v0] (tuned: suite_tuning)'
  entry: ars
- label: a2c
  algo: a2c
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 100000.0
    policy_kwargs: dict(net_arch=dict(pi=[256, 256], vf=[256, 256]), activation_fn=nn.ReLU)
    n_steps: 64
    learning_rate: 0.00016991249648918815
    max_grad_norm: 1.54150100638904
    ent_coef: 0.0006324137519055397
    gamma: 0.9970982677179236
    gae_lambda: 0.9323805462244812
  n_timesteps: 50000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/a2c.yml [Aliased/Gridworld-v0] (tuned: suite_tuning)'
  entry: a2c
- label: ppo
  algo: ppo
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 100000.0
    policy_kwargs: dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh)
    learning_rate: 0.00034217652568599953
    ent_coef: 0.0004948403294040553
    clip_range: 0.4
    n_epochs: 10
    max_grad_norm: 0.6550904853612189
    gamma: 0.994652915302086
    gae_lambda: 0.9998484079538862
    batch_size: 32
    n_steps: 256
  n_timesteps: 50000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/ppo.yml [Aliased/Gridworld-v0] (tuned: suite_tuning)'
  entry: ppo
- label: dqn
  algo: dqn
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 100000.0
    buffer_size: 50000
    learning_rate: 0.0013484213759752304
    train_freq: 1
    exploration_final_eps: 0.017425859940308142
    exploration_fraction: 0.01010919872016286
    target_update_interval: 3394
    gamma: 0.9979576185974335
    batch_size: 128
    gradient_steps: 1
    policy_kwargs: dict(net_arch=[400, 300])
  n_timesteps: 50000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/dqn.yml [Aliased/Gridworld-v0] (tuned: suite_tuning)'
  entry: dqn
- label: qrdqn
  algo: qrdqn
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 100000.0
    buffer_size: 50000
    learning_rate: 1.157183531722448e-05
    train_freq: 3
    exploration_final_eps: 0.06544026895198062
    exploration_fraction: 0.34579454058989023
    target_update_interval: 1
    gamma: 0.989574866886518
    batch_size: 8
    gradient_steps: 1
    policy_kwargs: dict(net_arch=[64, 64], n_quantiles=30)
  n_timesteps: 50000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/qrdqn.yml [Aliased/Gridworld-v0] (tuned: suite_tuning)'
  entry: qrdqn
- label: ppo_lstm
  algo: ppo_lstm
  hyperparams:
    policy: MlpLstmPolicy
    n_timesteps: 200000.0
    n_envs: 8
    n_steps: 128
    batch_size: 1024
    n_epochs: 4
    learning_rate: 0.001
    gamma: 0.98
    ent_coef: 0.0
    policy_kwargs: dict(net_arch=[64, 64], ortho_init=False, lstm_hidden_size=64)
  n_timesteps: 50000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: zoo_configs/ppo_lstm.yml [Aliased/Gridworld-v0]
  entry: ppo_lstm
seeds:
- 0
- 1
- 2
- 3
- 4
eval:
  freq: 2500
  n_episodes: 20
  deterministic:
    default: false
    dqn: true
    qrdqn: true
threshold: -5.0
hyperparams_dir: /work/main/zoo_configs
eval_env_kwargs: {}
multirun: null
grid: {}
task: gridworld
group: partially observable
random:
  kind: random_exact
  value: -13.27998800490048
  name: aliased_tasks.gridworld
  episodes: 100
  seed: 0
  env_kwargs: {}
  note: ''
reference:
  kind: optimum
  value: -3.8
  name: aliased_tasks.gridworld_optimum
  episodes: 100
  seed: 0
  env_kwargs: {}
  note: ''
not_applicable: {}
left_out: []
