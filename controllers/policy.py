"""The call shape shared by every policy, hand-written or learned (DESIGN.md, Interfaces)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol


class Policy(Protocol):
    def act(self, obs: Any, info: dict[str, Any]) -> Any: ...

    def reset(self) -> None: ...


class PerAgent:
    """One independent copy of a single-agent policy per agent: dicts in, dicts out."""

    def __init__(self, make: Callable[[], Policy]) -> None:
        self._make = make
        self._policies: dict[str, Policy] = {}

    def act(self, obs: dict[str, Any], info: dict[str, dict[str, Any]]) -> dict[str, Any]:
        for agent in obs:
            if agent not in self._policies:
                self._policies[agent] = self._make()
        return {agent: self._policies[agent].act(obs[agent], info[agent]) for agent in obs}

    def reset(self) -> None:
        for policy in self._policies.values():
            policy.reset()
