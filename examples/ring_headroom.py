"""How much is there to learn above the ring's best constants? Rule policies on the ring protocol.

    .venv/bin/python examples/ring_headroom.py gain --rule 10:0.75 --rule 5:0.5
    .venv/bin/python examples/ring_headroom.py start --rule 30:0.5 --rule 15:2
    .venv/bin/python examples/ring_headroom.py offset --rule 1:0 --rule 0.25:2 --avs 3

Each rule drives the benchmark's protocol (300 s of IDM, then 300 s of control) at every length,
on the selection seeds 1000 and 1001 by default, and prints the mean control-phase return:

- ``gain`` WINDOW:GAIN, one AV: ``env.action=catch_up_gain`` with ``env.observe_speed_average_s``
  = WINDOW, the gain held constant (the benchmark's ``constant_gain`` row is 10:0.75);
- ``start`` SECONDS:EXTRA, one AV: the constant gain 0.75 on a 10 s memory, plus EXTRA m/s on its
  speed command for the first SECONDS of control;
- ``offset`` OFFSET:GAIN, ``--avs`` AVs (1 by default): each commands its own 10 s mean speed
  + OFFSET + GAIN x its catch-up share (with 3 AVs, the ``constant_offset_3`` row is 1:0).

``--action-repeat N`` holds each decision for N SUMO steps, as ``env.action_repeat`` does for the
learners (the benchmark's PPO rows decide every 5 steps, 0.5 s; ppo_offset every 50, 5 s); the return stays the sum over
SUMO steps.

``start`` and ``offset`` drive ``env.action=speed_offset`` and compute the catch-up share from the
gap of the step before, one SUMO step (0.1 s) later than ``catch_up_gain`` reads it.
The last line is a bound: every vehicle at the uniform-flow speed for the whole control phase.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from functools import partial

import numpy as np

from controllers.idm import equilibrium_speed
from experiments.tasks.ring import env_idm_params
from sumo_nets.ring.config import RingConfig
from sumo_nets.ring.env import RingEnv
from sumo_nets.ring.parallel_env import RingParallelEnv

LENGTHS = (220.0, 230.0, 240.0, 250.0, 260.0, 270.0)
OFFSET_RANGE = 4.0  # m/s: wide enough that no rule here is clipped by the action space


def catch_up_share(gap: float, cfg: RingConfig) -> float:
    span = cfg.catch_up_gap_upper - cfg.catch_up_gap_lower
    return min(max((gap - cfg.catch_up_gap_lower) / span, 0.0), 1.0)


def protocol_config(
    length: float, action: str, avs: int = 1, window: float = 10.0, top: float = OFFSET_RANGE, repeat: int = 1
) -> RingConfig:
    """The benchmark's protocol (300 s of IDM, then control), with action ranges of +-``top``."""
    return RingConfig(
        length=length,
        num_avs=avs,
        warmup_s=300.0,
        action=action,
        observe_speed_average_s=window,
        max_speed_offset=top,
        min_speed_offset=-top,
        max_catch_up_gain=top,
        action_repeat=repeat,
    )


def one_av_returns(cfg: RingConfig, seeds: list[int], action_at: Callable[[float, dict], float]) -> list[float]:
    """One episode per seed; ``action_at(t, info)`` is the action after t s of control (info: the step before's)."""
    env, returns = RingEnv(cfg), []
    for seed in seeds:
        env.reset(seed=seed)
        total, t, action, done = 0.0, 0.0, action_at(0.0, {}), False
        while not done:
            _, reward, terminated, truncated, info = env.step(np.array([action], dtype=np.float32))
            # a decision's reward is the mean over its SUMO steps
            total, t = total + reward * cfg.action_repeat, t + cfg.step_length * cfg.action_repeat
            done = terminated or truncated
            action = action_at(t, info)
        returns.append(total)
    env.close()
    return returns


