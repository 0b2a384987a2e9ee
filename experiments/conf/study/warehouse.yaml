# Seed 001: tabular Q-learning's optimal-path fraction and wall time (experiments.table env=warehouse).
module: experiments.studies.warehouse
seeds: [0, 1, 2, 3, 4]      # training seeds per layout
generated_layouts: [0, 1]   # rng seeds of extra generated layouts
check_every: 100            # episodes between checks of the optimal-path fraction (untimed)
