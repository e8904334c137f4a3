# The tuning of the study's cells that rl-zoo3 has no published hyperparameters for (issue 27): every such cell
# gets the same budget, rl-zoo3's optuna path (its sampler for the algorithm, TPE, the median pruner), trials as
# long as the study's runs of the task, evaluated as the study evaluates (greedy for DQN/QR-DQN, else sampled).
#   sb3-olpomdp tune comparisons/results/suite/tuning.yml --list            # which cells, and which not and why
#   sb3-olpomdp tune comparisons/results/suite/tuning.yml --jobs 2          # resumable: run it again after a stop
# Sized so that all of it takes about 4 hours on 2 cores (RecurrentPPO's ~100 env steps/s on URIS decides it).
name: suite_tuning
suite: spec.yml
trials: 8                           # completed or pruned, per tuned (algo entry, env id)
n_startup_trials: 4                 # random trials before TPE; the median pruner prunes none of them
n_evaluations: 4
sampler: tpe
pruner: median
seed: 0
fixed:
  olpomdp_paper:
    URIS/TargetFollowing-v0: "the paper's alpha 1e-5, beta 0.999 and 4-3-4 network (Sec. 3.3): never tuned"
