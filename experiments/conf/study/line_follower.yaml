# Seed 002's tables 1 (Q-table sizes), 2 (tracks) and 3 (baselines) (experiments.table env=line_follower).
module: experiments.studies.line_follower
train_episodes: 150   # training episodes per Q-table
eval_episodes: 20     # greedy episodes from perturbed start poses, per row
seeds: [0, 1, 2]      # training seeds per row
converge_run: 5       # episodes to converge: the first of this many laps in a row
