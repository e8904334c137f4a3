# OLPOMDP with the paper's update (El-Fakdi et al., Table 1; Baxter & Bartlett's OLPOMDP): one env, online plain
# gradient steps, no reward baseline, the trace never reset. rl-zoo3 format, one section per env id. The suite study
# (comparisons/results/suite/) runs these cells as `olpomdp_paper` (algo olpomdp; this file is found by the label).
#
# URIS: the paper's settings, never tuned (Sec. 3.3-4): 4-3-4 tanh net with softmax outputs, alpha 1e-5,
# beta 0.999. Every other env: alpha, beta and the hidden width are tuned with rl-zoo3's optuna path, the same budget
# as every other tuned cell (comparisons/suite_tuning.yml); until a section says "tuned", its values are the
# starting point only.
URIS/TargetFollowing-v0:
  policy: MlpPolicy
  n_timesteps: !!float 1e6
  learning_rate: !!float 1e-5
  beta: 0.999
  policy_kwargs: "dict(net_arch=[3])"

CartPole-v1: &untuned
  policy: MlpPolicy
  n_timesteps: !!float 1e5
  learning_rate: !!float 1e-4
  beta: 0.99
  policy_kwargs: "dict(net_arch=[16])"
Acrobot-v1: *untuned
MountainCar-v0: *untuned
Pendulum-v1: *untuned
Aliased/ShortCorridor-v0: *untuned
Aliased/Gridworld-v0: *untuned
