"""env.eval_lengths: an evaluation (training's curve, best.pt, evaluate) that stands for several ring lengths."""

from dataclasses import replace

import pytest

from controllers import IDMController, PerAgent
from controllers.errors import ConfigError
from experiments import tasks
from experiments.schema import ProtocolSchema
from experiments.tasks.ring import RingEnvSchema

SHORT = ProtocolSchema(override_s=20.0, control_s=20.0, window_s=10.0)


@pytest.mark.parametrize("name,avs", [("ring", 1), ("ring_multi", 3)])
def test_every_seed_is_scored_at_every_length_and_averaged(name, avs):
    env = RingEnvSchema(name=name, num_avs=avs)
    task = tasks.task_of(env)
    policy = IDMController() if avs == 1 else PerAgent(IDMController)
    per_length = [task.score(replace(env, length=length), policy, [0, 1], SHORT)[0] for length in (220.0, 270.0)]
    both, trajectory = task.score(replace(env, eval_lengths=[220.0, 270.0]), policy, [0, 1], SHORT)
    assert both["return"] == pytest.approx((per_length[0]["return"] + per_length[1]["return"]) / 2)
    assert both["mean_speed"] == pytest.approx((per_length[0]["mean_speed"] + per_length[1]["mean_speed"]) / 2)
    assert per_length[0]["return"] != pytest.approx(per_length[1]["return"])
    assert both["seeds"] == 2 and both["eval_lengths"] == [220.0, 270.0] and trajectory.length == 270.0


@pytest.mark.parametrize(
    "lengths,problem",
    [([], "needs at least one ring length"), ([230.0, 100.0], "100 m: 100.0 m is too short for 22 vehicles")],
)
def test_bad_eval_lengths_are_refused_naming_the_key(lengths, problem):
    env = RingEnvSchema(eval_lengths=lengths)
    with pytest.raises(ConfigError, match=problem) as refused:
        tasks.task_of(env).check(env)
    assert refused.value.key == "eval_lengths"


def test_training_refuses_them_in_one_line(assert_refused_in_one_line, tmp_path):
    assert_refused_in_one_line(
        "experiments.train", ["env=ring", "env.eval_lengths=[120]"], "error: env.eval_lengths: 120 m:", tmp_path / "run"
    )
