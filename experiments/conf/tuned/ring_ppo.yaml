# @package _global_
# Chosen: by hand, trial runs described below (no search). A search: docs/sweeps.md.
# PPO for one AV on the ring, tuned here (README, "Training on the ring"). The seed's lr 1e-6 and
# (512, 512, 512) MLP learn nothing in budgets this machine allows. What mattered:
# - gae_lambda 1.0 with gamma 0.999: the AV's effect on the waves shows up tens of seconds
#   later, and a critic that sees only the AV's own three features cannot predict it; with
#   lambda 0.97 (a 3 s horizon) PPO learned to chase its leader and waves came back;
# - reward centering: with gamma 0.999 the value is otherwise an offset near 4000 m/s;
# - training episodes start after the same 300 s IDM warm-up the evaluation uses, so the
#   policy learns in the stop-and-go waves it is scored on.
env:
  warmup_s: 300.0
algo:
  num_cells: [64, 64]
  lr: 1.0e-4
  gamma: 0.999
  gae_lambda: 1.0
  frames_per_batch: 12000
  epochs: 10
  minibatch_size: 1000
  reward_scale: 0.1
  reward_center: true
  critic_loss: l2
  init_log_std: -1.0
collector:
  workers: 2
frames: 1200000
eval_every: 60000
eval_seeds: [1000, 1001]
checkpoint_every: 240000
