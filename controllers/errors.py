"""The one error every package raises for a bad config value, naming the key at fault.

It lives here because ``controllers`` is the leaf package (numpy only): ``sumo_nets``, ``robots``,
``marl`` and ``experiments`` may all import it without importing each other. The CLI prints it in
one line, ``error: <key>: <problem>``, and exits with status 2.
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any


class ConfigError(ValueError):
    """A config value is out of range. ``key`` is the dotted key, relative to where it was checked."""

    def __init__(self, key: str, problem: str) -> None:
        super().__init__(f"{key}: {problem}")
        self.key = key
        self.problem = problem

    def under(self, prefix: str) -> ConfigError:
        """The same error with ``prefix.`` in front of its key (``env.`` for an env's own keys)."""
        return ConfigError(f"{prefix}.{self.key}", self.problem)


def require_finite(params: Any, key: str, positive: tuple[str, ...] = ()) -> None:
    """Every number of the dataclass ``params`` finite; those in ``positive`` > 0, the others >= 0.

    ConfigError at ``key.<field>`` for the first that is not."""
    for f in fields(params):
        value = getattr(params, f.name)
        if isinstance(value, bool) or not isinstance(value, int | float):
            continue
        low_ok = value > 0 if f.name in positive else value >= 0
        if not (math.isfinite(value) and low_ok):
            bound = "> 0" if f.name in positive else ">= 0"
            raise ConfigError(f"{key}.{f.name}", f"must be a finite number {bound} (got {value!r})")
