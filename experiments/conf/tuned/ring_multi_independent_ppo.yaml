# @package _global_
# Chosen: by hand, from ring_ppo (no search). A search: docs/sweeps.md.
# PPO for the 3 AVs of env=ring_multi, with the single-agent ring PPO's tuning (tuned/ring_ppo.yaml:
# gamma 0.999 and gae_lambda 1.0 for the slow waves, reward centering, training after the 300 s
# IDM warm-up the evaluation uses). A batch of 12000 frames holds 36000 agent steps.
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
  # Without it, 2 of 3 seeds started from a braking policy: the ring came to a standstill
  # (saturated velocity 0.002 m/s) and PPO never found its way out in 180k frames.
  init_policy_scale: 0.01
collector:
  workers: 2
frames: 480000
eval_every: 60000
eval_seeds: [1000, 1001]
checkpoint_every: 120000
