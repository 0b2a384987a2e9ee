# Seed 003's consensus protocol for env=consensus: meet within meet_distance, then drive together
# to the destination; the avoidance Q-table (an algo=q_table checkpoint of env=obstacle_avoidance,
# transferred to every robot) turns a robot whenever proximity crosses the threshold.
defaults:
  - consensus_protocol_schema
  - _self_

q_table: null        # RUN/checkpoints/last.pt of experiments.train env=obstacle_avoidance algo=q_table
# The additions to the seed's protocol (robots/consensus/protocol.py); set all four false for the
# seed's protocol alone.
commit_side: true       # a detour keeps the side of its first turn
formation_slots: true   # after consensus each robot heads for its own slot beside the destination
leader_slowdown: true   # a robot ahead of the others slows down until they catch up
regroup: true           # consensus latches until the team spreads beyond 0.5 m (false: the seed's re-meet rule)
fallback_turn: true     # an unlearnt table row turns away from the nearest reading (false: its first turn)
