# The OLPOMDP convergence variant (docs/olpomdp.md): the paper's eligibility trace with an average-reward baseline,
# Adam as the step rule and the trace reset at episode ends. rl-zoo3 format, one section per env id. The suite study
# (comparisons/results/suite/) runs these cells as `olpomdp_variant` (algo olpomdp; this file is found by the label).
#
# What the variant is (baseline, baseline_rate, step_rule, trace_reset) and how the env is batched (n_envs,
# normalize) are fixed here; alpha, beta and the hidden width are tuned with rl-zoo3's optuna path, the same budget
# as every other tuned cell (comparisons/suite_tuning.yml). Until a section says "tuned", its values are the
# hand-found starting points: URIS from comparisons/quick.yml (its obs_scale left out: the degraded-sensing tasks have
# other inputs); CartPole, Acrobot, MountainCar and the aliased tasks from zoo_configs/olpomdp.yml's episodic
# setting (4 envs); Pendulum from zoo_configs/olpomdp.yml (256 envs, VecNormalize, baseline_rate 1.0).
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 200000 env steps on task uris (shared with uris_no_rates, uris_noisy), sampler tpe, pruner median;
#   best: trial 0, last evaluation -500 (10 episodes, sampled actions); record: comparisons/results/suite/tuning/olpomdp_variant/URIS_TargetFollowing-v0/
URIS/TargetFollowing-v0:
  policy: MlpPolicy
  n_timesteps: 5000000.0
  baseline: average
  baseline_rate: 0.001
  trace_reset: true
  step_rule: adam
  learning_rate: 0.0005547119471592127
  beta: 0.9557957513022971
  policy_kwargs: dict(net_arch=[3])

# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 100000 env steps on task cartpole, sampler tpe, pruner median;
#   best: trial 1, last evaluation 191.3 (10 episodes, sampled actions); record: comparisons/results/suite/tuning/olpomdp_variant/CartPole-v1/
CartPole-v1:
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
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 100000 env steps on task acrobot, sampler tpe, pruner median;
#   best: trial 0, last evaluation -126.6 (10 episodes, sampled actions); record: comparisons/results/suite/tuning/olpomdp_variant/Acrobot-v1/
Acrobot-v1:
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
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 120000 env steps on task mountaincar, sampler tpe, pruner median;
#   best: trial 0, last evaluation -200 (10 episodes, sampled actions); record: comparisons/results/suite/tuning/olpomdp_variant/MountainCar-v0/
MountainCar-v0:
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
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 50000 env steps on task corridor, sampler tpe, pruner median;
#   best: trial 0, last evaluation -11.1 (20 episodes, sampled actions); record: comparisons/results/suite/tuning/olpomdp_variant/Aliased_ShortCorridor-v0/
Aliased/ShortCorridor-v0:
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
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 50000 env steps on task gridworld, sampler tpe, pruner median;
#   best: trial 4, last evaluation -18.8 (20 episodes, sampled actions); record: comparisons/results/suite/tuning/olpomdp_variant/Aliased_Gridworld-v0/
Aliased/Gridworld-v0:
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

# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 102400 env steps on task pendulum, sampler tpe, pruner median;
#   best: trial 1, last evaluation -1033 (10 episodes, sampled actions); record: comparisons/results/suite/tuning/olpomdp_variant/Pendulum-v1/
Pendulum-v1:
  policy: MlpPolicy
  n_envs: 256
  n_timesteps: 102400.0
  normalize: dict(norm_obs=True, norm_reward=True)
  baseline: average
  baseline_rate: 1.0
  trace_reset: true
  step_rule: adam
  learning_rate: 0.0016961746387291002
  beta: 0.9958445126102095
  policy_kwargs: dict(net_arch=[16])
