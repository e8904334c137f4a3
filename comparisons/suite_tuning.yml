# The tuning of the study's cells that rl-zoo3 has no published hyperparameters for (issue 27): every such cell
# gets the same budget, rl-zoo3's optuna path (its sampler for the algorithm, TPE, the median pruner), trials as
# long as the study's runs of the task, evaluated as the study evaluates (greedy for DQN/QR-DQN, else sampled).
#   sb3-olpomdp tune comparisons/suite_tuning.yml --list                    # which cells, and which not and why
#   sb3-olpomdp tune comparisons/suite_tuning.yml --out comparisons/results/suite/tuning --jobs 2   # resumable
#   sb3-olpomdp tune comparisons/suite_tuning.yml --out comparisons/results/suite/tuning --export   # when done
# Sized so that all of it takes about 4 hours on 2 cores. RecurrentPPO, the reference with memory, is not tuned (see
# zoo_configs/ppo_lstm.yml: under rl-zoo3's sampler its trials alone would take more than the whole budget).
name: suite_tuning
suite: suite.yml
trials: 8                           # completed or pruned, per tuned (algo entry, env id)
n_startup_trials: 4                 # random trials before TPE; the median pruner prunes none of them
n_evaluations: 4
sampler: tpe
pruner: median
seed: 0
# The same cap on every trial of every cell: a trial still learning after 10 CPU minutes is pruned. rl-zoo3's DQN and
# QR-DQN samplers reach settings (e.g. 512-sample batches of 108 quantiles) that learn 200k URIS steps in over an
# hour, where 8 trials would take most of the budget; a setting that slow could not run the study's 15 URIS runs in
# its 8 hours either.
trial_cpu_seconds: 600
fixed:
  olpomdp_paper:
    URIS/TargetFollowing-v0: "the paper's alpha 1e-5, beta 0.999 and 4-3-4 network (Sec. 3.3): never tuned"
  ppo_lstm:                         # the reference with memory: fixed settings chosen for cost (zoo_configs/ppo_lstm.yml)
    URIS/TargetFollowing-v0: &lstm "the memory reference, fixed for cost: rl-zoo3's sampler's trials would exceed the budget"
    Aliased/ShortCorridor-v0: *lstm
    Aliased/Gridworld-v0: *lstm
export_also:                        # what `sb3-olpomdp train --algo olpomdp --env E` uses off URIS: the tuned variant
  olpomdp_variant:
    file: olpomdp.yml
    envs: [CartPole-v1, Acrobot-v1, MountainCar-v0, Pendulum-v1, Aliased/ShortCorridor-v0, Aliased/Gridworld-v0]
