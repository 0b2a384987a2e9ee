"""``env=cartpole``: Gymnasium's CartPole-v1, a sanity task showing that the learners know no traffic.

Scored by the mean return over episodes; it has no controllers and is not recorded.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym

from experiments.tasks import register
from experiments.tasks.base import Task
from marl import caps


@dataclass
class CartPoleSchema:
    """Gymnasium's CartPole-v1."""

    name: str = "cartpole"


class CartPoleTask(Task):
    name = "cartpole"
    schema = CartPoleSchema
    recordable = False

    def make_env(self, cfg: CartPoleSchema, **overrides: Any) -> Any:
        return gym.make("CartPole-v1")

    def offers(self, cfg: Any) -> frozenset[str]:
        return frozenset({caps.ONE_AGENT, caps.DISCRETE_ACTIONS})


TASK = register(CartPoleTask())
