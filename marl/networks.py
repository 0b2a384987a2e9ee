"""Network builders shared by the learners."""

from __future__ import annotations

import math
from typing import Any

import torch
from torch import nn
from torchrl.modules import MLP, MultiAgentMLP
from torchrl.modules.models import DuelingMlpDQNet

from controllers.errors import ConfigError


def scale_output_layer(net: nn.Module, scale: float) -> None:
    """Multiply the weights and bias of the last Linear layer of an MLP or a MultiAgentMLP by ``scale``."""
    if scale == 1.0:
        return
    with torch.no_grad():
        if isinstance(net, MultiAgentMLP):
            last = max(net.params.keys(), key=int)
            for value in net.params[last].values():
                value.mul_(scale)
            return
        linear = [m for m in net.modules() if isinstance(m, nn.Linear)][-1]
        linear.weight.mul_(scale)
        linear.bias.mul_(scale)


def set_output_bias(net: nn.Module, value: float) -> None:
    """Set every bias of the last Linear layer of an MLP or a MultiAgentMLP to ``value``."""
    with torch.no_grad():
        if isinstance(net, MultiAgentMLP):
            last = max(net.params.keys(), key=int)
            net.params[last]["bias"].fill_(value)
            return
        [m for m in net.modules() if isinstance(m, nn.Linear)][-1].bias.fill_(value)


def tanh_preimage(action: float, low: torch.Tensor, high: torch.Tensor, key: str) -> float:
    """The pre-tanh location whose squashed value is ``action`` in [low, high] (TanhNormal's mean map);
    ``action`` must lie strictly inside the bounds, or ConfigError naming ``key``."""
    lo, hi = float(low.min()), float(high.max())
    if float(low.max()) != lo or float(high.min()) != hi:
        raise ConfigError(key, f"needs the same bounds on every action dimension (got {low} .. {high})")
    if not lo < action < hi:
        raise ConfigError(key, f"must be strictly inside the action bounds ({lo:g}, {hi:g}) (got {action})")
    return math.atanh((2 * action - lo - hi) / (hi - lo))


def refuse_continuous_options_on_discrete(cfg: Any, source: Any) -> None:
    for option in ("init_action", "final_log_std"):
        if getattr(cfg, option) is not None:
            raise ConfigError(f"algo.{option}", f"is for continuous actions; env={source.name} has discrete actions")


def mlp(in_features: int, out_features: int, num_cells: list[int]) -> MLP:
    return MLP(in_features=in_features, out_features=out_features, num_cells=list(num_cells), activation_class=nn.ReLU)


def dueling_q_net(out_features: int, num_cells: list[int]) -> DuelingMlpDQNet:
    """Shared trunk of all but the last width; value and advantage heads of the last width.

    Its layers are lazy: run one forward pass before handing it to an optimiser or a loss.
    """
    trunk, head = list(num_cells[:-1]) or [num_cells[0]], num_cells[-1]
    return DuelingMlpDQNet(
        out_features,
        1,
        mlp_kwargs_feature={"num_cells": trunk[:-1], "out_features": trunk[-1], "activation_class": nn.ReLU},
        mlp_kwargs_output={"num_cells": [head], "activation_class": nn.ReLU},
    )
