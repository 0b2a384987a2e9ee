"""The multi-agent learners (shared and independent PPO, VDN, QMIX) on the ring and on any shared-space ParallelEnv."""

import dataclasses
import warnings

import numpy as np
import pytest
import torch
from gymnasium import spaces
from omegaconf import OmegaConf
from pettingzoo import ParallelEnv
from tensordict import TensorDict
from torchrl.modules import QMixer, VDNMixer

from controllers.errors import ConfigError
from experiments import configs, tasks
from experiments.schema import ProtocolSchema
from experiments.tasks.ring import RingEnvSchema
from marl import (
    CollectorConfig,
    EnvSource,
    MultiAgentPPOConfig,
    ValueDecompositionConfig,
    make_learner,
    pettingzoo_env,
)
from marl import checkpoint as ckpt
from marl.envs import GROUP
from marl.recurrent import HIDDEN_KEY, MultiAgentGRUQNet

PPO = {"frames_per_batch": 100, "minibatch_size": 50, "epochs": 2, "num_cells": [16]}
VALUE = {"frames_per_batch": 100, "init_random_frames": 100, "batch_size": 4, "seq_len": 5, "buffer_size": 2000}
ALGOS = {
    "shared_ppo": MultiAgentPPOConfig(name="shared_ppo", **PPO),
    "independent_ppo": MultiAgentPPOConfig(name="independent_ppo", **PPO),
    "vdn": ValueDecompositionConfig(name="vdn", num_cells=[16], gru_hidden=8, **VALUE),
    "qmix": ValueDecompositionConfig(name="qmix", num_cells=[16], gru_hidden=8, mixing_embed_dim=8, **VALUE),
}
SHORT = ProtocolSchema(override_s=5.0, control_s=5.0, window_s=2.0)


def ring_multi(algo):
    action = "discrete" if algo in ("vdn", "qmix") else "continuous"
    return RingEnvSchema(name="ring_multi", num_avs=3, warmup_s=1.0, horizon_s=10.0, action=action)


@pytest.fixture(scope="module", params=list(ALGOS))
def trained(request):
    algo = request.param
    env_cfg = ring_multi(algo)
    learner = make_learner(tasks.env_source(env_cfg), ALGOS[algo], CollectorConfig(), seed=0)
    before = [p.detach().clone() for p in learner.loss.parameters()]
    learner.train(300)
    return algo, env_cfg, learner, before


def test_every_multi_agent_algorithm_trains_saves_reloads_and_evaluates(trained, tmp_path):
    algo, env_cfg, learner, before = trained
    assert learner.frames_done == 300 and learner.updates_done > 0
    assert any(not torch.equal(b, a) for b, a in zip(before, learner.loss.parameters())), "no parameter moved"
    source = tasks.env_source(env_cfg)
    ckpt.save(tmp_path / "last.pt", learner, algo, vars(ALGOS[algo]), tasks.identity(env_cfg), {})
    payload = ckpt.load(tmp_path / "last.pt")
    again = make_learner(source, ALGOS[algo], CollectorConfig(), seed=123)
    again.load_state_dict(payload["learner"])
    first, second = learner.policy(), again.policy()
    rng = np.random.default_rng(0)
    for _ in range(4):  # several steps: a recurrent policy's memory must reload too
        obs = {agent: rng.random(3, dtype=np.float32) for agent in source.agents}
        a, b = first.act(obs), second.act(obs)
        assert a.keys() == set(source.agents)
        for agent in a:
            np.testing.assert_array_equal(a[agent], b[agent])
    metrics, trajectory = tasks.task_of(env_cfg).score(env_cfg, second, [0], SHORT)
    assert metrics["num_avs"] == 3 and metrics["saturated_velocity"] >= 0.0
    assert trajectory.is_av.sum() == 3


def test_vdn_mixer_is_the_sum_of_the_agent_qs():
    mixer = VDNMixer(n_agents=3, device="cpu")
    q = torch.randn(7, 3, 1)
    torch.testing.assert_close(mixer(q), q.sum(dim=-2))