def gain_returns(rule: str, length: float, seeds: list[int], repeat: int) -> list[float]:
    window, gain = (float(x) for x in rule.split(":"))
    cfg = protocol_config(length, "catch_up_gain", window=window, top=max(gain, OFFSET_RANGE), repeat=repeat)
    return one_av_returns(cfg, seeds, lambda t, info: gain)


def start_returns(rule: str, length: float, seeds: list[int], repeat: int) -> list[float]:
    seconds, extra = (float(x) for x in rule.split(":"))
    cfg = protocol_config(length, "speed_offset", repeat=repeat)

    def action_at(t: float, info: dict) -> float:
        share = catch_up_share(info["gap"], cfg) if info else 0.0
        return float(np.clip(0.75 * share + (extra if t < seconds else 0.0), -OFFSET_RANGE, OFFSET_RANGE))

    return one_av_returns(cfg, seeds, action_at)


def offset_returns(rule: str, length: float, seeds: list[int], repeat: int, avs: int) -> list[float]:
    base, gain = (float(x) for x in rule.split(":"))
    cfg = protocol_config(length, "speed_offset", avs=avs, repeat=repeat)
    env, returns = RingParallelEnv(cfg), []
    for seed in seeds:
        env.reset(seed=seed)
        total, actions = 0.0, {agent: np.array([base], dtype=np.float32) for agent in env.agents}
        while env.agents:
            _, rewards, _, _, infos = env.step(actions)
            # the team reward, the same for every AV, a decision's the mean over its SUMO steps
            total += float(np.mean(list(rewards.values()))) * cfg.action_repeat
            actions = {
                agent: np.array([base + gain * catch_up_share(infos[agent]["gap"], cfg)], dtype=np.float32)
                for agent in env.agents
            }
        returns.append(total)
    env.close()
    return returns


def uniform_flow_bound(length: float) -> float:
    cfg = RingConfig(length=length)
    speed = equilibrium_speed(length / cfg.num_vehicles - cfg.human.length, env_idm_params(cfg))
    return speed * cfg.horizon_s / cfg.step_length


def main() -> None:
    families = {"gain": gain_returns, "start": start_returns, "offset": offset_returns}
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("family", choices=sorted(families))
    parser.add_argument("--rule", action="append", required=True, help="two numbers A:B, as the family reads them")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1000, 1001])
    parser.add_argument("--lengths", type=float, nargs="+", default=list(LENGTHS))
    parser.add_argument("--avs", type=int, default=1, help="offset only: how many AVs")
    parser.add_argument("--action-repeat", type=int, default=1, help="SUMO steps (0.1 s) per decision")
    args = parser.parse_args()
    if args.action_repeat < 1:
        parser.error(f"--action-repeat: at least 1 SUMO step, got {args.action_repeat}")
    for rule in args.rule:
        try:
            _, _ = (float(x) for x in rule.split(":"))
        except ValueError:
            parser.error(f"--rule: two numbers A:B, got {rule!r}")
    what = f"{args.family} rule" + (f", {args.avs} AV{'s' * (args.avs > 1)}" if args.family == "offset" else "")
    if args.action_repeat > 1:
        what += f", a decision every {args.action_repeat} SUMO steps"
    print(f"| {what} | " + " | ".join(f"{L:g} m" for L in args.lengths) + " | mean | wall |")
    print("|---" * (len(args.lengths) + 3) + "|")
    for rule in args.rule:
        started = time.perf_counter()
        returns = families[args.family]
        if args.family == "offset":
            returns = partial(offset_returns, avs=args.avs)
        per_length = [float(np.mean(returns(rule, L, args.seeds, args.action_repeat))) for L in args.lengths]
        cells = " | ".join(f"{v:,.0f}" for v in per_length)
        print(f"| {rule} | {cells} | {np.mean(per_length):,.0f} | {time.perf_counter() - started:.0f} s |", flush=True)
    bound = [uniform_flow_bound(L) for L in args.lengths]
    cells = " | ".join(f"{v:,.0f}" for v in bound)
    print(f"| uniform flow throughout (a bound) | {cells} | {np.mean(bound):,.0f} | |")


if __name__ == "__main__":
    main()
