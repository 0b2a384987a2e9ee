"""Network builders shared by the learners."""

from __future__ import annotations

from torch import nn
from torchrl.modules import MLP
from torchrl.modules.models import DuelingMlpDQNet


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
