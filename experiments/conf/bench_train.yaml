# python -m experiments.bench_train: training frames/s per algo and worker count, by default on the ring
# (env=ring for the one-agent algos, multi_agent_env=ring_multi with 3 AVs for the several-agent ones).
defaults:
  - bench_train_schema
  - env: ring
  - _self_

multi_agent_env: ring_multi   # where the several-agent algos train
algos: [dqn, ppo, shared_ppo, independent_ppo, vdn, qmix]
workers: [1, 2]
frames: 30000
seed: 0

hydra:
  job:
    name: bench_train
  run:
    dir: outputs/bench_train/${now:%Y%m%d-%H%M%S}
