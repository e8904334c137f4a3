name: suite.uris_no_rates
env: URIS/TargetFollowing-v0
env_kwargs:
  observe_rates: false
algos:
- label: olpomdp_paper
  algo: olpomdp
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 1000000.0
    learning_rate: 1.0e-05
    beta: 0.999
    policy_kwargs: dict(net_arch=[3])
  n_timesteps: 200000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: zoo_configs/olpomdp_paper.yml [URIS/TargetFollowing-v0]
  entry: olpomdp_paper
- label: olpomdp_variant
  algo: olpomdp
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 5000000.0
    baseline: average
    baseline_rate: 0.001
    trace_reset: true
    step_rule: adam
    learning_rate: 0.0005547119471592127
    beta: 0.9557957513022971
    policy_kwargs: dict(net_arch=[3])
  n_timesteps: 200000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/olpomdp_variant.yml [URIS/TargetFollowing-v0] (tuned:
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
  n_timesteps: 200000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/ars.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
  entry: ars
- label: a2c
  algo: a2c
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 250000.0
    n_envs: 8
    policy_kwargs: dict(net_arch=dict(pi=[256, 256], vf=[256, 256]), activation_fn=nn.ReLU)
    n_steps: 64
    learning_rate: 7.626239435868428e-05
    max_grad_norm: 1.6459325647405298
    ent_coef: 5.0380727944402004e-05
    gamma: 0.9838180872716742
    gae_lambda: 0.9221984442309858
  n_timesteps: 200000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/a2c.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
  entry: a2c
- label: ppo
  algo: ppo
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 250000.0
    n_envs: 8
    policy_kwargs: dict(net_arch=dict(pi=[256, 256], vf=[256, 256]), activation_fn=nn.ReLU)
    learning_rate: 9.437183529913972e-05
    ent_coef: 0.0003320922888698158
    clip_range: 0.3
    n_epochs: 20
    max_grad_norm: 0.4207612989364078
    gamma: 0.9968874382909099
    gae_lambda: 0.9956882899413145
    batch_size: 64
    n_steps: 1024
  n_timesteps: 200000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/ppo.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
  entry: ppo
- label: dqn
  algo: dqn
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 150000.0
    buffer_size: 100000
    learning_starts: 1000
    exploration_initial_eps: 0.1
    learning_rate: 0.0003091962989857713
    train_freq: 4
    exploration_final_eps: 0.1843899139137469
    exploration_fraction: 0.1546671151898897
    target_update_interval: 52
    gamma: 0.9833973904097527
    batch_size: 32
    gradient_steps: 1
    policy_kwargs: dict(net_arch=[256, 256])
  n_timesteps: 200000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/dqn.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
  entry: dqn
- label: qrdqn
  algo: qrdqn
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 150000.0
    buffer_size: 100000
    learning_starts: 1000
    exploration_initial_eps: 0.1
    learning_rate: 6.766269923773129e-05
    train_freq: 9
    exploration_final_eps: 0.1426469145145693
    exploration_fraction: 0.26293628313967987
    target_update_interval: 92
    gamma: 0.9981093426495559
    batch_size: 32
    gradient_steps: 1
    policy_kwargs: dict(net_arch=[256, 256], n_quantiles=64)
  n_timesteps: 200000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/qrdqn.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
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
  n_timesteps: 200000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: zoo_configs/ppo_lstm.yml [URIS/TargetFollowing-v0]
  entry: ppo_lstm
seeds:
- 0
- 1
- 2
- 3
- 4
eval:
  freq: 10000
  n_episodes: 10
  deterministic:
    default: false
    dqn: true
    qrdqn: true
threshold: -130.0
hyperparams_dir: /work/main/zoo_configs
eval_env_kwargs: {}
multirun: null
grid: {}
task: uris_no_rates
group: partially observable
random:
  kind: random
  value: null
  name: ''
  episodes: 100
  seed: 0
  env_kwargs: {}
  note: ''
reference:
  kind: controller
  value: null
  name: uris_auv.controllers.PursuitController
  episodes: 100
  seed: 0
  env_kwargs:
    observe_rates: true
  note: ''
not_applicable: {}
left_out: []
