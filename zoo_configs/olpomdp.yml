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
CartPole-v1:
  policy: MlpPolicy
  n_envs: 4
  n_timesteps: !!float 2e5
  learning_rate: !!float 1e-4
  beta: 0.99
  trace_reset: true
  step_rule: adam
  policy_kwargs: "dict(net_arch=[64])"

Acrobot-v1:
  policy: MlpPolicy
  n_envs: 4
  n_timesteps: !!float 2e5
  learning_rate: !!float 1e-4
  beta: 0.99
  trace_reset: true
  step_rule: adam
  policy_kwargs: "dict(net_arch=[64])"
