# The paper's URIS section, the same as zoo_configs/olpomdp.yml's (the suite study's tuning leaves it as it is):
# here so that this folder holds every section comparisons/quick.yml and dps_vs_value.yml look up.
# OLPOMDP (Baxter & Bartlett) hyperparameters, rl-zoo3 format: one section per env id.
# URIS ids: the paper's settings (El-Fakdi et al., Sec. 3.3-4): 4-3-4 tanh net with softmax outputs,
# alpha = 1e-5, beta = 0.999, one env, trace never reset (continuing task).
# The paper trains for 100,000 episodes (5e7 steps); n_timesteps below is a practical default.
URIS/TargetFollowing-v0:
  policy: MlpPolicy
  n_timesteps: !!float 1e6
  learning_rate: !!float 1e-5
  beta: 0.999
  policy_kwargs: "dict(net_arch=[3])"
