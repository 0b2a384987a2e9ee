"""The one reset option the robot envs take: ``options={"start": ...}``."""

from __future__ import annotations

from typing import Any


def start_option(options: dict | None) -> Any:
    """``options["start"]`` (None when absent); ValueError on any other key."""
    rest = dict(options or {})
    start = rest.pop("start", None)
    if rest:
        raise ValueError(f"options: unknown key(s) {', '.join(map(repr, rest))}; allowed is 'start'")
    return start
