# RecurrentPPO (sb3-contrib, rl-zoo3's ppo_lstm) on the partially observable tasks, the reference with memory
# (rl-zoo3 format, one section per env id). URIS (with degraded sensing as env kwargs): PPO's hand-tuned URIS
# choices carried over (zoo_configs/ppo.yml), untuned for the LSTM policy. The aliased tasks: sb3-contrib's
# defaults, untuned. The study (issue 27) tunes every cell with optuna.
URIS/TargetFollowing-v0: &uris
  policy: MlpLstmPolicy
  n_timesteps: !!float 2.5e5
  n_envs: 8
  n_steps: 128
  batch_size: 256
  learning_rate: !!float 1e-3
  gamma: 0.98
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], ortho_init=False)"
URIS/TargetFollowingFixed-v0: *uris
URIS/TargetFollowingChase-v0: *uris
Aliased/ShortCorridor-v0: &aliased
  policy: MlpLstmPolicy
  n_timesteps: !!float 1e5
Aliased/Gridworld-v0: *aliased
