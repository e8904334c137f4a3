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

# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 100000 env steps on task cartpole, sampler tpe, pruner median;
#   best: trial 7, last evaluation 24.2 (10 episodes, sampled actions); record: comparisons/results/suite/tuning/olpomdp_paper/CartPole-v1/
CartPole-v1:
  policy: MlpPolicy
  n_timesteps: 100000.0
  learning_rate: 1.5537958112065037e-06
  beta: 0.9949379885815028
  policy_kwargs: dict(net_arch=[16])
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 100000 env steps on task acrobot, sampler tpe, pruner median;
#   best: trial 7, last evaluation -455 (10 episodes, sampled actions); record: comparisons/results/suite/tuning/olpomdp_paper/Acrobot-v1/
Acrobot-v1:
  policy: MlpPolicy
  n_timesteps: 100000.0
  learning_rate: 1.5024531368947443e-05
  beta: 0.9924119830950668
  policy_kwargs: dict(net_arch=[3])
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 120000 env steps on task mountaincar, sampler tpe, pruner median;
#   best: trial 0, last evaluation -200 (10 episodes, sampled actions); record: comparisons/results/suite/tuning/olpomdp_paper/MountainCar-v0/
MountainCar-v0:
  policy: MlpPolicy
  n_timesteps: 100000.0
  learning_rate: 0.0005547119471592127
  beta: 0.9557957513022971
  policy_kwargs: dict(net_arch=[3])
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 102400 env steps on task pendulum, sampler tpe, pruner median;
#   best: trial 8, last evaluation -1182 (10 episodes, sampled actions); record: comparisons/results/suite/tuning/olpomdp_paper/Pendulum-v1/
Pendulum-v1:
  policy: MlpPolicy
  n_timesteps: 100000.0
  learning_rate: 7.863137905061008e-06
  beta: 0.9987211791878469
  policy_kwargs: dict(net_arch=[64, 64])
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 50000 env steps on task corridor, sampler tpe, pruner median;
#   best: trial 6, last evaluation -9.75 (20 episodes, sampled actions); record: comparisons/results/suite/tuning/olpomdp_paper/Aliased_ShortCorridor-v0/
Aliased/ShortCorridor-v0:
  policy: MlpPolicy
  n_timesteps: 100000.0
  learning_rate: 1.2061779723407113e-06
  beta: 0.5622682842909199
  policy_kwargs: dict(net_arch=[3])
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 50000 env steps on task gridworld, sampler tpe, pruner median;
#   best: trial 6, last evaluation -13.85 (20 episodes, sampled actions); record: comparisons/results/suite/tuning/olpomdp_paper/Aliased_Gridworld-v0/
Aliased/Gridworld-v0:
  policy: MlpPolicy
  n_timesteps: 100000.0
  learning_rate: 1.3132386271092402e-06
  beta: 0.5983872549157063
  policy_kwargs: dict(net_arch=[16])
