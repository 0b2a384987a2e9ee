"""Whether a finished training run counts as trained with the wanted settings (a rerun reuses it)."""

import pytest
from hydra import compose, initialize_config_module
from omegaconf import OmegaConf

from experiments import configs, schema, subprocess_train

OVERRIDES = ["algo=ppo", "env=cartpole", "frames=100", "seed=0"]


@pytest.fixture
def saved_before_a_key_existed(tmp_path):
    """A run folder whose saved config lacks algo.critic_warmup_frames, as one trained before it was added."""
    schema.register(*configs.schemas())
    with initialize_config_module("experiments.conf", version_base="1.3"):
        saved = OmegaConf.to_container(compose("train", overrides=OVERRIDES))
        del saved["algo"]["critic_warmup_frames"]
        (tmp_path / ".hydra").mkdir()
        OmegaConf.save(OmegaConf.create(saved), tmp_path / ".hydra" / "config.yaml")
        OmegaConf.save(OmegaConf.create(OVERRIDES), tmp_path / ".hydra" / "overrides.yaml")
        yield tmp_path


def test_a_key_added_after_the_run_matches_at_its_default_only(saved_before_a_key_existed):
    run = saved_before_a_key_existed
    assert subprocess_train.settings_that_differ(run, OVERRIDES) == []
    assert subprocess_train.settings_that_differ(run, [*OVERRIDES, "algo.critic_warmup_frames=960"]) == [
        "algo.critic_warmup_frames: 0 -> 960"
    ]
    assert subprocess_train.settings_that_differ(run, ["algo=ppo", "env=cartpole", "frames=200", "seed=0"]) == [
        "frames: 100 -> 200"
    ]


def test_a_run_whose_overrides_no_longer_compose_differs_on_the_added_key(saved_before_a_key_existed):
    run = saved_before_a_key_existed
    OmegaConf.save(OmegaConf.create([*OVERRIDES, "algo.a_key_since_removed=1"]), run / ".hydra" / "overrides.yaml")
    assert subprocess_train.settings_that_differ(run, OVERRIDES) == ["algo.critic_warmup_frames: None -> 0"]
