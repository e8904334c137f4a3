# The paper's Sec. 4 experiment (El-Fakdi, Carreras & Ridao, Figs. 6-9) as one spec: OLPOMDP (Table 1) with
# the 4-3-4 softmax network of Sec. 3.3 on the fixed protocol, alpha x beta = 3 x 3 cells; every cell is R
# independent runs of 100,000 episodes (500 steps) in one fused engine, run r seeded by
# SeedSequence(0).spawn(R)[r]; curve points are the mean return of bins of 50 training episodes.
# The committed comparisons/results/paper/ used 100 runs for the paper's best setting and 20 for the others.
#
#   sb3-olpomdp reproduce --spec comparisons/paper.yml --out comparisons/results/paper   # reproduce's layout
#   sb3-olpomdp compare comparisons/paper.yml --out runs/paper --jobs 2 && sb3-olpomdp report runs/paper
name: paper
env: URIS/TargetFollowingFixed-v0
algos:
  olpomdp:
    policy_kwargs: {net_arch: [3]}     # Sec. 3.3: one hidden layer of 3 tanh units; SB3's orthogonal init
seeds: [0]
multirun:
  runs: 20
  episodes: 100000
  bin: 50
grid:
  learning_rate: [1.0e-4, 1.0e-5, 1.0e-6]   # alpha, Table 1 line 8
  beta: [0.999, 0.99, 0.97]                 # line 7
cells:
  a1e-05_b0.999: {runs: 100}                # the paper's best setting: its full protocol of 100 runs
