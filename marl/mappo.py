"""PPO for a group of agents on TorchRL's multi-agent parts: MultiAgentMLP, GAE and ClipPPOLoss on the group's keys.

``shared_ppo`` (distributed learning): one actor and one critic whose parameters all agents
share, trained on every agent's experience. ``independent_ppo`` (fully independent
learning): MultiAgentMLP with ``share_params=False`` keeps a separate network per agent, run
in one vectorised pass; the action scale, the advantage normalisation and the gradient
clipping are per agent too, so no agent's update depends on another's.
"""

from __future__ import annotations

import warnings
from typing import Any

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictSequential
from torch import nn
from torchrl.modules import MultiAgentMLP, ProbabilisticActor, TanhNormal
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE

from marl.envs import GROUP
from marl.networks import refuse_continuous_options_on_discrete, scale_output_layer, set_output_bias, tanh_preimage
from marl.ppo import PPOLearner


class AgentScale(nn.Module):
    """A state-independent action scale: one per agent, or one for all when shared."""

    def __init__(self, n_agents: int, n_actions: int, init_log_std: float, shared: bool) -> None:
        super().__init__()
        self.log_std = nn.Parameter(torch.full((1 if shared else n_agents, n_actions), float(init_log_std)))

    def forward(self, loc: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return loc, self.log_std.exp().expand_as(loc)


class StateAndOwnObservation(nn.Module):
    """Each agent's critic input: the env's global state beside the agent's own observation."""

    def forward(self, observation: torch.Tensor, state: torch.Tensor) -> torch.Tensor:
        shared = state.unsqueeze(-2).expand(*observation.shape[:-1], state.shape[-1])
        return torch.cat([shared, observation], dim=-1)


class MultiAgentPPOLearner(PPOLearner):
    reward_key = ("next", GROUP, "reward")

    @property
    def shared(self) -> bool:
        return self.cfg.name == "shared_ppo"

    def _networks(self) -> tuple[ProbabilisticActor, TensorDictModule]:
        cfg, source = self.cfg, self.source
        if not source.multi_agent:
            raise ValueError(f"algo={cfg.name}: needs a multi-agent env (PettingZoo); got env={source.name}")
        n, n_obs = source.n_agents, source.observation_shape[-1]
        spec = source.group_action_spec()
        obs_key = (GROUP, "observation")

        def net(outputs: int, centralised: bool = False, inputs: int = n_obs) -> MultiAgentMLP:
            return MultiAgentMLP(
                n_agent_inputs=inputs,
                n_agent_outputs=outputs,
                n_agents=n,
                centralized=centralised,
                share_params=self.shared,
                num_cells=list(cfg.num_cells),
                activation_class=nn.Tanh,
            )

        if source.discrete:
            refuse_continuous_options_on_discrete(cfg, source)
            head = net(source.action_spec.n)
            scale_output_layer(head, cfg.init_policy_scale)
            module = TensorDictModule(head, [obs_key], [(GROUP, "logits")])
            actor = ProbabilisticActor(
                module,
                in_keys=[(GROUP, "logits")],
                out_keys=[(GROUP, "action")],
                spec=spec,
                distribution_class=torch.distributions.Categorical,
                return_log_prob=True,
                log_prob_key=(GROUP, "action_log_prob"),
            )
        else:
            n_act = source.action_spec.shape[-1]
            head = net(n_act)
            scale_output_layer(head, cfg.init_policy_scale)
            if cfg.init_action is not None:
                set_output_bias(
                    head, tanh_preimage(cfg.init_action, spec.space.low, spec.space.high, "algo.init_action")
                )
            body = nn.Sequential(head, AgentScale(n, n_act, cfg.init_log_std, self.shared))
            module = TensorDictModule(body, [obs_key], [(GROUP, "loc"), (GROUP, "scale")])
            actor = ProbabilisticActor(
                module,
                in_keys={"loc": (GROUP, "loc"), "scale": (GROUP, "scale")},
                out_keys=[(GROUP, "action")],
                spec=spec,
                distribution_class=TanhNormal,
                distribution_kwargs={"low": spec.space.low, "high": spec.space.high},
                return_log_prob=True,
                log_prob_key=(GROUP, "action_log_prob"),
            )
        probe = TensorDict({obs_key: torch.zeros(n, *source.observation_shape)}, [])
        if cfg.critic_state:
            if source.state_shape is None:
                raise ValueError(
                    f"algo.critic_state=true: the critic needs the env's state(); env={source.name} has none"
                )
            critic_input = TensorDictModule(StateAndOwnObservation(), [obs_key, "state"], [(GROUP, "critic_input")])
            state_net = net(1, cfg.centralised_critic, source.state_shape[-1] + n_obs)
            critic = TensorDictSequential(
                critic_input, TensorDictModule(state_net, [(GROUP, "critic_input")], [(GROUP, "state_value")])
            )
            probe["state"] = torch.zeros(source.state_shape)
        else:
            critic = TensorDictModule(net(1, cfg.centralised_critic), [obs_key], [(GROUP, "state_value")])
        actor(probe)
        critic(probe)
        return actor, critic

    def _log_std(self) -> nn.Parameter:
        return self.actor.module[0].module[1].log_std

    def _loss_options(self) -> dict[str, Any]:
        # Independent agents normalise their advantages over their own samples only.
        return {} if self.shared else {"normalize_advantage_exclude_dims": (-2,)}

    def _losses(self, minibatch: TensorDictBase) -> TensorDictBase:
        if not self.shared:
            return super()._losses(minibatch)
        with warnings.catch_warnings():
            # One policy for all agents: normalising its advantages over them all is intended,
            # and TorchRL warns about exactly that on every process's first minibatch.
            warnings.filterwarnings("ignore", message="You requested advantage normalization")
            return self.loss(minibatch)

    def _configure(self, advantage: GAE, loss: ClipPPOLoss) -> None:
        keys = {
            "reward": (GROUP, "reward"),
            "done": (GROUP, "done"),
            "terminated": (GROUP, "terminated"),
            "value": (GROUP, "state_value"),
            "advantage": (GROUP, "advantage"),
            "value_target": (GROUP, "value_target"),
        }
        advantage.set_keys(**keys)
        loss.set_keys(**keys, action=(GROUP, "action"), sample_log_prob=(GROUP, "action_log_prob"))

    def _clip_gradients(self) -> None:
        if self.shared:
            super()._clip_gradients()
            return
        # Every parameter has the agent dimension first: clip each agent's gradient by its own norm.
        grads = [p.grad for p in self.loss.parameters() if p.grad is not None]
        n = self.source.n_agents
        assert all(g.shape[0] == n for g in grads), "independent_ppo: a parameter without an agent dimension"
        norms = torch.stack([g.reshape(n, -1).pow(2).sum(-1) for g in grads]).sum(0).sqrt()
        factor = (self.cfg.grad_clip / (norms + 1e-6)).clamp(max=1.0)
        for g in grads:
            g.mul_(factor.view(n, *([1] * (g.ndim - 1))))
