# Seed 001 on maps with loops: tabular Q-learning's optimal-path fraction and wall time, the seed's
# settings beside the chosen ones, with value iteration as the floor (experiments.table env=warehouse).
module: experiments.studies.warehouse
seeds: [0, 1, 2, 3, 4]                 # training seeds per map and setting
loop_maps: [100, 101, 102, 103, 104]   # rng seeds of generated maps with loops (the tests use others)
tree_maps: [100, 101, 102]             # rng seeds of generated trees (loop_prob 0)
check_every: 100                       # episodes between checks of the optimal-path fraction (untimed)
timing_repeats: 20                     # value iteration is timed as the median of this many runs
exploration:                           # measured against the chosen setting (Q0 100, greedy 90%) on the maps with loops
  "Q0 0, greedy 90%": ["algo.init_q=0"]
  "Q0 0, greedy 70%": ["algo.init_q=0", "algo.epsilon=0.3"]
  "Q0 0, greedy 0% -> 90% over 20,000 episodes": ["algo.init_q=0", "algo.epsilon=1.0", "algo.epsilon_end=0.1", "algo.decay_episodes=20000"]
  "Q0 100, greedy 70%": ["algo.epsilon=0.3"]
