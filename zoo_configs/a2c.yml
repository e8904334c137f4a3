# A2C where rl-zoo3 publishes no section (rl-zoo3 format, one section per env id); rl-zoo3's own
# hyperparams/a2c.yml is used for the others (CartPole-v1, Acrobot-v1, MountainCar-v0, Pendulum-v1, ...).
# URIS: PPO's hand-tuned URIS choices carried over (zoo_configs/ppo.yml: PyTorch's default init so that the initial
# policy drives in persistent directions, no entropy bonus, 8 envs), untuned for A2C. The aliased tasks: SB3's
# defaults, untuned. The study (issue 27) tunes every cell with optuna.
URIS/TargetFollowing-v0: &uris
  policy: MlpPolicy
  n_timesteps: !!float 2.5e5
  n_envs: 8
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], ortho_init=False)"
URIS/TargetFollowingFixed-v0: *uris
URIS/TargetFollowingChase-v0: *uris
URIS/TargetFollowingContinuous-v0: *uris
Aliased/ShortCorridor-v0: &aliased
  policy: MlpPolicy
  n_timesteps: !!float 1e5
Aliased/Gridworld-v0: *aliased
