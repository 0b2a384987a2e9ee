# Seed 003's consensus protocol for env=consensus: meet within meet_distance, then drive together
# to the destination; the avoidance Q-table (an algo=q_table checkpoint of env=obstacle_avoidance,
# transferred to every robot) turns a robot whenever proximity crosses the threshold.
defaults:
  - consensus_protocol_schema
  - _self_

q_table: null        # RUN/checkpoints/last.pt of experiments.train env=obstacle_avoidance algo=q_table
commit_side: true