def test_qmix_mixer_is_monotonic_in_every_agent_q():
    torch.manual_seed(0)
    mixer = QMixer(state_shape=(44,), mixing_embed_dim=8, n_agents=3, device="cpu")
    q = torch.randn(64, 3, 1, requires_grad=True)
    state = torch.randn(64, 44) * 3
    mixer(q, state).sum().backward()
    assert (q.grad >= 0).all()
    assert (q.grad > 0).any()


def ppo_learner(name):
    return make_learner(tasks.env_source(ring_multi(name)), ALGOS[name], CollectorConfig(), seed=0)


def test_independent_ppo_keeps_separate_parameters_per_agent():
    learner = ppo_learner("independent_ppo")
    params = list(learner.loss.parameters())
    assert all(p.shape[0] == 3 for p in params), "every parameter has an agent dimension"
    weight = params[0]
    assert not torch.equal(weight[0], weight[1]), "agents start from different networks"
    # A loss on agent 0's action moves no other agent's gradient.
    td = TensorDict({(GROUP, "observation"): torch.rand(5, 3, 3)}, [5])
    learner.actor(td)
    learner.optimizer.zero_grad()
    td[GROUP, "loc"][:, 0].sum().backward()
    grads = [p.grad for p in learner.actor.parameters() if p.grad is not None]
    assert grads and all(g[1:].abs().sum() == 0 for g in grads)
    assert any(g[0].abs().sum() > 0 for g in grads)


def test_shared_ppo_shares_one_set_of_parameters():
    learner = ppo_learner("shared_ppo")
    td = TensorDict({(GROUP, "observation"): torch.rand(3).expand(5, 3, 3).clone()}, [5])
    learner.actor(td)
    loc = td[GROUP, "loc"]
    torch.testing.assert_close(loc[:, 0], loc[:, 1])  # same observation, same network, same action
    n_shared = sum(p.numel() for p in learner.actor.parameters())
    n_independent = sum(p.numel() for p in ppo_learner("independent_ppo").actor.parameters())
    assert n_independent == 3 * n_shared


def test_recurrent_state_resets_at_episode_boundaries():
    torch.manual_seed(0)
    net = MultiAgentGRUQNet(n_obs=3, n_actions=2, n_agents=3, num_cells=[8], hidden=4, agent_id_input=True)
    obs, last = torch.rand(3, 3), torch.zeros(3, 2)
    fresh_q, fresh_h = net(obs, last, torch.zeros(3, 4), torch.tensor([True]))
    carried = torch.randn(3, 4)
    q_reset, h_reset = net(obs, last, carried, torch.tensor([True]))
    q_kept, _ = net(obs, last, carried, torch.tensor([False]))
    torch.testing.assert_close(q_reset, fresh_q)
    torch.testing.assert_close(h_reset, fresh_h)
    assert not torch.allclose(q_kept, fresh_q)
    # Sequence mode (training): an is_init inside a sequence zeroes the state there, exactly as stepping does.
    seq_obs = torch.rand(1, 6, 3, 3)
    is_init = torch.tensor([True, False, False, True, False, False]).view(1, 6, 1)
    with net.sequence_mode():
        q_seq, _ = net(seq_obs, torch.zeros(1, 6, 3, 2), torch.randn(1, 6, 3, 4), is_init)
    h = torch.randn(3, 4)
    for t in range(6):
        q_step, h = net(seq_obs[0, t], torch.zeros(3, 2), h, is_init[0, t])
        torch.testing.assert_close(q_seq[0, t], q_step)


def test_the_collector_starts_each_episode_with_a_zero_state():
    env_cfg = ring_multi("vdn")
    env_cfg.horizon_s = 2.0  # 20 frames per episode
    learner = make_learner(tasks.env_source(env_cfg), ALGOS["vdn"], CollectorConfig(), seed=0)
    batches = []
    original = learner._learn
    learner._learn = lambda batch: (batches.append(batch.clone()), original(batch))[1]
    learner.train(100)
    batch = batches[0].reshape(-1)
    starts = batch["is_init"].squeeze(-1)
    assert starts.sum() >= 4
    assert (batch[HIDDEN_KEY][starts] == 0).all() and (batch[GROUP, "last_action"][starts] == 0).all()
    assert (batch[HIDDEN_KEY][~starts].abs().sum(dim=(-2, -1)) > 0).all()


