# The trivial baseline: the same acceleration at every step (the env's fail-safe still applies).
defaults:
  - constant_accel_schema
  - _self_

accel: 0.0   # m/s^2, within [-env.max_accel, env.max_accel]
