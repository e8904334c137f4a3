# RecurrentPPO (sb3-contrib, rl-zoo3's ppo_lstm) on the partially observable tasks: the reference with memory
# (rl-zoo3 format, one section per env id). Not tuned, and the same settings on every task, fixed before the study
# (comparisons/results/suite/) had any result: rl-zoo3's ppo_lstm sampler reaches batch sizes of 8-32 and 20 epochs,
# where an LSTM update costs 15-50 minutes per trial of the study's length here (its first trials ran at 30-65 env
# steps/s on URIS), so the study's tuning budget (8 trials per cell, comparisons/suite_tuning.yml) would have
# taken more than the whole 4-hour tuning on this one algorithm. The settings are chosen for cost: one minibatch per
# rollout (the LSTM's time loop runs once per minibatch, whatever its size), 4 epochs and a 64-unit LSTM:
# 2,789 env steps/s on URIS with rates hidden against 156 for sb3-contrib-like defaults (n_steps 128, batch 256,
# 10 epochs, 256 units), 8,192 steps each, one process, Intel Xeon (AVX-512), 2026-12-18 (benchmarks/lstm_settings.py). The learning rate,
# gamma and network are PPO's hand-tuned URIS choices (zoo_configs/ppo.yml).
URIS/TargetFollowing-v0: &fixed
  policy: MlpLstmPolicy
  n_timesteps: !!float 2e5
  n_envs: 8
  n_steps: 128
  batch_size: 1024
  n_epochs: 4
  learning_rate: !!float 1e-3
  gamma: 0.98
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], ortho_init=False, lstm_hidden_size=64)"
URIS/TargetFollowingFixed-v0: *fixed
URIS/TargetFollowingChase-v0: *fixed
Aliased/ShortCorridor-v0: *fixed
Aliased/Gridworld-v0: *fixed
