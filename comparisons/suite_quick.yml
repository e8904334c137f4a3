# Every task and every algorithm of the DPS-against-value-methods study (issue 27), at tiny budgets and 2 seeds: a
# check that the whole suite runs and reports end to end (compare -> report -> TensorBoard), not a result.
#   sb3-olpomdp compare comparisons/suite_quick.yml --plan --jobs 2        # what it costs here, first
#   sb3-olpomdp compare comparisons/suite_quick.yml --out runs/suite_quick --jobs 2
#   sb3-olpomdp report runs/suite_quick
# Hyperparameters per (algo, env id) from zoo_configs/<algo>.yml, else rl-zoo3's own files (each cell's source is
# in the report's tasks.md); the budgets below are far too small for any of them to learn.
name: suite_quick
algos:
  olpomdp: {}                       # the paper's settings on URIS (alpha 1e-5, beta 0.999, 4-3-4 net); zoo_configs elsewhere
  olpomdp_variant:                  # the convergence variant (comparisons/quick.yml) on the SB3 path; its obs_scale
    algo: olpomdp                   # is left out: it is URIS's four inputs, and the tasks' inputs differ
    learning_rate: !!float 5e-5
    beta: 0.998
    baseline: average
    baseline_rate: !!float 1e-3
    trace_reset: true
    step_rule: adam
  ars: {}
  a2c: {}
  ppo: {}
  dqn: {}
  qrdqn: {}
  ppo_lstm: {n_epochs: 1}           # RecurrentPPO: on the partially observable tasks only (the others' algos: lists);
                                    # one epoch per rollout here: its LSTM updates are most of this suite's time
seeds: 2
eval: {freq: 2048, n_episodes: 2, deterministic: false}   # at the start and the end; each policy as it acts
tasks:
  # ---- fully observable
  uris:
    env: URIS/TargetFollowing-v0    # the paper's protocol: robot and target uniform in [-20, 20]^2
    n_timesteps: 2048
    threshold: -130                 # the pursuit controller's -84 minus a margin (comparisons/dps_vs_value.yml)
    random: {episodes: 10}
    reference: {controller: uris_auv.controllers.PursuitController, episodes: 10}
    algos: [olpomdp, olpomdp_variant, ars, a2c, ppo, dqn, qrdqn]
    group: fully observable
  cartpole:
    env: CartPole-v1
    n_timesteps: 2048
    threshold: 475
    random: {episodes: 10}
    reference: reward_threshold     # 475
    algos: [olpomdp, olpomdp_variant, ars, a2c, ppo, dqn, qrdqn]
    group: fully observable
  acrobot:
    env: Acrobot-v1
    n_timesteps: 2048
    threshold: -100
    random: {episodes: 10}
    reference: reward_threshold     # -100
    algos: [olpomdp, olpomdp_variant, ars, a2c, ppo, dqn, qrdqn]
    group: fully observable
  mountaincar:
    env: MountainCar-v0
    n_timesteps: 2048
    threshold: -110
    random: {episodes: 10}
    reference: reward_threshold     # -110
    algos: [olpomdp, olpomdp_variant, ars, a2c, ppo, dqn, qrdqn]
    group: fully observable
  pendulum:
    env: Pendulum-v1                # Box actions: dqn and qrdqn are listed as not applicable
    n_timesteps: 2048               # olpomdp's Pendulum section has 256 envs: a multiple of 256
    threshold: -200
    random: {episodes: 10}
    reference: {score: -150, note: "a policy that swings up and holds the pendulum (about -150 per episode)"}
    algos: [olpomdp, olpomdp_variant, ars, a2c, ppo, dqn, qrdqn]
    group: fully observable
  # ---- partially observable
  corridor:
    env: Aliased/ShortCorridor-v0   # Sutton & Barto Ex. 13.1: every deterministic memoryless policy scores -500
    n_timesteps: 2048
    threshold: -15
    random: {exact: aliased_tasks.short_corridor}        # -12: right with probability 1/2 is nearly optimal
    reference: {optimum: aliased_tasks.short_corridor_optimum}   # -(6 + 4 sqrt 2), about -11.66
    group: partially observable
  gridworld:
    env: Aliased/Gridworld-v0
    n_timesteps: 2048
    threshold: -6
    random: {exact: aliased_tasks.gridworld}
    reference: {optimum: aliased_tasks.gridworld_optimum}        # -19/5
    group: partially observable
  uris_no_rates:
    env: URIS/TargetFollowing-v0
    env_kwargs: {observe_rates: false}   # the network sees (d, e) only
    n_timesteps: 2048
    threshold: -130
    random: {episodes: 10}
    reference: {controller: uris_auv.controllers.PursuitController, episodes: 10, env_kwargs: {observe_rates: true}}
    group: partially observable     # the reference: the controller with the rates it needs
  uris_noise:
    env: URIS/TargetFollowing-v0
    env_kwargs: {distance_noise: 1.0, angle_noise: 0.2}
    n_timesteps: 2048
    threshold: -130
    random: {episodes: 10}
    reference: {controller: uris_auv.controllers.PursuitController, episodes: 10}
    group: partially observable
  uris_dropout:
    env: URIS/TargetFollowing-v0
    env_kwargs: {dropout: 0.3}
    n_timesteps: 2048
    threshold: -130
    random: {episodes: 10}
    reference: {controller: uris_auv.controllers.PursuitController, episodes: 10}
    group: partially observable
