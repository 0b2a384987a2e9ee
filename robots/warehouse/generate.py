"""Random warehouse layouts in the style of the default one, for checks on a layout nobody tuned."""

from __future__ import annotations

from operator import index as as_index

import numpy as np

from controllers.errors import ConfigError
from robots.warehouse.cells import AISLE, CHARS, GOAL, SHELF
from robots.warehouse.layout import DEFAULT_COLS, DEFAULT_ROWS, parse_map


def _integer(key: str, value: object, low: int, high: int | None = None) -> int:
    try:
        if isinstance(value, bool):
            raise TypeError
        number = as_index(value)
    except TypeError:
        number = None
    if number is None or number < low or (high is not None and number > high):
        span = f"in [{low}, {high}]" if high is not None else f">= {low}"
        raise ConfigError(key, f"must be an integer {span}, got {value!r}")
    return number


def generate_layout(
    rng: np.random.Generator | int | None = None,
    rows: int = DEFAULT_ROWS,
    cols: int = DEFAULT_COLS,
    *,
    goal_col: int | None = None,
    loop_prob: float = 0.5,
) -> str:
    """A random valid warehouse map (text, no trailing newline) of ``rows`` x ``cols`` cells.

    Walls of shelves all round; the goal on the top row at ``goal_col`` (random if None) with a
    main aisle below it down the grid; a front aisle in row 1 and cross aisles at random depths
    (3 to 8 rows apart); from each of these, 1-wide pick aisles of random depth hang down
    between racks 2 or 3 cells thick, and now and then a bulk block has no pick aisle at all.
    Each pick aisle runs through to the next cross aisle, closing a loop round its racks, with
    probability ``loop_prob`` (0.5); otherwise it is a dead end. ``loop_prob=0`` gives a tree.
    """
    rng = np.random.default_rng(rng)
    rows = _integer("rows", rows, 6)
    cols = _integer("cols", cols, 7)
    spine = int(rng.integers(2, cols - 2)) if goal_col is None else _integer("goal_col", goal_col, 2, cols - 3)
    if not 0.0 <= loop_prob <= 1.0:
        raise ConfigError("loop_prob", f"must be a probability in [0, 1], got {loop_prob!r}")

    cells = np.full((rows, cols), SHELF, dtype=np.int8)
    cells[0, spine] = GOAL
    aisle_rows = [1]
    while aisle_rows[-1] + (gap := int(rng.integers(4, 10))) <= rows - 2:
        aisle_rows.append(aisle_rows[-1] + gap)
    spans = []
    for row in aisle_rows:
        left, right = int(rng.integers(1, 3)), cols - 2 - int(rng.integers(0, 2))
        cells[row, left : right + 1] = AISLE
        spans.append((left, right))
    cells[1 : aisle_rows[-1] + 1, spine] = AISLE
    if rng.random() < 0.5:
        cells[aisle_rows[-1] : rows - 1, spine] = AISLE  # the main aisle runs on to the back wall

    for i, (row, (left, right)) in enumerate(zip(aisle_rows, spans)):
        through = i + 1 < len(aisle_rows)
        # Keep one rack row between a pick aisle's end and the next cross aisle, so it stays a dead end.
        bottom = aisle_rows[i + 1] - 2 if through else rows - 2
        if bottom <= row:
            continue
        col = left + int(rng.integers(0, 2))
        while col <= right:
            if abs(col - spine) <= 1:  # no aisle alongside the main aisle: it would merge into a wide one
                col = spine + 2
                continue
            if rng.random() >= 0.15:
                end = int(rng.integers(max(row + 1, bottom - 2), bottom + 1))
                if through and rng.random() < loop_prob:
                    end = aisle_rows[i + 1] - 1
                cells[row + 1 : end + 1, col] = AISLE
            col += 3 if rng.random() < 0.75 else 4
    text = "\n".join("".join(CHARS[int(kind)] for kind in line) for line in cells)
    parse_map(text, rows, cols)  # the construction guarantees this; a bug here should not leave the generator
    return text
