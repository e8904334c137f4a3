# PPO on the URIS target-following task (rl-zoo3 format, one section per env id).
# Hand-tuned on URIS/TargetFollowing-v0 (see comparisons/results/dps_vs_value/README.md). A uniform-random
# policy never reaches the target in 500 steps, so PPO's near-uniform initial policy (orthogonal init,
# action-net gain 0.01) sees no reward. Tried: n_steps 1024/batch 64; 8 envs x 256, ent_coef 0.01;
# 8 envs x 512, gamma 0.995, lr 1e-3 -- all -500 after 100k steps. Kept: PyTorch's default init
# (ortho_init=False, so the initial policy is state-dependent and drives in persistent directions),
# no entropy bonus, lr 1e-3, 10 epochs over short rollouts.
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 200000 env steps on task uris (shared with uris_no_rates, uris_noisy), sampler tpe, pruner median;
#   best: trial 0, last evaluation -100.6 (10 episodes, sampled actions); record: comparisons/results/suite/tuning/ppo/URIS_TargetFollowing-v0/
URIS/TargetFollowing-v0:
  policy: MlpPolicy
  n_timesteps: 250000.0
  n_envs: 8
  policy_kwargs: dict(net_arch=dict(pi=[256, 256], vf=[256, 256]), activation_fn=nn.ReLU)
  learning_rate: 9.437183529913972e-05
  ent_coef: 0.0003320922888698158
  clip_range: 0.3
  n_epochs: 20
  max_grad_norm: 0.4207612989364078
  gamma: 0.9968874382909099
  gae_lambda: 0.9956882899413145
  batch_size: 64
  n_steps: 1024
URIS/TargetFollowingFixed-v0:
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
URIS/TargetFollowingChase-v0:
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
URIS/TargetFollowingContinuous-v0:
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

# Drop-in checks on image and Dict observations (comparisons/dropin_image_dict.yml): SB3's default PPO
# hyperparameters (n_steps 2048, batch 64, 10 epochs, lr 3e-4, gamma 0.99), untuned.
DropIn/IdentityImage-v0:
  policy: CnnPolicy
  n_timesteps: !!float 8192
DropIn/BitFlipping-v0:
  policy: MultiInputPolicy
  n_timesteps: !!float 10240

# The aliased tasks (envs/aliased_tasks): SB3's defaults, untuned (a smaller replay buffer for DQN); the study
# (issue 27) tunes every cell with optuna.
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 50000 env steps on task corridor, sampler tpe, pruner median;
#   best: trial 2, last evaluation -10.05 (20 episodes, sampled actions); record: comparisons/results/suite/tuning/ppo/Aliased_ShortCorridor-v0/
Aliased/ShortCorridor-v0:
  policy: MlpPolicy
  n_timesteps: 100000.0
  policy_kwargs: dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh)
  learning_rate: 0.00034217652568599953
  ent_coef: 0.0004948403294040553
  clip_range: 0.4
  n_epochs: 10
  max_grad_norm: 0.6550904853612189
  gamma: 0.994652915302086
  gae_lambda: 0.9998484079538862
  batch_size: 32
  n_steps: 256
# Tuned with sb3-olpomdp tune (suite_tuning): 8 trials of 50000 env steps on task gridworld, sampler tpe, pruner median;
#   best: trial 2, last evaluation -3.25 (20 episodes, sampled actions); record: comparisons/results/suite/tuning/ppo/Aliased_Gridworld-v0/
Aliased/Gridworld-v0:
  policy: MlpPolicy
  n_timesteps: 100000.0
  policy_kwargs: dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh)
  learning_rate: 0.00034217652568599953
  ent_coef: 0.0004948403294040553
  clip_range: 0.4
  n_epochs: 10
  max_grad_norm: 0.6550904853612189
  gamma: 0.994652915302086
  gae_lambda: 0.9998484079538862
  batch_size: 32
  n_steps: 256
