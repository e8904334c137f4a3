# ppo's URIS section as it was before the suite study's tuning replaced it in zoo_configs/ppo.yml: what
# comparisons/quick.yml and dps_vs_value.yml ran with (and comparisons/results/dps_vs_value/ was made with).
# PPO on the URIS target-following task (rl-zoo3 format, one section per env id).
# Hand-tuned on URIS/TargetFollowing-v0 (see comparisons/results/dps_vs_value/README.md). A uniform-random
# policy never reaches the target in 500 steps, so PPO's near-uniform initial policy (orthogonal init,
# action-net gain 0.01) sees no reward. Tried: n_steps 1024/batch 64; 8 envs x 256, ent_coef 0.01;
# 8 envs x 512, gamma 0.995, lr 1e-3 -- all -500 after 100k steps. Kept: PyTorch's default init
# (ortho_init=False, so the initial policy is state-dependent and drives in persistent directions),
# no entropy bonus, lr 1e-3, 10 epochs over short rollouts.
URIS/TargetFollowing-v0:
  policy: MlpPolicy
  n_timesteps: !!float 2.5e5
  n_envs: 8
  n_steps: 128
  batch_size: 256
  n_epochs: 10
  learning_rate: !!float 1e-3
  gamma: 0.98
  gae_lambda: 0.95
  clip_range: 0.3
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], ortho_init=False)"
