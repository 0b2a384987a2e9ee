# @package _global_
# Chosen: the thesis' table 3.4, plus a reward scale set by hand (no search). A search: docs/sweeps.md.
# Seed 004, table 3.4: MLP (256, 256, 256), replay 100k, gamma 0.99, batch 128, lr 1e-4, a
# gradient step every 4 frames, the target network copied every 1000 frames (= 250 gradient
# steps). Exploration as Stable Baselines 2's DQN defaults, which the seed used: epsilon 1 ->
# 0.02 over the first 10% of the 100k frames, learning after 1000 random frames. Not the
# seed's: rewards scaled by 0.01 before they are stored. Unscaled (0.2 v per step, -400 per
# collision) the Huber loss caps every gradient and Q grows too slowly at lr 1e-4: in 40k frames
# the greedy policy crashed on every evaluation; scaled, it drove collision-free by 10k (README).
algo:
  num_cells: [256, 256, 256]
  buffer_size: 100000
  gamma: 0.99
  batch_size: 128
  lr: 1.0e-4
  train_every: 4
  target_update: 250
  eps_end: 0.02
  eps_frames: 10000
  init_random_frames: 1000
  loss: smooth_l1  # Stable Baselines 2 uses the Huber loss
  reward_scale: 0.01
frames: 100000
eval_every: 10000
eval_seeds: [1000, 1001, 1002]
