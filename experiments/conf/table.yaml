# python -m experiments.table [env=NAME]: the study of a task (conf/study/<env>.yaml), its
# parameters under study.*; env=ring (the default) regenerates Table 4.10, table=quick with tiny budgets.
defaults:
  - table_schema
  - env: ring
  - _self_
  - optional study: ${env}
  - optional table: none

hydra:
  job:
    name: table
  run:
    dir: outputs/table/${env.name}-${now:%Y%m%d-%H%M%S}
