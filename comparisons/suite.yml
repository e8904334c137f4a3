# The study of issue 27: direct policy search against value methods across tasks, fully and partially observable.
# Fixed before any of its results were seen (the grid, the budgets, the evaluation, the thresholds and the
# normalisation); comparisons/results/suite/README.md says why each is what it is and what is measured.
#   sb3-olpomdp tune comparisons/suite_tuning.yml --out comparisons/results/suite/tuning --jobs 2   # first, then --export
#   sb3-olpomdp compare comparisons/suite.yml --out runs/suite --jobs 2 --resume
#   sb3-olpomdp report runs/suite
# Hyperparameters per (algo, env id): rl-zoo3's published section where there is one, else the section in
# zoo_configs/<label>.yml (zoo_configs/<algo>.yml) as tuned by suite_tuning.yml, the same budget for every tuned cell.
name: suite
algos:
  olpomdp_paper: {algo: olpomdp}    # the paper's update (Table 1): zoo_configs/olpomdp_paper.yml
  olpomdp_variant: {algo: olpomdp}  # baseline + Adam + trace reset: zoo_configs/olpomdp_variant.yml
  ars: {}                           # sb3-contrib's ARS (direct policy search, deterministic policy)
  a2c: {}
  ppo: {}
  dqn: {}
  qrdqn: {}
  ppo_lstm: {}                      # sb3-contrib's RecurrentPPO: the partially observable tasks only
seeds: 5
hyperparams: ../zoo_configs
# Each learner's policy as its method defines it: greedy in Q for DQN and QR-DQN (their exploration is a device of
# training), sampled for the stochastic policies. ARS's policy is deterministic (SB3-contrib's ARSPolicy).
eval: {freq: 10000, n_episodes: 10, deterministic: {default: false, dqn: true, qrdqn: true}}
tasks:
  # ---- fully observable
  uris:
    env: URIS/TargetFollowing-v0    # the paper's protocol: robot and target uniform in [-20, 20]^2, 500-step episodes
    n_timesteps: 200000
    threshold: -130                 # the pursuit controller's -84 minus about 4 SE of a 10-episode mean
    random: {episodes: 100}
    reference: {controller: uris_auv.controllers.PursuitController, episodes: 100}
    algos: [olpomdp_paper, olpomdp_variant, ars, a2c, ppo, dqn, qrdqn]
    group: fully observable
  cartpole:
    env: CartPole-v1
    n_timesteps: 100000
    eval: {freq: 5000, n_episodes: 10, deterministic: {default: false, dqn: true, qrdqn: true}}
    threshold: 475
    random: {episodes: 100}
    reference: reward_threshold     # 475
    algos: [olpomdp_paper, olpomdp_variant, ars, a2c, ppo, dqn, qrdqn]
    group: fully observable
  acrobot:
    env: Acrobot-v1
    n_timesteps: 100000
    eval: {freq: 5000, n_episodes: 10, deterministic: {default: false, dqn: true, qrdqn: true}}
    threshold: -100
    random: {episodes: 100}
    reference: reward_threshold     # -100
    algos: [olpomdp_paper, olpomdp_variant, ars, a2c, ppo, dqn, qrdqn]
    group: fully observable
  mountaincar:
    env: MountainCar-v0
    n_timesteps: 120000
    eval: {freq: 6000, n_episodes: 10, deterministic: {default: false, dqn: true, qrdqn: true}}
    threshold: -110
    random: {episodes: 100}
    reference: reward_threshold     # -110
    algos: [olpomdp_paper, olpomdp_variant, ars, a2c, ppo, dqn, qrdqn]
    group: fully observable
  pendulum:
    env: Pendulum-v1                # Box actions: dqn and qrdqn are listed as not applicable
    n_timesteps: 102400             # a multiple of olpomdp_variant's 256 envs
    eval: {freq: 5120, n_episodes: 10, deterministic: {default: false, dqn: true, qrdqn: true}}
    threshold: -200
    random: {episodes: 100}
    reference: {score: -150, note: "a policy that swings up and holds the pendulum (about -150 per episode)"}
    algos: [olpomdp_paper, olpomdp_variant, ars, a2c, ppo, dqn, qrdqn]
    group: fully observable
  # ---- partially observable
  corridor:
    env: Aliased/ShortCorridor-v0   # Sutton & Barto Ex. 13.1: one observation for three states, 500-step limit
    n_timesteps: 50000
    eval: {freq: 2500, n_episodes: 20, deterministic: {default: false, dqn: true, qrdqn: true}}
    threshold: -15                  # the optimum -11.66 clears it; no deterministic memoryless policy can (-500)
    # 0 = the best deterministic memoryless policy (-500: every greedy policy of a memoryless value method),
    # 1 = the optimum (-(6 + 4 sqrt 2)); the uniform random policy (-12) is nearly optimal here, so it cannot be 0
    random: {exact: aliased_tasks.short_corridor_best_deterministic}
    reference: {optimum: aliased_tasks.short_corridor_optimum}
    group: partially observable
  gridworld:
    env: Aliased/Gridworld-v0
    n_timesteps: 50000
    eval: {freq: 2500, n_episodes: 20, deterministic: {default: false, dqn: true, qrdqn: true}}
    threshold: -5                   # between the best deterministic memoryless policy (-5.4) and the optimum (-3.8)
    random: {exact: aliased_tasks.gridworld}                 # -13.28 (exact)
    reference: {optimum: aliased_tasks.gridworld_optimum}    # -19/5
    group: partially observable
  uris_no_rates:
    env: URIS/TargetFollowing-v0
    env_kwargs: {observe_rates: false}   # the policy sees (d, e) only: the rates it needs for the controller are hidden
    n_timesteps: 200000
    threshold: -130
    random: {episodes: 100}
    reference: {controller: uris_auv.controllers.PursuitController, episodes: 100, env_kwargs: {observe_rates: true}}
    group: partially observable     # the reference: the controller with the rates it needs
  uris_noisy:
    env: URIS/TargetFollowing-v0
    env_kwargs: {distance_noise: 1.0, angle_noise: 0.2, dropout: 0.3}   # noisy distance and angle, 30% drop-outs
    n_timesteps: 200000
    threshold: -130
    random: {episodes: 100}
    reference: {controller: uris_auv.controllers.PursuitController, episodes: 100}
    group: partially observable     # the controller on the same degraded sensing
