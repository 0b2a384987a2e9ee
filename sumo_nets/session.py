"""The one libsumo simulation a process may run, and who holds it.

libsumo is SUMO linked into this process: a second ``start`` silently replaces the first
simulation. So an environment claims the process's simulation when it first loads a scenario
(at ``reset``) and gives it back in ``close()``. Building an environment claims nothing. A task
whose simulation is held by another live environment runs in a worker process instead
(``sumo_nets.hosting``), transparently.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence

import libsumo

_owner: weakref.ref | None = None


class SimulationInUse(RuntimeError):
    pass


def _holder() -> object | None:
    return _owner() if _owner is not None else None


class LibsumoSession:
    """One environment's claim on the process's libsumo simulation, taken at its first ``load``."""

    def __init__(self, owner: object) -> None:
        self._owner = weakref.ref(owner)
        self._started = False

    @property
    def active(self) -> bool:
        """Whether this session holds the process's simulation."""
        holder = _holder()
        return holder is not None and holder is self._owner()

    def free(self) -> bool:
        """Whether ``load`` can run here: nobody holds the simulation, or this session does."""
        holder = _holder()
        return holder is None or self.active

    def load(self, sumo_args: Sequence[str]) -> None:
        """Start SUMO with these arguments, or reload it in place when this session already runs it."""
        global _owner
        if not self.active:
            holder = _holder()
            if holder is not None:
                raise SimulationInUse(
                    f"libsumo runs one simulation per process and a {type(holder).__name__} holds it: "
                    "close() that environment first (sumo_nets.hosting runs a second one in a worker process)"
                )
            _close_libsumo()  # a holder that was garbage-collected without close()
            _owner = self._owner
            self._started = False
        if self._started:
            libsumo.load(list(sumo_args))
        else:
            libsumo.start(["sumo", *sumo_args])
            self._started = True

    def close(self) -> None:
        global _owner
        if self.active:
            _close_libsumo()
            _owner = None
        self._started = False


def _close_libsumo() -> None:
    if libsumo.simulation.isLoaded():
        libsumo.close()
