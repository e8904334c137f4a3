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
URIS/TargetFollowing-v0:
  policy: MlpPolicy
  n_timesteps: !!float 5e6
  learning_rate: !!float 5e-5
  beta: 0.998
  baseline: average
  baseline_rate: !!float 1e-3
  trace_reset: true
  step_rule: adam
  policy_kwargs: "dict(net_arch=[3])"

CartPole-v1: &episodic
  policy: MlpPolicy
  n_envs: 4
  n_timesteps: !!float 1e5
  learning_rate: !!float 1e-4
  beta: 0.99
  baseline: average
  baseline_rate: !!float 1e-3
  trace_reset: true
  step_rule: adam
  policy_kwargs: "dict(net_arch=[64])"
Acrobot-v1: *episodic
MountainCar-v0: *episodic
Aliased/ShortCorridor-v0: *episodic
Aliased/Gridworld-v0: *episodic

Pendulum-v1:
  policy: MlpPolicy
  n_envs: 256
  n_timesteps: !!float 1.024e5
  normalize: "dict(norm_obs=True, norm_reward=True)"
  learning_rate: !!float 3e-4
  beta: 0.98
  baseline: average
  baseline_rate: 1.0
  trace_reset: true
  step_rule: adam
  policy_kwargs: "dict(net_arch=[64])"
