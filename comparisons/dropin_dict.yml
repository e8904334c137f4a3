# OLPOMDP as a drop-in on Dict observations: MultiInputPolicy (SB3's CombinedExtractor) on SB3's goal env
# BitFlippingEnv(n_bits=4) (sb3_olpomdp.harness.zoo.dropin_envs), against PPO's MultiInputPolicy with SB3's
# default hyperparameters.
#   sb3-olpomdp compare comparisons/dropin_dict.yml --out runs/dropin_dict --jobs 2
#   sb3-olpomdp report runs/dropin_dict
name: dropin_dict
env: DropIn/BitFlipping-v0
env_kwargs: {}
algos: [olpomdp, ppo]
seeds: 3
n_timesteps: 10240
eval: {freq: 1024, n_episodes: 20, deterministic: true}
threshold: -1.5                     # the best policy scores -1.125 per episode on average
