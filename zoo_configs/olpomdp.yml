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

CartPole-v1:
  policy: MlpPolicy
  n_timesteps: !!float 2e5
  learning_rate: !!float 1e-3
  beta: 0.99
  policy_kwargs: "dict(net_arch=[16])"

Acrobot-v1:
  policy: MlpPolicy
  n_timesteps: !!float 2e5
  learning_rate: !!float 1e-3
  beta: 0.99
  policy_kwargs: "dict(net_arch=[16])"
