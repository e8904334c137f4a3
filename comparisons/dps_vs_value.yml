# The paper's open question (Sec. 5): convergence time of direct policy search (OLPOMDP) against
# value-function methods, on the same task. 5 seeds each; evaluation every 10k env steps on a separate env.
#   sb3-olpomdp compare comparisons/dps_vs_value.yml --out runs/dps_vs_value --jobs 2
#   sb3-olpomdp report runs/dps_vs_value
# Results measured on 2 shared cores: comparisons/results/dps_vs_value/.
name: dps_vs_value
env: URIS/TargetFollowing-v0        # the paper's training protocol (random robot and target positions)
env_kwargs: {}
hyperparams: hyperparams_hand_tuned  # the hand-tuned sections these results were made with (zoo_configs/ now
                                    # holds the suite study's tuned ones)
algos:
  olpomdp: {}                       # the paper's settings: alpha 1e-5, beta 0.999, 4-3-4 tanh net
  dqn: {}                           # hyperparams_hand_tuned/dqn.yml
  ppo: {}                           # hyperparams_hand_tuned/ppo.yml
seeds: 5
n_timesteps: {olpomdp: 250000, dqn: 300000, ppo: 250880}   # ppo: a multiple of 8 envs x 128 steps
eval: {freq: 10000, n_episodes: 10, deterministic: false}   # each policy as it acts (OLPOMDP's is stochastic)
# Threshold from the reference pursuit controller (uris_auv.controllers.PursuitController): on this
# protocol it scores -84 per episode (sd 34 over 100 episodes, so a 10-episode mean has SE ~11; its
# 10-episode means ranged -93..-72). -130 = its mean minus ~4 SE: the controller itself clears it with
# overwhelming probability, and a policy at -130 reaches the target ~4.6 s (of a 50 s episode) later.
threshold: -130
