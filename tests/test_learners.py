"""The learner API on real envs: every algorithm trains, checkpoints reload exactly, resume continues."""

import copy
import dataclasses

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from experiments import tasks
from experiments.tasks.cartpole import CartPoleSchema
from experiments.tasks.ring import RingEnvSchema
from marl import CollectorConfig, DQNConfig, MultiAgentPPOConfig, PPOConfig, make_learner
from marl import checkpoint as ckpt

SHORT_RING = {"warmup_s": 1.0, "horizon_s": 10.0}

ALGOS = {
    "dqn": DQNConfig(name="dqn", frames_per_batch=50, init_random_frames=50, batch_size=16, num_cells=[16]),
    "double_dqn": DQNConfig(
        name="double_dqn", double=True, frames_per_batch=50, init_random_frames=50, batch_size=16, num_cells=[16]
    ),
    "dueling_dqn": DQNConfig(
        name="dueling_dqn", dueling=True, frames_per_batch=50, init_random_frames=50, batch_size=16, num_cells=[16, 16]
    ),
    "dueling_double_dqn": DQNConfig(
        name="dueling_dqn",
        dueling=True,
        double=True,
        frames_per_batch=50,
        init_random_frames=50,
        batch_size=16,
        num_cells=[16, 16],
    ),
    "ppo": PPOConfig(frames_per_batch=100, minibatch_size=50, epochs=2, num_cells=[16]),
}


def ring(action="continuous"):
    return RingEnvSchema(action=action, **SHORT_RING)


def cfg_for(env_name, algo):
    return CartPoleSchema() if env_name == "cartpole" else ring("continuous" if algo == "ppo" else "discrete")


def source_for(env_name, algo):
    return tasks.env_source(cfg_for(env_name, algo))


@pytest.mark.parametrize("env_name", ["ring", "cartpole"])
@pytest.mark.parametrize("algo", list(ALGOS))
def test_every_algorithm_trains_a_few_hundred_frames(env_name, algo):
    learner = make_learner(source_for(env_name, algo), ALGOS[algo], CollectorConfig(), seed=0)
    before = [p.detach().clone() for p in learner.loss.parameters()]
    seen = []
    learner.train(300, [lambda lr, stats: seen.append(stats)])
    assert learner.frames_done == 300 and seen[-1]["frames"] == 300
    assert learner.updates_done > 0
    after = list(learner.loss.parameters())
    assert any(not torch.equal(b, a) for b, a in zip(before, after)), "no parameter moved"


def test_ppo_on_discrete_ring_actions():
    learner = make_learner(tasks.env_source(ring("discrete")), ALGOS["ppo"], CollectorConfig(), seed=0)
    learner.train(100)
    assert learner.policy().act(np.zeros(3, np.float32)) in (0, 1)


def test_dqn_refuses_continuous_actions():
    with pytest.raises(ValueError, match="needs discrete actions"):
        make_learner(tasks.env_source(ring("continuous")), ALGOS["dqn"], CollectorConfig(), seed=0)


@pytest.mark.parametrize("algo", ["dueling_dqn", "ppo"])
def test_checkpoint_reloads_to_identical_actions(algo, tmp_path):
    source = source_for("ring", algo)
    learner = make_learner(source, ALGOS[algo], CollectorConfig(), seed=3)
    learner.train(200)
    path = tmp_path / "last.pt"
    identity = tasks.identity(cfg_for("ring", algo))
    ckpt.save(path, learner, algo, dataclasses.asdict(ALGOS[algo]), identity, {"seed": 3})
    payload = ckpt.load(path)
    reloaded = make_learner(source, type(ALGOS[algo])(**payload["algo_config"]), CollectorConfig(), seed=99)
    reloaded.load_state_dict(payload["learner"])
    observations = np.random.default_rng(0).uniform(0, 1, (50, 3)).astype(np.float32)
    first, second = learner.policy(), reloaded.policy()
    actions = [(first.act(o), second.act(o)) for o in observations]
    assert all(np.array_equal(a, b) for a, b in actions)
    assert len({str(a) for a, _ in actions}) > 1 or algo == "dueling_dqn"  # not a constant by construction
    assert payload["versions"]["torch"] != "not installed" and payload["git_commit"]


