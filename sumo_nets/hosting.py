"""Several SUMO simulations in one process: the first on libsumo here, the others in worker processes.

libsumo holds one simulation per process. ``HostedTask`` wraps a traffic task (``RingTask``,
``HighwayTask``): while this process's simulation is free, or held by this task, the task runs
here, on the libsumo fast path; when another live environment holds it, the task's first
``reset`` starts a worker process that builds the same task from the same config and answers
``reset``, ``step`` and ``global_state`` over a socket pair. The worker is a fresh interpreter
(``python -c``), so it inherits no libsumo state and does not import the caller's ``__main__``
(a script needs no ``if __name__ == "__main__"`` guard). It draws from a copy of the caller's
random generator and hands its state back after every call, so the same seed gives the same
trajectory either way, and the caller's generator stays where a local task would leave it.
``close()`` ends the worker; a worker that dies raises ``SimulationWorkerDied`` at the next
call, with its exit code, instead of hanging.

Why a worker process and not TraCI: TraCI could hold several labelled connections in one
process, but every libsumo call becomes a socket round trip, and a ring step makes about 70 of
them (measured: ``experiments.bench env=ring`` prints both). One pipe round trip per env step
costs far less.
"""

from __future__ import annotations

import pickle
import socket
import subprocess
import sys
import weakref
from multiprocessing.connection import Connection
from typing import Any

import numpy as np


class SimulationWorkerDied(RuntimeError):
    pass


def serve(fd: int) -> None:
    """The worker's main: read the task to build from the connection on ``fd``, then answer calls until ``close``."""
    conn = Connection(fd)
    task_class, cfg = conn.recv()
    task = task_class(cfg)
    rng = np.random.default_rng()
    while True:
        try:
            method, args = conn.recv()
        except EOFError:  # the caller is gone
            task.close()
            return
        try:
            if method == "close":
                task.close()
                conn.send(("ok", None))
                return
            if method == "reset":
                rng = args[0]  # the task draws from it in reset and, on the ring, in every step
                result = (task.reset(rng), rng.bit_generator.state)
            elif method == "step":
                result = (task.step(*args), rng.bit_generator.state)
            else:
                result = getattr(task, method)(*args)
            conn.send(("ok", result))
        except Exception as error:  # handed to the caller, who raises it
            try:
                conn.send(("error", error))
            except Exception:  # an exception that does not pickle
                conn.send(("error", RuntimeError(f"{type(error).__name__}: {error}")))


class TaskWorker:
    """One task in a worker process, behind a pipe."""

    def __init__(self, task_class: type, cfg: Any) -> None:
        ours, theirs = socket.socketpair()
        command = [sys.executable, "-c", f"from sumo_nets.hosting import serve; serve({theirs.fileno()})"]
        self._process = subprocess.Popen(command, pass_fds=(theirs.fileno(),))
        theirs.close()  # so that a dead worker reads as EOF here, not a hang
        self._conn = Connection(ours.detach())
        self.name = task_class.__name__
        self._conn.send((task_class, cfg))
        weakref.finalize(self, _end, self._process)  # an env dropped without close() ends its worker too

    def call(self, method: str, *args: Any) -> Any:
        try:
            self._conn.send((method, args))
            status, value = self._conn.recv()
        except (EOFError, OSError, pickle.UnpicklingError):
            try:
                code = self._process.wait(timeout=1)
            except subprocess.TimeoutExpired:
                code = None
            raise SimulationWorkerDied(f"the worker process running this {self.name} died (exit code {code})") from None
        if status == "error":
            raise value
        return value

    def close(self) -> None:
        if self._process.poll() is None:
            try:
                self.call("close")
            except SimulationWorkerDied:
                pass
        try:
            self._process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self._process.kill()
            self._process.wait()
        self._conn.close()

    @property
    def pid(self) -> int | None:
        return self._process.pid


def _end(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.kill()
        process.wait()


class HostedTask:
    """A traffic task, run here while this process's libsumo is free for it, else in a worker process.

    Every attribute but the running simulation (``sim``) is the local task's: spaces, config, the
    decoded actions. A task that needs no libsumo (the highway-env backend) always runs here.
    """

    def __init__(self, task_class: type, cfg: Any) -> None:
        self._task_class, self._cfg = task_class, cfg
        self.local = task_class(cfg)
        self.worker: TaskWorker | None = None
        self._rng: np.random.Generator | None = None  # the caller's, kept in step with the worker's copy

    @property
    def remote(self) -> bool:
        return self.worker is not None

    def __getattr__(self, name: str) -> Any:
        if name in ("local", "worker") or name.startswith("__"):
            raise AttributeError(name)
        if name == "sim" and self.worker is not None:
            raise AttributeError(
                "sim: this env's simulation runs in a worker process (another env holds this process's libsumo); "
                "close that env first to read the simulation here"
            )
        return getattr(self.local, name)

    def reset(self, rng: np.random.Generator) -> Any:
        if self.worker is None and not self.local.runs_here():
            self.worker = TaskWorker(self._task_class, self._cfg)
        if self.worker is None:
            return self.local.reset(rng)
        self._rng = rng
        result, state = self.worker.call("reset", rng)
        rng.bit_generator.state = state
        return result

    def step(self, actions: list[Any]) -> Any:
        if self.worker is None:
            return self.local.step(actions)
        result, state = self.worker.call("step", actions)
        if self._rng is not None:
            self._rng.bit_generator.state = state
        return result

    def global_state(self) -> np.ndarray:
        if self.worker is None:
            return self.local.global_state()
        return self.worker.call("global_state")

    def close(self) -> None:
        if self.worker is not None:
            self.worker.close()
            self.worker = None
        self.local.close()
