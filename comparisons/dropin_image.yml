# OLPOMDP as a drop-in on image observations: CnnPolicy (SB3's NatureCNN) on SB3's IdentityEnv(4) drawn as
# 36x36 images (sb3_olpomdp.harness.zoo.dropin_envs), against PPO's CnnPolicy with SB3's default hyperparameters.
#   sb3-olpomdp compare comparisons/dropin_image.yml --out runs/dropin_image --jobs 2
#   sb3-olpomdp report runs/dropin_image
name: dropin_image
env: DropIn/IdentityImage-v0
env_kwargs: {}
algos: [olpomdp, ppo]
seeds: 3
n_timesteps: 8192
eval: {freq: 1024, n_episodes: 5, deterministic: true}
threshold: 90                       # SB3's identity tests' threshold (of 100 per episode)
