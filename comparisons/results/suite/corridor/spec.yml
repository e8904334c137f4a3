name: suite.corridor
env: Aliased/ShortCorridor-v0
env_kwargs: {}
algos:
- label: olpomdp_paper
  algo: olpomdp
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 100000.0
    learning_rate: 1.2061779723407113e-06
    beta: 0.5622682842909199
    policy_kwargs: dict(net_arch=[3])
  n_timesteps: 50000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/olpomdp_paper.yml [Aliased/ShortCorridor-v0] (tuned:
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
    learning_rate: 0.0005547119471592127
    beta: 0.9557957513022971
    policy_kwargs: dict(net_arch=[3])
  n_timesteps: 50000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/olpomdp_variant.yml [Aliased/ShortCorridor-v0]
    (tuned: suite_tuning)'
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
  hyperparams_source: 'zoo_configs/ars.yml [Aliased/ShortCorridor-v0] (tuned: suite_tuning)'
  entry: ars
- label: a2c
  algo: a2c
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 100000.0
    policy_kwargs: dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.ReLU)
    n_steps: 512
    learning_rate: 0.00029680927283562777
    max_grad_norm: 0.5437005885953788
    ent_coef: 0.040990424822804454
    gamma: 0.9914204321622865
    gae_lambda: 0.999773627703026
  n_timesteps: 50000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/a2c.yml [Aliased/ShortCorridor-v0] (tuned: suite_tuning)'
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
  hyperparams_source: 'zoo_configs/ppo.yml [Aliased/ShortCorridor-v0] (tuned: suite_tuning)'
  entry: ppo
- label: dqn
  algo: dqn
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 100000.0
    buffer_size: 50000
    learning_rate: 0.0002437679519894711
    train_freq: 6
    exploration_final_eps: 0.12917882261333122
    exploration_fraction: 0.21879360563134626
    target_update_interval: 6353
    gamma: 0.9977118863315245
    batch_size: 512
    gradient_steps: 2
    policy_kwargs: dict(net_arch=[64, 64])
  n_timesteps: 50000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/dqn.yml [Aliased/ShortCorridor-v0] (tuned: suite_tuning)'
  entry: dqn
- label: qrdqn
  algo: qrdqn
  hyperparams:
    policy: MlpPolicy
    n_timesteps: 100000.0
    buffer_size: 50000
    learning_rate: 0.0001415115304824913
    train_freq: 9
    exploration_final_eps: 0.04705198539840729
    exploration_fraction: 0.31573772879319906
    target_update_interval: 23
    gamma: 0.9970810682582562
    batch_size: 8
    gradient_steps: 1
    policy_kwargs: dict(net_arch=[256, 256], n_quantiles=52)
  n_timesteps: 50000
  engine: sb3
  env_kwargs: {}
  cell: ''
  runs: 1
  hyperparams_source: 'zoo_configs/qrdqn.yml [Aliased/ShortCorridor-v0] (tuned: suite_tuning)'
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
  hyperparams_source: zoo_configs/ppo_lstm.yml [Aliased/ShortCorridor-v0]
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
threshold: -15.0
hyperparams_dir: /work/main/zoo_configs
eval_env_kwargs: {}
multirun: null
grid: {}
task: corridor
group: partially observable
random:
  kind: deterministic_exact
  value: -500.0
  name: aliased_tasks.short_corridor_best_deterministic
  episodes: 100
  seed: 0
  env_kwargs: {}
  note: ''
reference:
  kind: optimum
  value: -11.65685424949238
  name: aliased_tasks.short_corridor_optimum
  episodes: 100
  seed: 0
  env_kwargs: {}
  note: ''
not_applicable: {}
left_out: []
