"""The ring's action set and training budget in words, from the resolved env config.

A study's table prints these beside a learned row's label, so that the row says what it was
trained on even when a user overrides the action set or the budget on the command line.
"""

from __future__ import annotations

from typing import Any

from sumo_nets.ring.config import speed_offset_range


def _levels(count: int, noun: str, low: float, high: float, unit: str) -> str:
    return f"{count} {noun} {low:+g}..{high:+g} {unit}"


def action_text(env: Any) -> str:
    """What one AV's action is, e.g. "5 speed offsets -1..+1 m/s on the AV's 10 s mean speed"."""
    residual = getattr(env, "residual", "none")  # only the task's schema has it, not RingConfig
    if residual != "none":
        return f"a residual of up to +-{env.residual_gain:g} m/s^2 on {residual}'s acceleration"
    mean = f"the AV's {env.observe_speed_average_s:g} s mean speed"
    if env.action == "continuous":
        text = f"an acceleration in [{-env.max_accel:g}, {env.max_accel:g}] m/s^2"
    elif env.action == "discrete":
        text = _levels(env.discrete_levels, "accelerations", -env.max_accel, env.max_accel, "m/s^2")
    elif env.action == "speed":
        text = f"a speed command in [0, {env.max_speed_command:g}] m/s"
    elif env.action == "speed_offset":
        low, high = speed_offset_range(env)
        text = f"a speed offset in [{low:+g}, {high:+g}] m/s on {mean}"
    elif env.action == "discrete_speed_offset":
        low, high = speed_offset_range(env)
        text = _levels(env.discrete_levels, "speed offsets", low, high, f"m/s on {mean}")
    else:  # catch_up_gain
        text = f"a catch-up gain in [0, {env.max_catch_up_gain:g}] m/s on {mean}"
    if env.offset_catch_up_gain:  # a RingConfig key, unlike residual above
        text += f" + {env.offset_catch_up_gain:g} m/s x the catch-up share"
    return text


def training_text(env: Any, frames: int) -> str:
    """A learned row's budget and action set, e.g. "60k team decisions every 0.5 s, 5 speed offsets ...".

    A frame is one decision of every AV at once (a team decision where there are several)."""
    decision_s = env.action_repeat * env.step_length
    count = f"{frames / 1000:g}k" if frames >= 1000 else f"{frames}"
    team = "team " if env.num_avs > 1 else ""
    return f"{count} {team}decisions every {decision_s:g} s, {action_text(env)}"
