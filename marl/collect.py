"""Collectors over worker processes: TorchRL's MultiSyncCollector, or RayCollector for clusters.

Training envs always live in worker processes, even with one worker: libsumo allows one
simulation per process, and this keeps the learner's own process free for evaluation.
"""

from __future__ import annotations

import multiprocessing
import signal
from collections.abc import Callable, Iterator
from typing import Any

import torch
from tensordict import TensorDictBase
from torchrl.collectors import Collector, MultiAsyncCollector, MultiSyncCollector
from torchrl.envs import Compose, EnvBase, ParallelEnv, RewardSum, StepCounter, Transform, TransformedEnv
from torchrl.weight_update import SharedMemWeightSyncScheme

from marl.config import CollectorConfig
from marl.envs import EnvMaker


class WithEpisodeStats:
    """Picklable env factory adding the episode return and length to every step, and a learner's own transforms.

    With ``envs`` > 1 it builds that many envs stepped as one batch: ``make_vector(envs)`` where the
    source has it, else TorchRL's ParallelEnv of ``make``."""

    def __init__(
        self,
        make: EnvMaker,
        extra: Callable[[], list[Transform]] | None = None,
        envs: int = 1,
        make_vector: Callable[[int], EnvBase] | None = None,
    ) -> None:
        self.make, self.extra, self.envs, self.make_vector = make, extra, envs, make_vector

    def base_env(self) -> EnvBase:
        if self.envs == 1:
            return self.make()
        if self.make_vector is not None:
            return self.make_vector(self.envs)
        return ParallelEnv(self.envs, self.make, mp_start_method="spawn")

    def __call__(self) -> EnvBase:
        if multiprocessing.parent_process() is not None:
            # Ctrl-C in a terminal reaches the whole process group. A worker that died of it
            # could leave the learner waiting on it forever; the learner alone handles it,
            # saves its checkpoint and shuts the workers down.
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            # One policy forward per step on a tiny network: a second thread only competes with
            # the learner's process and the other workers for the cores (docs/performance.md).
            torch.set_num_threads(1)
        transforms = [RewardSum(), StepCounter(), *(self.extra() if self.extra else [])]
        return TransformedEnv(self.base_env(), Compose(*transforms))


def standard_start_method(make: Any) -> None:
    """Workers start by one of Python's own methods.

    Where nothing chose one yet, a fork server that has imported TorchRL and the env factory's
    module once: each worker is then a fork of it, ready in a fraction of a second, where a
    spawned worker imports torch and TorchRL afresh (about 4 s per worker on this project's
    machine, per collector; docs/performance.md). That replaces spawn, which importing TorchRL
    sets: a fork server is as safe, since it forks before any thread starts. Inside a joblib
    (loky) worker, such as Hydra's joblib launcher runs a sweep's jobs in, the default is
    loky's, which cannot hand torch's shared memory to a child; the platform's own default can."""
    current = multiprocessing.get_start_method(allow_none=True)
    if current == "loky":
        method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
        multiprocessing.set_start_method(method, force=True)
    elif current in (None, "spawn") and "forkserver" in multiprocessing.get_all_start_methods():
        multiprocessing.set_forkserver_preload(["torchrl.collectors", "torchrl.envs", type(make).__module__])
        multiprocessing.set_start_method("forkserver", force=True)


class OverlappedCollector(MultiAsyncCollector):
    """TorchRL's MultiAsyncCollector with its one worker's batches shaped as MultiSyncCollector stacks them."""

    def iterator(self) -> Iterator[TensorDictBase]:
        for batch in super().iterator():
            yield batch.unsqueeze(0)


def make_collector(
    make: EnvMaker,
    make_vector: Callable[[int], EnvBase] | None,
    extra_transforms: Callable[[], list[Transform]] | None,
    policy: Any,
    cfg: CollectorConfig,
    frames_per_batch: int,
    total_frames: int,
    seed: int,
    init_random_frames: int = 0,
):
    makers = [WithEpisodeStats(make, extra_transforms, cfg.envs_per_worker, make_vector)] * cfg.workers
    if cfg.backend == "ray":
        from torchrl.collectors.distributed import RayCollector

        init = {"address": cfg.ray_address} if cfg.ray_address else {"num_cpus": cfg.workers}
        init["log_to_driver"] = False  # workers would print their policy; errors still reach us
        collector = RayCollector(
            makers,
            policy,
            frames_per_batch=frames_per_batch,
            total_frames=total_frames,
            collector_class=Collector,
            collector_kwargs={"init_random_frames": init_random_frames},
            ray_init_config=init,
            remote_configs={"num_cpus": 1},
            sync=True,
        )
        collector.update_policy_weights_(policy)
    elif cfg.overlap:
        standard_start_method(make)
        collector = OverlappedCollector(
            makers,
            policy,
            frames_per_batch=frames_per_batch,
            total_frames=total_frames,
            init_random_frames=init_random_frames,
            # The iterator sends the weights just before it tells the worker to go on, while the
            # worker waits: every batch is collected with one set of weights, the one from before
            # the learner's update on the batch before it.
            update_at_each_batch=True,
            weight_sync_schemes={"policy": SharedMemWeightSyncScheme(atomic=True)},
        )
    else:
        standard_start_method(make)
        collector = MultiSyncCollector(
            makers,
            policy,
            frames_per_batch=frames_per_batch,
            total_frames=total_frames,
            init_random_frames=init_random_frames,
            cat_results="stack",
            # Workers keep a private copy of the weights and see new ones only on
            # update_policy_weights_(): collection never reads a half-updated network.
            weight_sync_schemes={"policy": SharedMemWeightSyncScheme(atomic=True)},
        )
    collector.set_seed(seed)
    return collector
