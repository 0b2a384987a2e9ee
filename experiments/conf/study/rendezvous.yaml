# Seed 000's Table 1: fuzzy Q-iteration against grid Q-learning (experiments.table env=rendezvous).
module: experiments.studies.rendezvous
random_starts: 20   # extra random start states the policies are also scored from
seed: 0
