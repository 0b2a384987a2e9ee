# python -m experiments.train env=ring algo=ppo seed=0 frames=N hydra.run.dir=DIR
# conf/tuned/<env>_<algo>.yaml, when it exists, holds that pair's tuned values; the command
# line overrides everything.
defaults:
  - train_schema
  - _self_
  - env: ring
  - algo: ppo
  - optional tuned: ${env}_${algo}

frames: 100000
seed: 0

hydra:
  job:
    name: train
  run:
    dir: outputs/train/${env.name}-${algo.name}-seed${seed}-${now:%Y%m%d-%H%M%S}
  sweep:
    dir: multirun/train/${now:%Y%m%d-%H%M%S}
    subdir: ${hydra.job.override_dirname}
