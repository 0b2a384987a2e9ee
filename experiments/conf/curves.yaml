# python -m experiments.curves: seed 004's Figs 3.3 and 3.4, DQN variants on medium highway
# traffic. Each run is `experiments.train env=... algo=... seed=...` with conf/tuned/<env>_<algo>.yaml
# (for the highway: the seed's table 3.4).
defaults:
  - curves_schema
  - env: highway   # each run gets env=<this option's name>; pass env.* keys through overrides
  - _self_

algos: [dqn, double_dqn, dueling_dqn]
seeds: [0, 1, 2]
frames: 100000
parallel: 2
overrides: [collector.workers=1]
smooth_episodes: 10
expected_order: [dueling_dqn, double_dqn, dqn]   # the thesis' result on medium traffic
expected_order_source: The thesis'
eval_seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]

hydra:
  job:
    name: curves
  run:
    dir: outputs/curves/${env.name}-${now:%Y%m%d-%H%M%S}
