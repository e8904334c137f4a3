name: suite
algos:
- label: olpomdp_paper
  algo: olpomdp
- label: olpomdp_variant
  algo: olpomdp
- label: ars
  algo: ars
- label: a2c
  algo: a2c
- label: ppo
  algo: ppo
- label: dqn
  algo: dqn
- label: qrdqn
  algo: qrdqn
- label: ppo_lstm
  algo: ppo_lstm
seeds:
- 0
- 1
- 2
- 3
- 4
hyperparams_dir: /work/main/zoo_configs
tasks:
  uris:
    env: URIS/TargetFollowing-v0
    env_kwargs: {}
    eval_env_kwargs: {}
    eval:
      freq: 10000
      n_episodes: 10
      deterministic:
        default: false
        dqn: true
        qrdqn: true
    threshold: -130.0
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
      kind: controller
      value: null
      name: uris_auv.controllers.PursuitController
      episodes: 100
      seed: 0
      env_kwargs: {}
      note: ''
    algos:
    - olpomdp_paper
    - olpomdp_variant
    - ars
    - a2c
    - ppo
    - dqn
    - qrdqn
    n_timesteps:
      olpomdp_paper: 200000
      olpomdp_variant: 200000
      ars: 200000
      a2c: 200000
      ppo: 200000
      dqn: 200000
      qrdqn: 200000
    hyperparams_source:
      olpomdp_paper: zoo_configs/olpomdp_paper.yml [URIS/TargetFollowing-v0]
      olpomdp_variant: 'zoo_configs/olpomdp_variant.yml [URIS/TargetFollowing-v0]
        (tuned: suite_tuning)'
      ars: 'zoo_configs/ars.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
      a2c: 'zoo_configs/a2c.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
      ppo: 'zoo_configs/ppo.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
      dqn: 'zoo_configs/dqn.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
      qrdqn: 'zoo_configs/qrdqn.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
    not_applicable: {}
    left_out:
    - ppo_lstm
  cartpole:
    env: CartPole-v1
    env_kwargs: {}
    eval_env_kwargs: {}
    eval:
      freq: 5000
      n_episodes: 10
      deterministic:
        default: false
        dqn: true
        qrdqn: true
    threshold: 475.0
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
    algos:
    - olpomdp_paper
    - olpomdp_variant
    - ars
    - a2c
    - ppo
    - dqn
    - qrdqn
    n_timesteps:
      olpomdp_paper: 100000
      olpomdp_variant: 100000
      ars: 100000
      a2c: 100000
      ppo: 100000
      dqn: 100000
      qrdqn: 100000
    hyperparams_source:
      olpomdp_paper: 'zoo_configs/olpomdp_paper.yml [CartPole-v1] (tuned: suite_tuning)'
      olpomdp_variant: 'zoo_configs/olpomdp_variant.yml [CartPole-v1] (tuned: suite_tuning)'
      ars: rl-zoo3 2.9.2/ars.yml [CartPole-v1]
      a2c: rl-zoo3 2.9.2/a2c.yml [CartPole-v1]
      ppo: rl-zoo3 2.9.2/ppo.yml [CartPole-v1]
      dqn: rl-zoo3 2.9.2/dqn.yml [CartPole-v1]
      qrdqn: rl-zoo3 2.9.2/qrdqn.yml [CartPole-v1]
    not_applicable: {}
    left_out:
    - ppo_lstm
  acrobot:
    env: Acrobot-v1
    env_kwargs: {}
    eval_env_kwargs: {}
    eval:
      freq: 5000
      n_episodes: 10
      deterministic:
        default: false
        dqn: true
        qrdqn: true
    threshold: -100.0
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
    algos:
    - olpomdp_paper
    - olpomdp_variant
    - ars
    - a2c
    - ppo
    - dqn
    - qrdqn
    n_timesteps:
      olpomdp_paper: 100000
      olpomdp_variant: 100000
      ars: 100000
      a2c: 100000
      ppo: 100000
      dqn: 100000
      qrdqn: 100000
    hyperparams_source:
      olpomdp_paper: 'zoo_configs/olpomdp_paper.yml [Acrobot-v1] (tuned: suite_tuning)'
      olpomdp_variant: 'zoo_configs/olpomdp_variant.yml [Acrobot-v1] (tuned: suite_tuning)'
      ars: rl-zoo3 2.9.2/ars.yml [Acrobot-v1]
      a2c: rl-zoo3 2.9.2/a2c.yml [Acrobot-v1]
      ppo: rl-zoo3 2.9.2/ppo.yml [Acrobot-v1]
      dqn: rl-zoo3 2.9.2/dqn.yml [Acrobot-v1]
      qrdqn: rl-zoo3 2.9.2/qrdqn.yml [Acrobot-v1]
    not_applicable: {}
    left_out:
    - ppo_lstm
  mountaincar:
    env: MountainCar-v0
    env_kwargs: {}
    eval_env_kwargs: {}
    eval:
      freq: 6000
      n_episodes: 10
      deterministic:
        default: false
        dqn: true
        qrdqn: true
    threshold: -110.0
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
    algos:
    - olpomdp_paper
    - olpomdp_variant
    - ars
    - a2c
    - ppo
    - dqn
    - qrdqn
    n_timesteps:
      olpomdp_paper: 120000
      olpomdp_variant: 120000
      ars: 120000
      a2c: 120000
      ppo: 120000
      dqn: 120000
      qrdqn: 120000
    hyperparams_source:
      olpomdp_paper: 'zoo_configs/olpomdp_paper.yml [MountainCar-v0] (tuned: suite_tuning)'
      olpomdp_variant: 'zoo_configs/olpomdp_variant.yml [MountainCar-v0] (tuned: suite_tuning)'
      ars: rl-zoo3 2.9.2/ars.yml [MountainCar-v0]
      a2c: rl-zoo3 2.9.2/a2c.yml [MountainCar-v0]
      ppo: rl-zoo3 2.9.2/ppo.yml [MountainCar-v0]
      dqn: rl-zoo3 2.9.2/dqn.yml [MountainCar-v0]
      qrdqn: rl-zoo3 2.9.2/qrdqn.yml [MountainCar-v0]
    not_applicable: {}
    left_out:
    - ppo_lstm
  pendulum:
    env: Pendulum-v1
    env_kwargs: {}
    eval_env_kwargs: {}
    eval:
      freq: 5120
      n_episodes: 10
      deterministic: false
    threshold: -200.0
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
    algos:
    - olpomdp_paper
    - olpomdp_variant
    - ars
    - a2c
    - ppo
    n_timesteps:
      olpomdp_paper: 102400
      olpomdp_variant: 102400
      ars: 102400
      a2c: 102400
      ppo: 102400
    hyperparams_source:
      olpomdp_paper: 'zoo_configs/olpomdp_paper.yml [Pendulum-v1] (tuned: suite_tuning)'
      olpomdp_variant: 'zoo_configs/olpomdp_variant.yml [Pendulum-v1] (tuned: suite_tuning)'
      ars: rl-zoo3 2.9.2/ars.yml [Pendulum-v1]
      a2c: rl-zoo3 2.9.2/a2c.yml [Pendulum-v1]
      ppo: rl-zoo3 2.9.2/ppo.yml [Pendulum-v1]
    not_applicable:
      dqn: The algorithm only supports (Discrete,) as action spaces but Box(-2.0,
        2.0, (1,), float32) was provided
      qrdqn: The algorithm only supports (Discrete,) as action spaces but Box(-2.0,
        2.0, (1,), float32) was provided
    left_out:
    - ppo_lstm
  corridor:
    env: Aliased/ShortCorridor-v0
    env_kwargs: {}
    eval_env_kwargs: {}
    eval:
      freq: 2500
      n_episodes: 20
      deterministic:
        default: false
        dqn: true
        qrdqn: true
    threshold: -15.0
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
    algos:
    - olpomdp_paper
    - olpomdp_variant
    - ars
    - a2c
    - ppo
    - dqn
    - qrdqn
    - ppo_lstm
    n_timesteps:
      olpomdp_paper: 50000
      olpomdp_variant: 50000
      ars: 50000
      a2c: 50000
      ppo: 50000
      dqn: 50000
      qrdqn: 50000
      ppo_lstm: 50000
    hyperparams_source:
      olpomdp_paper: 'zoo_configs/olpomdp_paper.yml [Aliased/ShortCorridor-v0] (tuned:
        suite_tuning)'
      olpomdp_variant: 'zoo_configs/olpomdp_variant.yml [Aliased/ShortCorridor-v0]
        (tuned: suite_tuning)'
      ars: 'zoo_configs/ars.yml [Aliased/ShortCorridor-v0] (tuned: suite_tuning)'
      a2c: 'zoo_configs/a2c.yml [Aliased/ShortCorridor-v0] (tuned: suite_tuning)'
      ppo: 'zoo_configs/ppo.yml [Aliased/ShortCorridor-v0] (tuned: suite_tuning)'
      dqn: 'zoo_configs/dqn.yml [Aliased/ShortCorridor-v0] (tuned: suite_tuning)'
      qrdqn: 'zoo_configs/qrdqn.yml [Aliased/ShortCorridor-v0] (tuned: suite_tuning)'
      ppo_lstm: zoo_configs/ppo_lstm.yml [Aliased/ShortCorridor-v0]
    not_applicable: {}
    left_out: []
  gridworld:
    env: Aliased/Gridworld-v0
    env_kwargs: {}
    eval_env_kwargs: {}
    eval:
      freq: 2500
      n_episodes: 20
      deterministic:
        default: false
        dqn: true
        qrdqn: true
    threshold: -5.0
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
    algos:
    - olpomdp_paper
    - olpomdp_variant
    - ars
    - a2c
    - ppo
    - dqn
    - qrdqn
    - ppo_lstm
    n_timesteps:
      olpomdp_paper: 50000
      olpomdp_variant: 50000
      ars: 50000
      a2c: 50000
      ppo: 50000
      dqn: 50000
      qrdqn: 50000
      ppo_lstm: 50000
    hyperparams_source:
      olpomdp_paper: 'zoo_configs/olpomdp_paper.yml [Aliased/Gridworld-v0] (tuned:
        suite_tuning)'
      olpomdp_variant: 'zoo_configs/olpomdp_variant.yml [Aliased/Gridworld-v0] (tuned:
        suite_tuning)'
      ars: 'zoo_configs/ars.yml [Aliased/Gridworld-v0] (tuned: suite_tuning)'
      a2c: 'zoo_configs/a2c.yml [Aliased/Gridworld-v0] (tuned: suite_tuning)'
      ppo: 'zoo_configs/ppo.yml [Aliased/Gridworld-v0] (tuned: suite_tuning)'
      dqn: 'zoo_configs/dqn.yml [Aliased/Gridworld-v0] (tuned: suite_tuning)'
      qrdqn: 'zoo_configs/qrdqn.yml [Aliased/Gridworld-v0] (tuned: suite_tuning)'
      ppo_lstm: zoo_configs/ppo_lstm.yml [Aliased/Gridworld-v0]
    not_applicable: {}
    left_out: []
  uris_no_rates:
    env: URIS/TargetFollowing-v0
    env_kwargs:
      observe_rates: false
    eval_env_kwargs: {}
    eval:
      freq: 10000
      n_episodes: 10
      deterministic:
        default: false
        dqn: true
        qrdqn: true
    threshold: -130.0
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
    algos:
    - olpomdp_paper
    - olpomdp_variant
    - ars
    - a2c
    - ppo
    - dqn
    - qrdqn
    - ppo_lstm
    n_timesteps:
      olpomdp_paper: 200000
      olpomdp_variant: 200000
      ars: 200000
      a2c: 200000
      ppo: 200000
      dqn: 200000
      qrdqn: 200000
      ppo_lstm: 200000
    hyperparams_source:
      olpomdp_paper: zoo_configs/olpomdp_paper.yml [URIS/TargetFollowing-v0]
      olpomdp_variant: 'zoo_configs/olpomdp_variant.yml [URIS/TargetFollowing-v0]
        (tuned: suite_tuning)'
      ars: 'zoo_configs/ars.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
      a2c: 'zoo_configs/a2c.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
      ppo: 'zoo_configs/ppo.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
      dqn: 'zoo_configs/dqn.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
      qrdqn: 'zoo_configs/qrdqn.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
      ppo_lstm: zoo_configs/ppo_lstm.yml [URIS/TargetFollowing-v0]
    not_applicable: {}
    left_out: []
  uris_noisy:
    env: URIS/TargetFollowing-v0
    env_kwargs:
      distance_noise: 1.0
      angle_noise: 0.2
      dropout: 0.3
    eval_env_kwargs: {}
    eval:
      freq: 10000
      n_episodes: 10
      deterministic:
        default: false
        dqn: true
        qrdqn: true
    threshold: -130.0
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
      env_kwargs: {}
      note: ''
    algos:
    - olpomdp_paper
    - olpomdp_variant
    - ars
    - a2c
    - ppo
    - dqn
    - qrdqn
    - ppo_lstm
    n_timesteps:
      olpomdp_paper: 200000
      olpomdp_variant: 200000
      ars: 200000
      a2c: 200000
      ppo: 200000
      dqn: 200000
      qrdqn: 200000
      ppo_lstm: 200000
    hyperparams_source:
      olpomdp_paper: zoo_configs/olpomdp_paper.yml [URIS/TargetFollowing-v0]
      olpomdp_variant: 'zoo_configs/olpomdp_variant.yml [URIS/TargetFollowing-v0]
        (tuned: suite_tuning)'
      ars: 'zoo_configs/ars.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
      a2c: 'zoo_configs/a2c.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
      ppo: 'zoo_configs/ppo.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
      dqn: 'zoo_configs/dqn.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
      qrdqn: 'zoo_configs/qrdqn.yml [URIS/TargetFollowing-v0] (tuned: suite_tuning)'
      ppo_lstm: zoo_configs/ppo_lstm.yml [URIS/TargetFollowing-v0]
    not_applicable: {}
    left_out: []
