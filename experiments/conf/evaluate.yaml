# python -m experiments.evaluate env=ring controller=follower_stopper seed=0 hydra.run.dir=DIR
defaults:
  - evaluate_schema
  - env: ring
  - controller: follower_stopper
  - _self_

seed: 0
protocol:
  override_s: 300.0
  control_s: 300.0
  window_s: 100.0

hydra:
  job:
    name: evaluate
  run:
    dir: outputs/evaluate/${env.name}-${controller.name}-seed${seed}-${now:%Y%m%d-%H%M%S}
  sweep:
    dir: multirun/evaluate/${now:%Y%m%d-%H%M%S}
    subdir: ${hydra.job.override_dirname}
