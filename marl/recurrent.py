"""A recurrent Q-network for a group of agents: each agent's observation and last action through an MLP and a GRU.

TorchRL's GRUModule works on one agent's batch; this carries an agent dimension. One network
is shared by all agents (as in QMIX), optionally told which agent it runs for.

Two modes:
- step (collection, evaluation): one step, inputs ``[*B, agents, ...]``; the hidden state
  starts from zeros where ``is_init`` is set;
- sequence (training, inside ``sequence_mode()``): inputs ``[B, T, agents, ...]`` from the
  replay buffer; the stored hidden state of each sequence's first step seeds the GRU, and
  it is zeroed again at any ``is_init`` inside the sequence.
Either way the module outputs the Q-values and, under ``("next", ...)``, the hidden state
after this step, which the collector carries to the next step.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import torch
from torch import nn
from torchrl.data import Unbounded
from torchrl.envs import InitTracker, TensorDictPrimer, Transform

from marl.envs import GROUP
from marl.networks import mlp

HIDDEN_KEY = (GROUP, "rnn_hidden")
LAST_ACTION_KEY = (GROUP, "last_action")
IN_KEYS = [(GROUP, "observation"), LAST_ACTION_KEY, HIDDEN_KEY, "is_init"]
OUT_KEYS = [(GROUP, "action_value"), ("next", *HIDDEN_KEY)]


class MultiAgentGRUQNet(nn.Module):
    def __init__(
        self, n_obs: int, n_actions: int, n_agents: int, num_cells: list[int], hidden: int, agent_id_input: bool
    ) -> None:
        super().__init__()
        self.n_agents, self.agent_id_input, self.hidden = n_agents, agent_id_input, hidden
        n_in = n_obs + n_actions + (n_agents if agent_id_input else 0)
        self.encoder = nn.Sequential(mlp(n_in, num_cells[-1], list(num_cells[:-1])), nn.ReLU())
        self.gru = nn.GRU(num_cells[-1], hidden, batch_first=True)
        self.head = nn.Linear(hidden, n_actions)
        self.sequence = False

    @contextmanager
    def sequence_mode(self) -> Iterator[None]:
        self.sequence, previous = True, self.sequence
        try:
            yield
        finally:
            self.sequence = previous

    def _inputs(self, obs: torch.Tensor, last_action: torch.Tensor) -> torch.Tensor:
        parts = [obs, last_action]
        if self.agent_id_input:
            ids = torch.eye(self.n_agents, dtype=obs.dtype, device=obs.device)
            parts.append(ids.expand(*obs.shape[:-1], self.n_agents))
        return self.encoder(torch.cat(parts, dim=-1))

    def forward(
        self, obs: torch.Tensor, last_action: torch.Tensor, hidden: torch.Tensor, is_init: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        x = self._inputs(obs, last_action)
        if not self.sequence:
            keep = (~is_init).to(hidden.dtype).unsqueeze(-1)  # [*B, 1, 1] against [*B, agents, hidden]
            batch = x.shape[:-1]
            h = (hidden * keep).reshape(1, -1, self.hidden)
            out, h = self.gru(x.reshape(-1, 1, x.shape[-1]), h)
            h = h.reshape(*batch, self.hidden)
            return self.head(h), h
        return self._sequence(x, hidden, is_init)

    def _sequence(
        self, x: torch.Tensor, hidden: torch.Tensor, is_init: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        b, t, n, _ = x.shape
        resets = is_init.reshape(b, t)
        # [B, T, agents, F] -> [B * agents, T, F]: each agent's sequence is one GRU batch row.
        seq = x.permute(0, 2, 1, 3).reshape(b * n, t, -1)
        h = hidden[:, 0] * (~resets[:, 0]).to(hidden.dtype).view(b, 1, 1)
        h = h.reshape(1, b * n, self.hidden)
        if not resets[:, 1:].any():
            out, _ = self.gru(seq, h)  # the fast path: no episode starts inside the sequences
        else:
            steps = []
            keep = (~resets).to(hidden.dtype).repeat_interleave(n, dim=0)  # [B * agents, T]
            for k in range(t):
                if k > 0:
                    h = h * keep[:, k].view(1, -1, 1)
                step, h = self.gru(seq[:, k : k + 1], h)
                steps.append(step)
            out = torch.cat(steps, dim=1)
        out = out.reshape(b, n, t, self.hidden).permute(0, 2, 1, 3)  # back to [B, T, agents, hidden]
        return self.head(out), out


class OneHotAction(nn.Module):
    """The chosen action as the next step's last-action input."""

    def __init__(self, n_actions: int) -> None:
        super().__init__()
        self.n_actions = n_actions

    def forward(self, action: torch.Tensor) -> torch.Tensor:
        return nn.functional.one_hot(action.long(), self.n_actions).float()


class RecurrentTransforms:
    """Picklable factory of what the training envs need: ``is_init``, and zero hidden state and last action at reset."""

    def __init__(self, n_agents: int, hidden: int, n_actions: int) -> None:
        self.n_agents, self.hidden, self.n_actions = n_agents, hidden, n_actions

    def zeros(self) -> dict:
        return {
            HIDDEN_KEY: torch.zeros(self.n_agents, self.hidden),
            LAST_ACTION_KEY: torch.zeros(self.n_agents, self.n_actions),
        }

    def __call__(self) -> list[Transform]:
        primer = TensorDictPrimer(
            {
                HIDDEN_KEY: Unbounded(shape=(self.n_agents, self.hidden)),
                LAST_ACTION_KEY: Unbounded(shape=(self.n_agents, self.n_actions)),
            },
            default_value=0.0,
            reset_key="_reset",  # the episode's root reset, not a per-agent one
            expand_specs=True,  # to the env's batch (collector.envs_per_worker)
        )
        return [InitTracker(), primer]
