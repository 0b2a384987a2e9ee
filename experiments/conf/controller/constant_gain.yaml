# The trivial baseline of env.action=catch_up_gain: the AV commands its own average speed plus the
# same gain times its catch-up share (PI's clip((gap - 7 m) / 23 m, 0, 1)) at every step.
defaults:
  - constant_gain_schema
  - _self_

gain: 0.75   # m/s, within [0, env.max_catch_up_gain]
