"""The one libsumo simulation a process may run, and who owns it.

libsumo is SUMO linked into this process: a second ``start`` silently replaces the first
simulation. An environment therefore claims the process's simulation when it is built and
gives it back in ``close()``; a second live environment fails at once. Run environments in
parallel as subprocesses, for example with ``torchrl.envs.ParallelEnv``.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence

import libsumo

_owner: weakref.ref | None = None


class SimulationInUse(RuntimeError):
    pass


class LibsumoSession:
    """A claim on the process's libsumo simulation, held by one environment."""

    def __init__(self, owner: object) -> None:
        global _owner
        current = _owner() if _owner is not None else None
        if current is not None:
            raise SimulationInUse(
                f"libsumo runs one simulation per process and a {type(current).__name__} already "
                "holds it: close() that environment first, or run environments in subprocesses "
                "(torchrl.envs.ParallelEnv, or one process per env)"
            )
        _close_libsumo()  # an owner that was garbage-collected without close()
        _owner = weakref.ref(owner)
        self._owner_ref = _owner
        self._started = False

    def load(self, sumo_args: Sequence[str]) -> None:
        """Start SUMO with these arguments, or reload it in place when it already runs."""
        if not self.active:
            raise SimulationInUse("this environment is closed")
        if self._started:
            libsumo.load(list(sumo_args))
        else:
            libsumo.start(["sumo", *sumo_args])
            self._started = True

    @property
    def active(self) -> bool:
        return _owner is self._owner_ref

    def close(self) -> None:
        global _owner
        if self.active:
            _close_libsumo()
            _owner = None
        self._started = False


def _close_libsumo() -> None:
    if libsumo.simulation.isLoaded():
        libsumo.close()
