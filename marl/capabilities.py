"""What a learner needs from its task, declared next to its config, so the CLI can match the two.

A task says what it offers (``experiments.tasks``); a learner is allowed on it when everything
in its ``needs`` is on offer. No list of task or algorithm names decides it.
"""

from __future__ import annotations

from typing import Final

ONE_AGENT: Final = "one agent"  # a Gymnasium env: one policy acts
SEVERAL_AGENTS: Final = "several agents"  # a PettingZoo ParallelEnv whose agents share their spaces
DISCRETE_ACTIONS: Final = "discrete actions"
DISCRETE_OBSERVATIONS: Final = "discrete observations"  # finitely many states: a table can hold them
GLOBAL_STATE: Final = "global state"  # the ParallelEnv has state(), for mixers and centralised critics
MODEL: Final = "a known model"  # the task gives its deterministic transition model (marl.AgentModel)

ALL: Final = frozenset({ONE_AGENT, SEVERAL_AGENTS, DISCRETE_ACTIONS, DISCRETE_OBSERVATIONS, GLOBAL_STATE, MODEL})
