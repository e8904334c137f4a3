# A2C where rl-zoo3 publishes no section (rl-zoo3 format, one section per env id); rl-zoo3's own
# hyperparams/a2c.yml is used for the others (CartPole-v1, Acrobot-v1, MountainCar-v0, Pendulum-v1, ...).
# URIS: PPO's hand-tuned URIS choices carried over (zoo_configs/ppo.yml: PyTorch's default init so that the initial
# policy drives in persistent directions, no entropy bonus, 8 envs), untuned for A2C. The aliased tasks: SB3's
# defaults, untuned. The study (issue 27) tunes every cell with optuna.
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 200000 env steps on task uris (shared with uris_no_rates, uris_noisy), sampler tpe, pruner median;
#   best: trial 0, last evaluation -500 (10 episodes, sampled actions); record: comparisons/results/suite/tuning/a2c/URIS_TargetFollowing-v0/
URIS/TargetFollowing-v0:
  policy: MlpPolicy
  n_timesteps: 250000.0
  n_envs: 8
  policy_kwargs: dict(net_arch=dict(pi=[256, 256], vf=[256, 256]), activation_fn=nn.ReLU)
  n_steps: 64
  learning_rate: 7.626239435868428e-05
  max_grad_norm: 1.6459325647405298
  ent_coef: 5.0380727944402004e-05
  gamma: 0.9838180872716742
  gae_lambda: 0.9221984442309858
URIS/TargetFollowingFixed-v0:
  policy: MlpPolicy
  n_timesteps: !!float 2.5e5
  n_envs: 8
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], ortho_init=False)"
URIS/TargetFollowingChase-v0:
  policy: MlpPolicy
  n_timesteps: !!float 2.5e5
  n_envs: 8
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], ortho_init=False)"
URIS/TargetFollowingContinuous-v0:
  policy: MlpPolicy
  n_timesteps: !!float 2.5e5
  n_envs: 8
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], ortho_init=False)"
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 50000 env steps on task corridor, sampler tpe, pruner median;
#   best: trial 1, last evaluation -9.65 (20 episodes, sampled actions); record: comparisons/results/suite/tuning/a2c/Aliased_ShortCorridor-v0/
Aliased/ShortCorridor-v0:
  policy: MlpPolicy
  n_timesteps: 100000.0
  policy_kwargs: dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.ReLU)
  n_steps: 512
  learning_rate: 0.00029680927283562777
  max_grad_norm: 0.5437005885953788
  ent_coef: 0.040990424822804454
  gamma: 0.9914204321622865
  gae_lambda: 0.999773627703026
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 50000 env steps on task gridworld, sampler tpe, pruner median;
#   best: trial 4, last evaluation -5.1 (20 episodes, sampled actions); record: comparisons/results/suite/tuning/a2c/Aliased_Gridworld-v0/
Aliased/Gridworld-v0:
  policy: MlpPolicy
  n_timesteps: 100000.0
  policy_kwargs: dict(net_arch=dict(pi=[256, 256], vf=[256, 256]), activation_fn=nn.ReLU)
  n_steps: 64
  learning_rate: 0.00016991249648918815
  max_grad_norm: 1.54150100638904
  ent_coef: 0.0006324137519055397
  gamma: 0.9970982677179236
  gae_lambda: 0.9323805462244812
