# The trivial baseline of env.action=speed: the same speed command at every step (the env tracks
# it within env.max_accel; its fail-safe still applies).
defaults:
  - constant_speed_schema
  - _self_

speed: 4.0   # m/s, within [0, env.max_speed_command]
