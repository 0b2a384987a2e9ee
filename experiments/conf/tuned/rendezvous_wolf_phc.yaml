# @package _global_
# Chosen: the budget set by hand (no search). A search: docs/sweeps.md.
# A frame is one backed-up (core, action) pair: 2025 cores x 25 forces = 50625 per sweep. The
# budget lets the solver run to convergence; an evaluation every ~100 sweeps.
frames: 1000000000
eval_every: 5000000
checkpoint_every: 5000000