def test_resume_continues_frames_and_rng_streams(tmp_path):
    source = source_for("cartpole", "dqn")
    learner = make_learner(source, ALGOS["dqn"], CollectorConfig(), seed=0)
    learner.train(200)
    path = tmp_path / "ckpt.pt"
    ckpt.save(path, learner, "dqn", dataclasses.asdict(ALGOS["dqn"]), tasks.identity(CartPoleSchema()), {})
    expected_draw = torch.rand(4)  # what the stream gives right after the save
    eps = learner.exploration.eps.item()
    resumed = make_learner(source, ALGOS["dqn"], CollectorConfig(), seed=12345)
    resumed.load_state_dict(ckpt.load(path)["learner"])
    assert resumed.frames_done == 200 and resumed.exploration.eps.item() == eps
    assert torch.equal(torch.rand(4), expected_draw)
    resumed.train(100)
    assert resumed.frames_done == 300


def test_same_seed_gives_the_same_result():
    def run():
        learner = make_learner(source_for("cartpole", "ppo"), ALGOS["ppo"], CollectorConfig(), seed=7)
        learner.train(300)
        return [p.detach().clone() for p in learner.loss.parameters()]

    first, second = run(), run()
    assert all(torch.equal(a, b) for a, b in zip(first, second))


def test_checkpoint_for_another_env_is_refused(tmp_path):
    cart = source_for("cartpole", "ppo")
    learner = make_learner(cart, ALGOS["ppo"], CollectorConfig(), seed=0)
    path = tmp_path / "cart.pt"
    ckpt.save(path, learner, "ppo", dataclasses.asdict(ALGOS["ppo"]), tasks.identity(CartPoleSchema()), {})
    with pytest.raises(ckpt.CheckpointMismatch, match="trained on env=cartpole"):
        ckpt.check_matches(ckpt.load(path), tasks.identity(cfg_for("ring", "ppo")))
    with pytest.raises(ckpt.CheckpointMismatch, match="algo=ppo"):
        ckpt.check_matches(ckpt.load(path), tasks.identity(CartPoleSchema()), algo="dqn")
    ring = tasks.identity(cfg_for("ring", "ppo"))
    residual = {**ring, "details": {**ring.get("details", {}), "offset_catch_up_gain": 0.75}}
    with pytest.raises(ckpt.CheckpointMismatch, match=r"env.offset_catch_up_gain=unset here, 0.75 in training"):
        ckpt.check_matches({"env": residual, "algo": "ppo"}, ring)
    (tmp_path / "junk.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(ckpt.CheckpointMismatch, match="not a readable checkpoint"):
        ckpt.load(tmp_path / "junk.pt")


def test_checkpoint_write_is_atomic(tmp_path, monkeypatch):
    source = source_for("cartpole", "ppo")
    learner = make_learner(source, ALGOS["ppo"], CollectorConfig(), seed=0)
    path = tmp_path / "last.pt"
    ckpt.save(path, learner, "ppo", dataclasses.asdict(ALGOS["ppo"]), tasks.identity(CartPoleSchema()), {})
    good = path.read_bytes()

    def crash(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(torch, "save", crash)
    with pytest.raises(OSError):
        ckpt.save(path, learner, "ppo", dataclasses.asdict(ALGOS["ppo"]), tasks.identity(CartPoleSchema()), {})
    assert path.read_bytes() == good and list(tmp_path.iterdir()) == [path]


@pytest.mark.parametrize("algo", ["dqn", "ppo"])
def test_a_worker_steps_several_envs_as_one_batch_and_counts_their_episodes(algo):
    """collector.envs_per_worker: each env in its own process, one batch; episodes end on time in every one."""
    learner = make_learner(source_for("ring", algo), ALGOS[algo], CollectorConfig(envs_per_worker=2), seed=0)
    seen = []
    learner.train(400, [lambda lr, stats: seen.append(stats)])
    assert learner.frames_done == 400 and learner.updates_done > 0
    # 10 s episodes of 0.1 s steps in two envs: 400 frames end 4 episodes, each 100 frames long
    assert sum(s.get("episodes", 0) for s in seen) == 4
    assert all(s["episode_length"] == 100 for s in seen if "episode_length" in s)


def test_several_envs_per_worker_need_a_batch_that_splits_evenly():
    cfg = dataclasses.replace(ALGOS["ppo"], frames_per_batch=101)
    with pytest.raises(ValueError, match="multiple of collector.workers x envs_per_worker = 2"):
        make_learner(source_for("ring", "ppo"), cfg, CollectorConfig(envs_per_worker=2), seed=0)


def test_ppo_init_action_starts_the_policy_at_that_action_and_refuses_one_outside_the_bounds():
    from controllers.errors import ConfigError

    cfg = dataclasses.replace(ALGOS["ppo"], init_policy_scale=0.01, init_action=0.5)
    policy = make_learner(tasks.env_source(ring()), cfg, CollectorConfig(), seed=0).policy()
    for obs in np.random.default_rng(0).uniform(0, 1, (5, 3)).astype(np.float32):
        assert policy.act(obs) == pytest.approx([0.5], abs=0.02)
    with pytest.raises(ConfigError, match=r"algo.init_action: must be strictly inside the action bounds \(-1, 1\)"):
        make_learner(tasks.env_source(ring()), dataclasses.replace(cfg, init_action=1.0), CollectorConfig(), seed=0)
    with pytest.raises(ConfigError, match="algo.init_action: is for continuous actions"):
        make_learner(tasks.env_source(ring("discrete")), cfg, CollectorConfig(), seed=0)


@pytest.mark.parametrize("env_name", ["ring", "ring_multi"])
def test_ppo_final_log_std_collects_each_batch_with_the_scheduled_std_and_never_learns_it(env_name):
    from controllers.errors import ConfigError

    env = RingEnvSchema(name=env_name, num_avs=1 if env_name == "ring" else 3, **SHORT_RING)
    if env_name == "ring":
        source, cfg = tasks.env_source(env), dataclasses.replace(ALGOS["ppo"], init_log_std=-1.0, final_log_std=-2.5)
        scale_key = "scale"
    else:
        source = tasks.env_source(env)
        cfg = MultiAgentPPOConfig(
            name="independent_ppo", frames_per_batch=100, minibatch_size=50, epochs=2, num_cells=[16]
        )
        cfg = dataclasses.replace(cfg, init_log_std=-1.0, final_log_std=-2.5)
        scale_key = ("agents", "scale")
    learner = make_learner(source, cfg, CollectorConfig(), seed=0)
    collected = []
    learn = learner._learn

    def recording(batch):
        collected.append(sorted(set(batch[scale_key].log().flatten().round(decimals=4).tolist())))
        return learn(batch)

    learner._learn = recording
    learner.train(300)
    assert collected == [[-1.0], [-1.5], [-2.0]]  # init + (final - init) * frames done / 300
    assert learner._log_std().flatten().tolist() == pytest.approx([-2.5] * learner._log_std().numel())
    with pytest.raises(ConfigError, match="algo.final_log_std: is for continuous actions"):
        make_learner(tasks.env_source(dataclasses.replace(env, action="discrete")), cfg, CollectorConfig(), seed=0)


def test_ppo_critic_warmup_holds_the_actor_and_trains_the_critic_on_the_first_batches():
    from controllers.errors import ConfigError

    cfg = dataclasses.replace(ALGOS["ppo"], critic_warmup_frames=100)
    learner = make_learner(source_for("cartpole", "ppo"), cfg, CollectorConfig(), seed=0)
    snapshots = []
    learn = learner._learn

    def recording(batch):
        stats = learn(batch)
        snapshots.append(
            (
                [p.detach().clone() for p in learner.actor.parameters()],
                [p.detach().clone() for p in learner.critic.parameters()],
            )
        )
        return stats

    actor_before = [p.detach().clone() for p in learner.actor.parameters()]
    critic_before = [p.detach().clone() for p in learner.critic.parameters()]
    learner._learn = recording
    learner.train(200)
    (actor_1, critic_1), (actor_2, _) = snapshots
    assert all(torch.equal(a, b) for a, b in zip(actor_before, actor_1))  # the first 100 frames: critic only
    assert not all(torch.equal(a, b) for a, b in zip(critic_before, critic_1))
    assert not all(torch.equal(a, b) for a, b in zip(actor_1, actor_2))  # then the policy learns too
    with pytest.raises(ConfigError, match="algo.critic_warmup_frames: must be >= 0"):
        dataclasses.replace(cfg, critic_warmup_frames=-1).validate()


def test_ppo_advantages_are_the_vectorized_gae_and_match_torchrls_loop_over_time():
    learner = make_learner(source_for("cartpole", "ppo"), ALGOS["ppo"], CollectorConfig(), seed=0)
    generator = torch.Generator().manual_seed(0)
    envs, steps = 2, 700  # several episodes per env, ends at random steps
    done = torch.rand(envs, steps, 1, generator=generator) < 0.01
    batch = TensorDict(
        {
            "observation": torch.randn(envs, steps, 4, generator=generator),
            "next": {
                "observation": torch.randn(envs, steps, 4, generator=generator),
                "reward": torch.randn(envs, steps, 1, generator=generator),
                "done": done,
                "terminated": done,
            },
        },
        [envs, steps],
    )
    assert learner.advantage.vectorized is True  # TorchRL's own default (None) runs a Python loop over time
    with torch.no_grad():
        vectorized = learner.advantage(batch.clone())["advantage"]
        learner.advantage.vectorized = False
        loop = learner.advantage(batch.clone())["advantage"]
    assert vectorized.abs().max() > 0.1
    torch.testing.assert_close(vectorized, loop, rtol=1e-4, atol=1e-4)


def test_a_dqn_round_takes_one_step_per_train_every_frames_on_minibatches_of_only_the_losss_keys():
    cfg = dataclasses.replace(ALGOS["dqn"], train_every=5)
    learner = make_learner(source_for("cartpole", "dqn"), cfg, CollectorConfig(), seed=0)
    minibatches = []
    learner.loss.register_forward_pre_hook(lambda _, args: minibatches.append(args[0]))
    learner.train(150)  # three rounds of 50 frames, the first of random actions
    assert len(minibatches) == learner.updates_done == 3 * 50 // 5
    assert all(minibatch.batch_size == torch.Size([16]) for minibatch in minibatches)
    stored = set(learner.buffer.storage[: len(learner.buffer)].keys(include_nested=True, leaves_only=True))
    assert stored - {"index"} == set(learner.loss.in_keys), "the buffer stores what the loss reads (and its index)"
    drawn = torch.stack([minibatch["observation"] for minibatch in minibatches[:10]])
    assert not torch.equal(drawn[0], drawn[1]), "each step of a round has its own minibatch"


@pytest.mark.parametrize("envs", [1, 4])
def test_an_overlapped_worker_collects_each_batch_with_the_weights_from_before_the_last_update(envs):
    cfg = dataclasses.replace(ALGOS["dqn"], frames_per_batch=48, init_random_frames=0, train_every=4)

    def run():
        learner = make_learner(source_for("ring", "dqn"), cfg, CollectorConfig(envs_per_worker=envs, overlap=True), 0)
        learn, seen = learner._learn, []

        def recording(batch):
            seen.append((batch.clone(), copy.deepcopy(learner.actor)))  # the batch, and the weights before it
            return learn(batch)

        learner._learn = recording
        learner.train(5 * 48)
        return learner, seen

    learner, seen = run()
    shape = (1, 48) if envs == 1 else (1, envs, 48 // envs)  # as MultiSyncCollector stacks one worker's batch
    assert [tuple(batch.batch_size) for batch, _ in seen] == [shape] * 5
    for k in range(2, 5):  # batch k came from the weights before the update on batch k - 1
        batch, _ = seen[k]
        replayed = seen[k - 1][1](batch.select("observation").clone())
        assert torch.allclose(replayed["action_value"], batch["action_value"])
        assert not torch.allclose(
            seen[k][1](batch.select("observation").clone())["action_value"], batch["action_value"]
        )
    again, _ = run()
    assert all(torch.equal(a, b) for a, b in zip(learner.loss.parameters(), again.loss.parameters()))


@pytest.mark.parametrize(
    "algo, collector, problem",
    [
        ("ppo", CollectorConfig(overlap=True), "only for the off-policy learners"),
        ("dqn", CollectorConfig(workers=2, overlap=True), "needs collector.workers=1"),
    ],
)
def test_overlap_is_refused_where_it_would_change_what_is_learned(algo, collector, problem):
    with pytest.raises(ValueError, match=f"collector.overlap: {problem}"):
        make_learner(source_for("ring", algo), ALGOS[algo], collector, seed=0)


def test_a_polyak_target_moves_target_tau_of_the_way_to_the_online_network_each_step(tmp_path):
    cfg = dataclasses.replace(ALGOS["dqn"], target_tau=0.1)
    learner = make_learner(source_for("cartpole", "dqn"), cfg, CollectorConfig(), seed=0)
    learner.train(100)
    online, target = learner.loss.value_network_params, learner.loss.target_value_network_params
    before = target.clone()
    learner._q_step(learner.loss(learner.buffer.sample(16))["loss"])
    expected = before.apply(lambda old, new: 0.9 * old + 0.1 * new, online.detach())
    assert all(torch.allclose(a, b) for a, b in zip(expected.values(True, True), target.values(True, True)))
    assert not all(torch.equal(a, b) for a, b in zip(before.values(True, True), target.values(True, True)))
    path = tmp_path / "soft.pt"  # a checkpoint of it saves and reloads
    ckpt.save(path, learner, "dqn", dataclasses.asdict(cfg), tasks.identity(CartPoleSchema()), {})
    reloaded = make_learner(source_for("cartpole", "dqn"), cfg, CollectorConfig(), seed=1)
    reloaded.load_state_dict(ckpt.load(path)["learner"])
    assert all(torch.equal(a, b) for a, b in zip(reloaded.loss.parameters(), learner.loss.parameters()))


def test_egreedy_anneals_as_torchrls_egreedy_module_bit_for_bit():
    from torchrl.data import Categorical
    from torchrl.modules import EGreedyModule

    from marl.exploration import EGreedy

    for eps_init, eps_end, frames in [(1.0, 0.05, 50_000), (0.9, 0.02, 12_345)]:
        ours, torchrls = (
            EGreedy(Categorical(2), eps_init, eps_end, frames),
            EGreedyModule(Categorical(2), eps_init, eps_end, frames),
        )
        for batch in [1000] * 20 + [137, 1, 999, 2500] * 12:  # past the end of the schedule
            ours.step(batch)
            torchrls.step(batch)
            assert ours.eps.item() == torchrls.eps.item()
        assert ours.eps.item() == pytest.approx(eps_end)
    torchrls.load_state_dict(ours.state_dict())  # checkpoints of either load into the other
