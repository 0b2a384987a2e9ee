# The trivial baseline of env.action=speed_offset: the AV commands its own average speed plus the
# same offset at every step (the env tracks it within env.max_accel; its fail-safe still applies).
defaults:
  - constant_offset_schema
  - _self_

offset: 0.0   # m/s, within [env.min_speed_offset, env.max_speed_offset] (min: -max unless set)