class Signals(ParallelEnv):
    """A tiny cooperative game without SUMO: each agent sees a bit; the team is paid for each agent echoing its own."""

    metadata = {"name": "signals_v0"}

    def __init__(self, n=2, horizon=10):
        self.possible_agents = [f"robot_{k}" for k in range(n)]
        self.horizon = horizon

    def observation_space(self, agent):
        return spaces.Box(0.0, 1.0, shape=(2,), dtype=np.float32)

    def action_space(self, agent):
        return spaces.Discrete(2)

    def _observe(self):
        self.bits = self.rng.integers(0, 2, len(self.possible_agents))
        return {a: np.array([bit, self.t / self.horizon], np.float32) for a, bit in zip(self.agents, self.bits)}

    def reset(self, seed=None, options=None):
        self.rng = np.random.default_rng(seed)
        self.agents, self.t = list(self.possible_agents), 0
        return self._observe(), {a: {} for a in self.agents}

    def step(self, actions):
        self.t += 1
        paid = float(np.mean([int(actions[a]) == bit for a, bit in zip(self.agents, self.bits)]))
        agents = self.agents
        obs = self._observe()
        done = self.t >= self.horizon
        if done:
            self.agents = []
        nothing = {a: False for a in agents}
        return obs, {a: paid for a in agents}, nothing, {a: done for a in agents}, {a: {} for a in agents}

    def state(self):
        return np.array([self.t / self.horizon], np.float32)


def signals():
    return pettingzoo_env(Signals())


@pytest.mark.parametrize("algo", list(ALGOS))
def test_every_multi_agent_algorithm_trains_on_any_shared_space_parallel_env(algo):
    source = EnvSource.probe(signals, "signals")
    assert source.agents == ["robot_0", "robot_1"] and source.state_shape == (1,)
    learner = make_learner(source, ALGOS[algo], CollectorConfig(), seed=0)
    learner.train(200)
    actions = learner.policy().act({a: np.zeros(2, np.float32) for a in source.agents})
    assert set(actions) == set(source.agents) and all(a in (0, 1) for a in actions.values())


