# The thesis behind seed 004, Table 4.10 on the ring protocol: experiments.table (env=ring).
# The rows and the full profile's training budgets are here; table=quick (conf/table/quick.yaml)
# cuts them for a smoke run.
module: experiments.studies.ring_table
profile: full
train_seeds: [0, 1, 2]
eval_seeds: [100, 101, 102, 103, 104]  # disjoint from training (train_seeds) and checkpoint selection (1000, 1001)
checkpoint: last     # last: the policy training ends with (best.pt beside it); best: best return on the selection seeds (1000, 1001)
train_overrides: []  # applied to every training run
env_overrides: ["env.failsafe=seed"]  # every row's env: the seed's fail-safe, for a table beside the seed's
parallel: 1          # training runs at once (Hydra's joblib launcher); each uses 2 collector workers
protocol:
  override_s: 300.0
  control_s: 300.0
  window_s: 100.0
rows:
  equilibrium:
    label: uniform-flow equilibrium (analytic)
    kind: equilibrium
    name: idm
  idm:
    label: IDM only
    kind: controller
    name: idm
  follower_stopper:
    label: FollowerStopper
    kind: controller
    name: follower_stopper
    seed_value: 4.15
  pi_saturation:
    label: PI with saturation, safe_gap_min 1 m (literature 4 m)
    kind: controller
    name: pi_saturation
    overrides: [controller.safe_gap_min=1.0]
    seed_value: 4.85
  # the trivial rows: a constant acceleration, an untrained network (3 initialisations)
  constant_creep:
    label: constant +0.05 m/s^2
    kind: controller
    name: constant_accel
    overrides: [controller.accel=0.05]
  constant_full:
    label: constant +1 m/s^2
    kind: controller
    name: constant_accel
    overrides: [controller.accel=1.0]
  random:
    label: random acceleration, uniform in [-1, 1] m/s^2
    kind: controller
    name: random_accel
  untrained_ppo_0:
    label: PPO, untrained (init 0)
    kind: controller
    name: untrained
    overrides: [controller.algo=ppo, controller.init_seed=0]
  untrained_ppo_1:
    label: PPO, untrained (init 1)
    kind: controller
    name: untrained
    overrides: [controller.algo=ppo, controller.init_seed=1]
  untrained_ppo_2:
    label: PPO, untrained (init 2)
    kind: controller
    name: untrained
    overrides: [controller.algo=ppo, controller.init_seed=2]
  constant_creep_3:
    label: 3 AVs, constant +0.05 m/s^2
    kind: controller
    name: constant_accel
    env: ring_multi
    overrides: [controller.accel=0.05]
  constant_full_3:
    label: 3 AVs, constant +1 m/s^2
    kind: controller
    name: constant_accel
    env: ring_multi
    overrides: [controller.accel=1.0]
  random_3:
    label: 3 AVs, random acceleration, uniform in [-1, 1] m/s^2
    kind: controller
    name: random_accel
    env: ring_multi
  untrained_shared_ppo_3:
    label: 3 AVs, shared PPO, untrained (init 0)
    kind: controller
    name: untrained
    env: ring_multi
    overrides: [controller.algo=shared_ppo, controller.init_seed=0]
  ppo:
    label: PPO, single agent
    name: ppo
    env: ring
    frames: 360000
    overrides: []
    seed_value: 5.2
    note: "seed: 1M frames; MLP (64, 64), lr 1e-4 (seed: (512, 512, 512), 1e-6)"
  shared_ppo:
    label: PPO, distributed (shared policy)
    name: shared_ppo
    env: ring_multi
    frames: 180000
    overrides: []
    note: "seed: 1M frames; MLP (64, 64), lr 1e-4 (seed: (512, 512, 512), 1e-6)"
    seed_value: 5.1
  independent_ppo:
    label: PPO, fully independent
    name: independent_ppo
    env: ring_multi
    frames: 180000
    overrides: []
    note: "seed: 1M frames; MLP (64, 64), lr 1e-4 (seed: (512, 512, 512), 1e-6)"
    seed_value: 2.4
  vdn:
    label: VDN
    name: vdn
    env: ring_multi
    frames: 120000
    overrides: []
    note: "seed: 1M frames, 2 accelerations; GRU 64, lr 5e-4 (seed: LSTM 32, 1e-6)"
    seed_value: 5.8
  qmix:
    label: QMIX
    name: qmix
    env: ring_multi
    frames: 120000
    overrides: []
    note: "seed: 1M frames, 2 accelerations; GRU 64, lr 5e-4 (seed: LSTM 32, 1e-6)"
