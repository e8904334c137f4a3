# OLPOMDP (Baxter & Bartlett) hyperparameters, rl-zoo3 format: one section per env id.
# URIS ids: the paper's settings (El-Fakdi et al., Sec. 3.3-4): 4-3-4 tanh net with softmax outputs,
# alpha = 1e-5, beta = 0.999, one env, trace never reset (continuing task).
# The paper trains for 100,000 episodes (5e7 steps); n_timesteps below is a practical default.
URIS/TargetFollowing-v0: &uris
  policy: MlpPolicy
  n_timesteps: !!float 1e6
  learning_rate: !!float 1e-5
  beta: 0.999
  policy_kwargs: "dict(net_arch=[3])"
URIS/TargetFollowingFixed-v0: *uris
URIS/TargetFollowingChase-v0: *uris
URIS/TargetFollowingContinuous-v0: *uris

# Beyond URIS: episodic tasks whose reward is +1 (CartPole) or -1 (Acrobot) every step. OLPOMDP's
# objective is the average reward, which termination alone does not change, so the trace is reset at
# episode ends (the update then sums discounted returns-to-go, as REINFORCE does) and Adam scales the
# step per parameter. Tuned by hand, seed 0, 4 envs (mean return of the last 20 episodes):
# CartPole: lr 1e-3 sgd -> 50-100 (collapses), lr 1e-4 sgd -> 120-310, lr 1e-4 adam -> 407-500 after 40k steps;
# Acrobot: lr 1e-4 adam -> -91 after 200k steps (lr 3e-4 reached -87 at 80k, then collapsed to -500).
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

# Pendulum-v1 (Box actions, Gaussian policy): NOT SOLVED. Random policy ~ -1200, good ~ -200; nothing tried
# held better than -860. OLPOMDP's only baseline is a scalar, and Pendulum's reward-to-go depends far more on
# the (random) start state than on the action noise, so the gradient estimate is mostly noise. The one setting
# with a visible upward trend: many envs (they truncate in lock-step at 200 steps, so with baseline_rate 1.0
# the OLGARB baseline is the previous step's reward averaged over the 256 envs, i.e. roughly a baseline per
# episode time step), VecNormalize, trace reset, beta 0.98, Adam lr 3e-4, 5.12M steps (~2.5 min on one core).
# Measured (mean return of the last 20 training episodes; seed 0 unless noted; all Adam + OLGARB + trace reset,
# [64], VecNormalize obs+reward unless noted; "br" = baseline_rate):
#   this setting: seed 0 5.12M -> -913, seed 1 5.12M -> -868 (seed 0 curve: -1114 at 0.5M, -1036 at 3M, -913)
#   same, beta 0.95 lr 1e-3 5.12M -> -1062; n_envs 64 lr 3e-4 beta 0.95 br 0.01 2M -> -1061 (seed 1: -1062)
#   n_envs 1, 300k, br 0.01: no VecNormalize lr 1e-3 beta 0.95 -> -1514; obs+reward -> -1164; obs only -> -1243;
#     beta 0.9 -> -1563; beta 0.99 -> -1108; log_std_init -0.5 -> -1328; lr 3e-4 -> -1201;
#     lr 1e-4 Adam beta1 0.99 -> -1073
#   300k, br 0.01, beta 0.95 lr 1e-3: n_envs 8 -> -1366; n_envs 16 -> -1261 (beta 0.99: -1240; lr 3e-3: -1429)
#   1M, beta 0.98: n_envs 16 lr 3e-4 -> -1150 (br running mean: -1139), lr 1e-4 -> -1110, sgd lr 1e-4 -> -1227;
#     n_envs 64 lr 1e-3 -> -1177; n_envs 64 lr 1e-3 beta 0.9 -> -1191; n_envs 256 br 0.01: beta 0.95 -> -1208,
#     lr 3e-3 -> -1249
#   1M, n_envs 256, br 1.0, lr 1e-3: beta 0.95 -> -1116 (log_std_init 0.5: -1217; [32]: -1113; obs-only
#     VecNormalize: -1222), beta 0.98 -> -1158; n_envs 64 beta 0.95 -> -1193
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

# Drop-in checks on image and Dict observations (comparisons/dropin_image_dict.yml; the envs are SB3's own test
# envs, registered by sb3_olpomdp.harness.zoo.dropin_envs). Both are short-horizon tasks, so beta is small.
# DropIn/IdentityImage-v0 (SB3's IdentityEnv(4) drawn as 36x36 images, NatureCNN): beta 0.4 as SB3's identity
# tests' gamma, OLGARB, Adam; seed 0 scored 100 of 100 (stochastic) after 2,000 steps.
DropIn/IdentityImage-v0:
  policy: CnnPolicy
  n_timesteps: !!float 8192
  learning_rate: !!float 1e-3
  beta: 0.4
  baseline: average
  step_rule: adam

# DropIn/BitFlipping-v0 (SB3's BitFlippingEnv(n_bits=4) goal env: a Dict of MultiBinary, CombinedExtractor):
# episodic, so the trace is reset at episode ends; seed 0 was at -1.2 (optimum -1.125) after 2,000 steps.
DropIn/BitFlipping-v0:
  policy: MultiInputPolicy
  n_timesteps: !!float 10240
  learning_rate: !!float 1e-3
  beta: 0.9
  trace_reset: true
  baseline: average
  step_rule: adam

# Suite tasks without a tuned section yet (comparisons/suite_quick.yml): the CartPole/Acrobot setting (episodic
# tasks: trace reset at episode ends, Adam), untuned here; the study (issue 27) tunes every cell with optuna.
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