def test_shared_ppo_trains_without_torchrl_warning_about_its_advantage_normalisation():
    # Normalising over every agent is what one shared policy wants; the user should not be told otherwise.
    learner = make_learner(EnvSource.probe(signals, "signals"), ALGOS["shared_ppo"], CollectorConfig(), seed=0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        learner.train(200)
    assert learner.updates_done > 0
    assert not [w for w in caught if "advantage normalization" in str(w.message)]


def test_value_decomposition_options_train():
    """TD(lambda) targets over the sampled sequences, reward centering and summed team rewards."""
    cfg = ValueDecompositionConfig(
        name="qmix", value_estimator="td_lambda", lmbda=0.8, reward_center=True, team_reward="sum", **VALUE
    )
    learner = make_learner(EnvSource.probe(signals, "signals"), cfg, CollectorConfig(), seed=0)
    learner.train(300)
    assert learner.updates_done > 0 and learner.reward_count == 300
    assert learner.reward_sum / learner.reward_count > 0.8  # the sum over 2 agents: about 1 by chance (mean: 0.5)


class StatelessSignals(Signals):
    state = ParallelEnv.state  # the base class's: this env has no global state


@pytest.mark.parametrize("algo", ["shared_ppo", "independent_ppo"])
def test_the_state_critic_reads_the_global_state_and_trains(algo):
    cfg = MultiAgentPPOConfig(name=algo, critic_state=True, **PPO)
    learner = make_learner(tasks.env_source(ring_multi(algo)), cfg, CollectorConfig(), seed=0)
    obs = torch.rand(3, 3).expand(2, 3, 3).clone()
    td = TensorDict({(GROUP, "observation"): obs, "state": torch.rand(2, 44)}, [2])
    learner.critic(td)
    values = td[GROUP, "state_value"]
    assert values.shape == (2, 3, 1)
    assert not torch.allclose(values[0], values[1]), "same observations, different states: different values"
    learner.train(200)
    assert learner.updates_done > 0
    with pytest.raises(ValueError, match="critic_state=true: the critic needs the env's state"):
        stateless = EnvSource.probe(lambda: pettingzoo_env(StatelessSignals()), "stateless")
        make_learner(stateless, cfg, CollectorConfig(), seed=0)


def test_agents_with_different_spaces_are_refused():
    env = Signals()
    env.action_space = lambda agent: spaces.Discrete(3 if agent == "robot_1" else 2)
    with pytest.raises(ValueError, match="agents must share their spaces"):
        pettingzoo_env(env)


def test_multi_agent_algorithms_need_a_multi_agent_env_and_the_right_actions():
    with pytest.raises(ValueError, match="needs a multi-agent env"):
        make_learner(tasks.env_source(RingEnvSchema(warmup_s=1.0)), ALGOS["shared_ppo"], CollectorConfig(), seed=0)
    with pytest.raises(ValueError, match="needs discrete actions"):
        make_learner(tasks.env_source(ring_multi("shared_ppo")), ALGOS["vdn"], CollectorConfig(), seed=0)


def test_finer_discrete_accelerations_through_config():
    env_cfg = RingEnvSchema(name="ring_multi", num_avs=3, action="discrete", discrete_levels=5, warmup_s=1.0)
    env = tasks.make_env(env_cfg)
    try:
        assert env.action_space("av_0").n == 5
        np.testing.assert_allclose(env.task.action_levels, [-1.0, -0.5, 0.0, 0.5, 1.0])
        with pytest.raises(ValueError, match=r"integer in \[0, 4\]"):
            env.task.decode_action(5)
    finally:
        env.close()
    with pytest.raises(ConfigError, match="discrete_levels"):
        configs.env_config(OmegaConf.structured(RingEnvSchema(discrete_levels=1)))


def signals_return(policy, episodes=5):
    env, total = Signals(), 0.0
    for episode in range(episodes):
        policy.reset()
        obs, info = env.reset(seed=episode)
        while env.agents:
            obs, rewards, _, _, info = env.step(policy.act(obs, info))
            total += rewards["robot_0"]
    return total / episodes


@pytest.mark.parametrize("algo", list(ALGOS))
def test_multi_agent_learners_learn_far_better_than_chance(algo):
    """Chance echoes half the bits (5 of 10 per episode); a learner that has learnt the game gets 10."""
    cfg = {
        "shared_ppo": MultiAgentPPOConfig(name="shared_ppo", frames_per_batch=500, minibatch_size=100, lr=3e-3),
        "independent_ppo": MultiAgentPPOConfig(
            name="independent_ppo", frames_per_batch=500, minibatch_size=100, lr=3e-3
        ),
        "vdn": ValueDecompositionConfig(
            name="vdn", frames_per_batch=200, init_random_frames=200, eps_frames=1500, train_every=2, target_update=50
        ),
        "qmix": ValueDecompositionConfig(
            name="qmix", frames_per_batch=200, init_random_frames=200, eps_frames=1500, train_every=2, target_update=50
        ),
    }[algo]
    learner = make_learner(EnvSource.probe(signals, "signals"), cfg, CollectorConfig(), seed=0)
    untrained = signals_return(learner.policy())
    learner.train(3000)
    assert untrained <= 7.0 and signals_return(learner.policy()) >= 9.0


def test_a_worker_steps_several_multi_agent_envs_as_one_batch():
    """envs_per_worker for a ParallelEnv (the ring's: its rings in one simulation), and the recurrent
    state primed per env."""
    env_cfg = RingEnvSchema(name="ring_multi", num_avs=2, action="discrete", warmup_s=1.0, horizon_s=10.0)
    source = tasks.env_source(env_cfg)
    cfg = ValueDecompositionConfig(name="vdn", **VALUE)
    learner = make_learner(source, cfg, CollectorConfig(envs_per_worker=2), seed=0)
    seen = []
    learner.train(400, [lambda lr, stats: seen.append(stats)])
    assert learner.frames_done == 400 and sum(s.get("episodes", 0) for s in seen) == 4


def test_shared_ppo_init_action_starts_every_agent_at_that_action():
    cfg = dataclasses.replace(ALGOS["shared_ppo"], init_policy_scale=0.01, init_action=-0.3)
    policy = make_learner(tasks.env_source(ring_multi("shared_ppo")), cfg, CollectorConfig(), seed=0).policy()
    actions = policy.act({agent: np.full(3, 0.5, np.float32) for agent in policy.agents})
    assert np.concatenate(list(actions.values())) == pytest.approx([-0.3] * 3, abs=0.02)


@pytest.mark.parametrize("algo", ["vdn", "qmix"])
def test_two_collector_workers_give_the_same_network_for_the_same_seed(algo):
    # Two processes race to the learner each batch; the result must not depend on which is first.
    def run() -> tuple[list[torch.Tensor], list[torch.Tensor]]:
        learner = make_learner(tasks.env_source(ring_multi(algo)), ALGOS[algo], CollectorConfig(workers=2), seed=3)
        initial = [p.detach().clone() for p in learner.loss.parameters()]
        learner.train(600)
        return initial, [p.detach().clone() for p in learner.loss.parameters()]

    (initial, first), (_, second) = run(), run()
    assert not all(torch.equal(a, b) for a, b in zip(initial, first, strict=True)), "training must move the network"
    assert all(torch.equal(a, b) for a, b in zip(first, second, strict=True))


@pytest.mark.parametrize("algo", ["vdn", "qmix"])
def test_a_polyak_target_trails_the_online_agent_network(algo):
    cfg = dataclasses.replace(ALGOS[algo], target_tau=0.05)
    learner = make_learner(tasks.env_source(ring_multi(algo)), cfg, CollectorConfig(), seed=0)
    learner.train(300)
    online = learner.loss.local_value_network_params.detach()
    target = learner.loss.target_local_value_network_params
    pairs = list(zip(online.values(True, True), target.values(True, True)))
    assert learner.updates_done > 0 and not any(torch.equal(a, b) for a, b in pairs)
    before = target.clone()
    with learner.net.sequence_mode():
        learner._q_step(learner.loss(learner.buffer.sample().reshape(cfg.batch_size, cfg.seq_len))["loss"])
    online = learner.loss.local_value_network_params.detach()
    expected = before.apply(lambda old, new: 0.95 * old + 0.05 * new, online)
    assert all(torch.allclose(a, b) for a, b in zip(expected.values(True, True), target.values(True, True)))


@pytest.mark.parametrize("algo", ["vdn", "qmix"])
def test_an_overlapped_worker_gives_the_same_network_for_the_same_seed(algo):
    def run() -> tuple[list[torch.Tensor], list[torch.Tensor], list]:
        collector = CollectorConfig(envs_per_worker=2, overlap=True)
        learner = make_learner(tasks.env_source(ring_multi(algo)), ALGOS[algo], collector, seed=3)
        samples = []
        learner.loss.register_forward_pre_hook(lambda _, args: samples.append(args[0]))
        initial = [p.detach().clone() for p in learner.loss.parameters()]
        learner.train(600)
        return initial, [p.detach().clone() for p in learner.loss.parameters()], samples

    (initial, first, samples), (_, second, _) = run(), run()
    assert samples and not all(torch.equal(a, b) for a, b in zip(initial, first, strict=True))
    assert all(torch.equal(a, b) for a, b in zip(first, second, strict=True))
    for sample in samples:  # the batches of the overlapped worker still make whole trajectories
        traj = sample["collector", "traj_ids"]
        assert (traj == traj[:, :1]).all()


@pytest.mark.parametrize("algo", ["vdn", "qmix"])
def test_a_value_decomposition_round_takes_one_step_per_train_every_frames_on_its_own_sequences(algo):
    cfg = dataclasses.replace(ALGOS[algo], train_every=20)
    learner = make_learner(EnvSource.probe(signals, "signals"), cfg, CollectorConfig(), seed=0)
    samples = []
    learner.loss.register_forward_pre_hook(lambda _, args: samples.append(args[0]))
    learner.train(300)
    assert len(samples) == learner.updates_done == 3 * 100 // 20
    assert all(sample.batch_size == torch.Size([4, 5]) for sample in samples)
    for sample in samples:  # each row is one stretch of one trajectory
        traj = sample["collector", "traj_ids"]
        assert (traj == traj[:, :1]).all()
    assert not torch.equal(samples[0]["next", "reward"], samples[1]["next", "reward"])
