# @package _global_
# The seed's DQN acts in {-1, +1} m/s^2. One gradient step per 4 frames (as the seed's highway DQN,
# table 3.4): per-frame updates make training update-bound, so extra workers barely help.
env:
  action: discrete
algo:
  train_every: 4
