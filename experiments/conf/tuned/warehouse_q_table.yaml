# @package _global_
# Chosen: by a measured comparison (docs/results/warehouse.md): the seed's Q-learning (lr 0.9,
# gamma 0.9, greedy 90% of the time, episodes from random free cells) with one change, optimistic
# initial values: Q starts at the goal's reward, 100, so every untried move looks worth trying
# until it is tried. On maps with loops the seed's Q = 0 keeps the first route it finds; with
# Q = 100 every seed of every map tried reached 100% shortest paths in 1,200-2,500 episodes.
# Training stops at the first check (every 100 episodes) where every path is a shortest one, within
# a budget of 100,000 episodes. The seed's settings as they are: algo.init_q=0 algo.episodes=10000
# stop_when_solved=false.
algo:
  init_q: 100.0
  episodes: 100000
  log_every: 100
stop_when_solved: true
frames: 100000000
eval_every: 100000000
