# Seed 003: the consensus protocol with a transferred avoidance table against an end-to-end learner
# (experiments.table env=consensus).
module: experiments.studies.consensus
layouts: 50              # random arenas (seeds 0..layouts-1) every row is scored on
avoidance_episodes: 500  # episodes of tabular Q-learning for the protocol's avoidance table
learner: shared_ppo      # the end-to-end multi-agent learner
learner_frames: 200000
seed: 0
