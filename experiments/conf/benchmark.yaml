# python -m experiments.benchmark [env=ring]: a task's benchmark (conf/benchmark/<env>.yaml), its
# parameters under study.*: every controller and learned policy across the task's range of worlds.
defaults:
  - table_schema
  - env: ring
  - _self_
  - optional benchmark@study: ${env}

hydra:
  job:
    name: benchmark
  run:
    dir: outputs/benchmark/${env.name}-${now:%Y%m%d-%H%M%S}
