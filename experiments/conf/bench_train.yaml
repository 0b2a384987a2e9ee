# python -m experiments.bench_train: training frames/s on the ring, per algo and worker count.
defaults:
  - bench_train_schema
  - env: ring
  - _self_

algos: [dqn, ppo, shared_ppo, independent_ppo, vdn, qmix]
workers: [1, 2]
frames: 30000
seed: 0

hydra:
  job:
    name: bench_train
  run:
    dir: outputs/bench_train/${now:%Y%m%d-%H%M%S}
