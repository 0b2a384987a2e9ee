# @package study
# The quick profile: every row end to end with tiny budgets, for smoke use (<= 10 minutes).
# Its numbers say the pipeline works, not how well anything learns.
profile: quick
train_overrides: [eval_every=1000000, checkpoint_every=1000000, collector.workers=2]
rows:
  ppo:
    frames: 4000
    overrides: [algo.frames_per_batch=2000, algo.minibatch_size=500, algo.epochs=2]
  shared_ppo:
    frames: 4000
    overrides: [algo.frames_per_batch=2000, algo.minibatch_size=500, algo.epochs=2]
  independent_ppo:
    frames: 4000
    overrides: [algo.frames_per_batch=2000, algo.minibatch_size=500, algo.epochs=2]
  vdn:
    frames: 3000
    overrides: [algo.frames_per_batch=1000, algo.init_random_frames=1000, algo.train_every=50]
  qmix:
    frames: 3000
    overrides: [algo.frames_per_batch=1000, algo.init_random_frames=1000, algo.train_every=50]
