# The other trivial baseline: an acceleration uniform in [-env.max_accel, env.max_accel] at every step
# (the env's fail-safe still applies). With several AVs each draws the same sequence.
defaults:
  - random_accel_schema
  - _self_

seed: 0   # the draws restart from it every episode
