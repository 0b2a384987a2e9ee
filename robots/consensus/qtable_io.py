"""The seed's "Q-table saved to a file and reused": learnt by one robot, transferred to several.

The file is a NumPy ``.npz`` holding ``q`` (float64, (4⁸, 6) by default) and the action
vocabulary it was learnt with (``turn_degrees``), so a table for other turns is refused on
load. This is separate from the project learner's checkpoints (``marl.checkpoint``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from controllers.errors import ConfigError
from robots.consensus.turns import NUM_ACTIONS, NUM_STATES, TURN_DEGREES

DEFAULT_SHAPE = (NUM_STATES, NUM_ACTIONS)


def _check(q: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    if q.shape != tuple(shape):
        raise ConfigError("q_table", f"must have shape {tuple(shape)}, got {q.shape}")
    if not np.all(np.isfinite(q)):
        raise ConfigError("q_table", "holds non-finite values")
    return q


def save_q_table(path: str | Path, q: np.ndarray, shape: tuple[int, ...] = DEFAULT_SHAPE) -> Path:
    """Write ``q`` to ``path`` (``.npz`` is appended when missing); returns the path written."""
    q = _check(np.asarray(q, dtype=np.float64), shape)
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_name(path.name + ".npz")
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, q=q, turn_degrees=np.asarray(TURN_DEGREES))
    return path


def load_q_table(path: str | Path, shape: tuple[int, ...] = DEFAULT_SHAPE) -> np.ndarray:
    """Read a table written by ``save_q_table``; ``ConfigError`` (a ValueError) on a wrong shape or turn set."""
    with np.load(Path(path)) as data:
        if "q" not in data:
            raise ConfigError("q_table", f"{path} holds no 'q' array")
        q = np.array(data["q"], dtype=np.float64)
        turns = tuple(float(t) for t in data["turn_degrees"]) if "turn_degrees" in data else TURN_DEGREES
    if turns != TURN_DEGREES:
        raise ConfigError("q_table", f"{path} was learnt with turns {turns}, not {TURN_DEGREES}")
    return _check(q, shape)


def transfer(q: np.ndarray, n_robots: int) -> list[np.ndarray]:
    """One independent copy of ``q`` per robot, so each may fine-tune its own without touching the others."""
    if isinstance(n_robots, bool) or not isinstance(n_robots, int) or n_robots < 1:
        raise ConfigError("n_robots", f"must be an integer >= 1, got {n_robots!r}")
    q = np.asarray(q, dtype=np.float64)
    return [q.copy() for _ in range(n_robots)]
