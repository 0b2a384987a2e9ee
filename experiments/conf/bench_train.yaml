# python -m experiments.bench_train: training frames/s per algo and worker count, by default on the ring
# (env=ring for the one-agent algos, multi_agent_env=ring_multi with 3 AVs for the several-agent ones),
# each beside the training env's own frames/s, and SB3's PPO on the same env.
defaults:
  - bench_train_schema
  - env: ring
  - _self_

multi_agent_env: ring_multi   # where the several-agent algos train
algos: [dqn, ppo, shared_ppo, independent_ppo, vdn, qmix]
workers: [1, 2]
envs_per_worker: [8]   # and cells of 1 worker stepping 8 envs as one batch (collector.envs_per_worker:
batched_algos: [dqn, ppo, shared_ppo, independent_ppo, vdn, qmix]   # on the ring, 8 rings in one simulation)
overlapped_algos: [dqn]   # and those cells with collector.overlap=true (off-policy only; vdn, qmix gain 16-19 %)
min_frames_per_env: 125     # in those cells, frames_per_batch >= this x the envs
seconds: 2.0
env_seconds: 1.0
sb3: true
seed: 0
# Shorter first batches, so that a cell starts timing sooner. None changes the work per frame:
# PPO keeps its minibatch (1000) and epochs (10), so a frame costs the same updates; VDN and QMIX
# take one gradient step per train_every frames whatever the batch, and only collect fewer
# random frames before they start learning.
algo_overrides:
  ppo: [algo.frames_per_batch=1000]
  shared_ppo: [algo.frames_per_batch=1000]
  independent_ppo: [algo.frames_per_batch=1000]
  vdn: [algo.frames_per_batch=200, algo.init_random_frames=200]
  qmix: [algo.frames_per_batch=200, algo.init_random_frames=200]

hydra:
  job:
    name: bench_train
  run:
    dir: outputs/bench_train/${now:%Y%m%d-%H%M%S}
