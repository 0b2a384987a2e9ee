# python -m experiments.bench env=ring: the env's steps/s next to a bare libsumo loop.
defaults:
  - bench_schema
  - env: ring
  - _self_

steps: 5000
warmup_steps: 500
repeats: 3     # alternating runs of each loop; the best of each is compared
vector_rings: 8   # env=ring: RingVectorEnv with this many rings in one simulation, beside RingEnv

hydra:
  job:
    name: bench
  run:
    dir: outputs/bench/${env.name}-${now:%Y%m%d-%H%M%S}
