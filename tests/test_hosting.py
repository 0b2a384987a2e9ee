"""Several SUMO simulations in one process: the first on libsumo here, a second in a worker, the same trajectory."""

from __future__ import annotations

import os
import signal

import numpy as np
import pytest

from sumo_nets.highway import HighwayConfig, HighwayEnv, HighwayParallelEnv
from sumo_nets.hosting import SimulationWorkerDied
from sumo_nets.ring import RingConfig, RingEnv, RingParallelEnv

RING = RingConfig(warmup_s=3.0, horizon_s=20.0)
HIGHWAY = HighwayConfig(horizon_steps=100)


def rollout(env, seed: int, actions: list) -> list:
    obs, info = env.reset(seed=seed)
    out = [obs]
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        out += [obs, reward]
        if terminated or truncated:
            break
    return out


@pytest.mark.parametrize(
    ("make", "actions"),
    [
        (lambda: RingEnv(RING), [np.array([a], np.float32) for a in np.linspace(-1, 1, 60)]),
        (lambda: HighwayEnv(HIGHWAY), [k % 4 for k in range(60)]),
    ],
)
def test_a_second_live_env_runs_in_a_worker_and_gives_the_same_trajectory(make, actions):
    first, second = make(), make()
    try:
        here = rollout(first, 5, actions)
        there = rollout(second, 5, actions)
        assert not first.task.remote and second.task.remote
        assert len(here) == len(there)
        for a, b in zip(here, there):
            np.testing.assert_array_equal(a, b)
        assert first.np_random.bit_generator.state == second.np_random.bit_generator.state
    finally:
        first.close()
        second.close()


def test_the_worker_ends_with_close_and_libsumo_is_free_again():
    first, second = RingEnv(RING), RingEnv(RING)
    first.reset(seed=0)
    second.reset(seed=0)
    worker = second.task.worker
    second.close()
    assert worker._process.poll() is not None  # the worker process has exited
    first.close()
    third = RingEnv(RING)
    third.reset(seed=0)
    assert not third.task.remote
    third.close()


def test_several_agents_in_a_worker_too():
    first, second = RingParallelEnv(RING, num_avs=2), RingParallelEnv(RING, num_avs=2)
    try:
        a, _ = first.reset(seed=1)
        b, _ = second.reset(seed=1)
        assert second.task.remote and a.keys() == b.keys()
        for agent in a:
            np.testing.assert_array_equal(a[agent], b[agent])
        np.testing.assert_array_equal(first.state(), second.state())
        actions = {agent: np.array([0.3], np.float32) for agent in first.agents}
        np.testing.assert_array_equal(first.step(actions)[0]["av_0"], second.step(actions)[0]["av_0"])
    finally:
        first.close()
        second.close()


def test_a_worker_that_dies_raises_a_clear_error_not_a_hang():
    first, second = RingEnv(RING), RingEnv(RING)
    try:
        first.reset(seed=0)
        second.reset(seed=0)
        os.kill(second.task.worker.pid, signal.SIGKILL)
        with pytest.raises(SimulationWorkerDied, match=r"died \(exit code -9\)"):
            second.step(np.zeros(1, np.float32))
    finally:
        first.close()
        second.close()


def test_errors_in_the_worker_reach_the_caller_and_the_remote_simulation_is_not_read_here():
    first, second = RingEnv(RING), RingEnv(RING)
    try:
        first.reset(seed=0)
        second.reset(seed=0)
        with pytest.raises(ValueError, match="action: acceleration must be one number"):
            second.step(np.array([5.0], np.float32))
        with pytest.raises(AttributeError, match="runs in a worker process"):
            _ = second.simulation
    finally:
        first.close()
        second.close()


def test_the_highway_env_backend_never_needs_a_worker():
    first, second = HighwayEnv(HIGHWAY), HighwayParallelEnv(HIGHWAY, backend="highway_env", num_agents=2)
    try:
        first.reset(seed=0)
        second.reset(seed=0)
        assert not second.task.remote
    finally:
        first.close()
        second.close()
