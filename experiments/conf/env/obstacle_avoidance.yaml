# Seed 003's obstacle-avoidance sub-task: one e-puck faces an obstacle (proximity over the
# threshold) and learns which of 6 turns clears it (+1) or not (-1). Train it with
# algo=q_table; evaluate env=consensus controller=consensus_protocol uses the table on every
# robot. Every key: robots/consensus/avoidance_env.py.
defaults:
  - obstacle_avoidance_schema
  - _self_

name: obstacle_avoidance
