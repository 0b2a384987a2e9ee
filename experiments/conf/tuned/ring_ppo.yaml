# @package _global_
# PPO for one AV on the ring. The seed's lr 1e-6 and (512, 512, 512) MLP learn nothing in
# budgets this machine allows; these values were tuned here (see README, Results).
algo:
  num_cells: [64, 64]
  lr: 3.0e-4
  gamma: 0.99
  gae_lambda: 0.97
  frames_per_batch: 6000
  epochs: 10
  minibatch_size: 500
  reward_scale: 0.1
  init_log_std: -0.5
frames: 600000
eval_every: 60000
checkpoint_every: 120000
