"""What did a ring policy on speed offsets learn? Its offset against the AV's gap.

    .venv/bin/python examples/ring_policy_map.py RUN/checkpoints/last.pt

Prints the checkpoint's greedy speed offset (m/s) at gaps of 3-30 m, at ring lengths 220, 245 and
270 m and AV speeds 2 and 4 m/s (its leader at the same speed, its mean speed equal to its speed),
and beside it the catch-up rule 0:0.75 of ``examples/ring_headroom.py offset``: 0.75 m/s x PI's
catch-up share of the gap (with ``env.offset_catch_up_gain`` the offset printed is the policy's
residual plus the rule it rides on). For a one-AV checkpoint trained with ``env.action=speed_offset``,
``env.observe_density=true`` and ``env.observe_speed_average_s`` set, as the benchmark's
``ppo_offset`` row is.
"""

from __future__ import annotations

import argparse

import numpy as np

from controllers.errors import ConfigError
from experiments import configs, learned
from experiments import tasks as registry
from marl import LearnedPolicy
from sumo_nets.ring.config import RingConfig
from sumo_nets.ring.simulation import RingState
from sumo_nets.ring.task import observe

GAPS = (3.0, 5.0, 7.0, 10.0, 15.0, 20.0, 30.0)  # m
LENGTHS = (220.0, 245.0, 270.0)  # m
SPEEDS = (2.0, 4.0)  # m/s
RULE_GAIN = 0.75  # m/s: the benchmark's constant catch-up gain


def load(path: str) -> tuple[LearnedPolicy, RingConfig]:
    payload = learned.read(path)
    schema = registry.get(learned.trained_env_name(payload), key="checkpoint").schema
    task, env_cfg = configs.env_config(learned.checkpoint_env(payload, schema, []))
    if env_cfg.name != "ring" or env_cfg.action != "speed_offset":
        raise ConfigError("checkpoint", f"needs a one-AV env=ring checkpoint on env.action=speed_offset ({path})")
    if not env_cfg.observe_density or not env_cfg.observe_speed_average_s or env_cfg.observe_time:
        raise ConfigError(
            "checkpoint", "needs observations [speed, leader speed - speed, gap, density, mean speed] (ppo_offset's)"
        )
    policy = learned.learner_from_checkpoint(payload, task.env_source(env_cfg)).policy()
    return policy, task.ring_config(env_cfg)


def observation(cfg: RingConfig, speed: float, gap: float, length: float) -> np.ndarray:
    """The env's own observation (``sumo_nets.ring.task.observe``) of slot 0, its leader in slot 1 at its speed."""
    two = np.array([speed, speed])
    state = RingState(
        time=0.0,
        positions=np.zeros(2),
        speeds=two,
        gaps=np.array([gap, gap]),
        accels=np.zeros(2),
        collisions=0,
        controlled=True,
    )
    return observe(state, [0], [1], cfg, [length], speed_averages=np.array([speed]))


def catch_up_share(cfg: RingConfig, gap: float) -> float:
    span = cfg.catch_up_gap_upper - cfg.catch_up_gap_lower
    return min(max((gap - cfg.catch_up_gap_lower) / span, 0.0), 1.0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("checkpoint")
    args = parser.parse_args()
    try:
        policy, cfg = load(args.checkpoint)
    except ConfigError as error:
        raise SystemExit(f"error: {error}") from None
    header = " ".join(f"{gap:>6g}" for gap in GAPS)
    print(f"speed offset, m/s, at the AV's gap (m): {header}")
    for length in LENGTHS:
        for speed in SPEEDS:
            # with env.offset_catch_up_gain the action is a residual: add the rule's part it rides on
            offsets = [
                float(np.ravel(policy.act(observation(cfg, speed, gap, length)))[0])
                + cfg.offset_catch_up_gain * catch_up_share(cfg, gap)
                for gap in GAPS
            ]
            print(f"  {length:g} m, speed {speed:g} m/s:{'':16}" + " ".join(f"{o:+6.2f}" for o in offsets))
    rule = " ".join(f"{RULE_GAIN * catch_up_share(cfg, gap):+6.2f}" for gap in GAPS)
    print(f"  the catch-up rule 0:0.75:{'':17}{rule}")


if __name__ == "__main__":
    main()
