"""Warehouse layouts: the text map format, its parser and validation, the default layout of seed 001.

A map is text, one line per grid row (row 0 at the top) and one character per cell:
``#`` a shelf (terminal, -100), ``.`` a free aisle cell (-1), ``G`` the packaging area (the goal,
terminal, +100). Exactly one goal; every aisle cell must reach it through aisle cells.

The default layout (``DEFAULT_MAP``, 26 x 26, goal (0, 13)) stands in for seed 001's Fig. 1, which
the text does not give. It is designed, not copied, as a warehouse is laid out:

- row 0 is the wall behind the packaging area, shelved except the goal (0, 13);
- row 1 is the front aisle, row 13 the main cross aisle, row 24 the back aisle; column 13 is the
  main aisle joining them to the goal; the outer columns 0 and 25 and row 25 are wall racks;
- between them stand two blocks of 2-deep racks (rows 2-12 and 14-23) with 1-wide pick aisles in
  columns 1, 4, 7, 10, 16, 19 and 22 that run from one cross aisle through to the next (column 13,
  the main aisle, is one of them).

So there are loops round every rack block: most cells have two or more ways to the goal, one of
them the shortest, and a learner must find which (on a map without loops every way that does not
double back is the shortest). 240 of the 676 cells are aisles; the longest shortest path is 36
moves, from (24, 1); seed 001's example starts (13, 15) and (24, 15) are 15 and 26 moves from
the goal.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from operator import index as as_index
from pathlib import Path

import numpy as np

from controllers.errors import ConfigError
from robots.warehouse.bfs import goal_distances
from robots.warehouse.cells import AISLE, ALLOWED, CHARS, GOAL, KIND_NAMES, SHELF, SYMBOLS, Cell

DEFAULT_ROWS = DEFAULT_COLS = 26
DEFAULT_GOAL = (0, 13)

_RACKS = "#.##.##.##.##.##.##.##.###"
_AISLE = "#........................#"
DEFAULT_MAP = "\n".join(
    ["#############G############", _AISLE] + [_RACKS] * 11 + [_AISLE] + [_RACKS] * 10 + [_AISLE, "#" * 26]
)


@dataclass(frozen=True, eq=False)
class GridMap:
    """A validated layout: ``cells`` is a read-only (rows, cols) int8 grid of SHELF, AISLE and GOAL.

    Constructing one checks the grid (ConfigError with key ``map``); ``goal`` is its one goal cell
    and ``distances`` the BFS moves from every cell to the goal (-1 on shelves).
    """

    cells: np.ndarray
    goal: Cell = field(init=False)
    distances: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        cells = np.asarray(self.cells)
        if cells.ndim != 2 or cells.size == 0 or not np.issubdtype(cells.dtype, np.integer):
            raise ConfigError("map", f"must be a non-empty 2-D grid of integer cell kinds, got shape {cells.shape}")
        known = np.isin(cells, (SHELF, AISLE, GOAL))
        if not known.all():
            row, col = (int(v) for v in np.argwhere(~known)[0])
            kinds = ", ".join(f"{k} {name}" for k, name in enumerate(KIND_NAMES))
            raise ConfigError("map", f"cell ({row}, {col}) has kind {cells[row, col]}; allowed are {kinds}")
        cells = cells.astype(np.int8)
        cells.setflags(write=False)
        goals = [(int(r), int(c)) for r, c in np.argwhere(cells == GOAL)]
        if not goals:
            raise ConfigError("map", "has no goal cell 'G'; exactly one is needed")
        if len(goals) > 1:
            where = ", ".join(map(str, goals[:4])) + (", ..." if len(goals) > 4 else "")
            raise ConfigError("map", f"has {len(goals)} goal cells 'G', at {where}; exactly one is allowed")
        if not (cells == AISLE).any():
            raise ConfigError("map", "has no free aisle cell '.'; at least one is needed")
        distances = goal_distances(cells != SHELF, goals[0])
        distances.setflags(write=False)
        cut_off = np.argwhere((cells == AISLE) & (distances < 0))
        if len(cut_off):
            row, col = (int(v) for v in cut_off[0])
            raise ConfigError(
                "map",
                f"free cell ({row}, {col}) cannot reach the goal {goals[0]} through free cells "
                f"({len(cut_off)} such cells); every aisle cell must connect to the goal",
            )
        object.__setattr__(self, "cells", cells)
        object.__setattr__(self, "goal", goals[0])
        object.__setattr__(self, "distances", distances)

    @property
    def rows(self) -> int:
        return int(self.cells.shape[0])

    @property
    def cols(self) -> int:
        return int(self.cells.shape[1])

    @property
    def n_states(self) -> int:
        """Cells in the grid: the size of the observation space."""
        return self.cells.size

    def index(self, cell: Cell) -> int:
        """The state number of ``cell``: ``row * cols + col``."""
        return cell[0] * self.cols + cell[1]

    def cell_at(self, state: int) -> Cell:
        """The (row, col) of state number ``state``."""
        row, col = divmod(int(state), self.cols)
        return row, col

    def in_bounds(self, cell: Cell) -> bool:
        return 0 <= cell[0] < self.rows and 0 <= cell[1] < self.cols

    def kind(self, cell: Cell) -> int:
        """SHELF, AISLE or GOAL."""
        return int(self.cells[cell])

    def require_cell(self, cell: Sequence[int], key: str, *, allow_goal: bool = False) -> Cell:
        """``cell`` as a (row, col) tuple if it is an aisle cell (or the goal, if allowed); else ConfigError(key)."""
        wanted = "a free aisle cell '.'" + (" or the goal" if allow_goal else "")
        try:
            if isinstance(cell, str | bytes) or len(cell) != 2 or any(isinstance(v, bool) for v in cell):
                raise TypeError
            row, col = as_index(cell[0]), as_index(cell[1])
        except TypeError:
            raise ConfigError(key, f"must be a (row, col) pair of integers naming {wanted}, got {cell!r}") from None
        if not self.in_bounds((row, col)):
            raise ConfigError(
                key,
                f"must be a cell of the {self.rows} x {self.cols} grid (row in [0, {self.rows - 1}], "
                f"col in [0, {self.cols - 1}]), got ({row}, {col})",
            )
        kind = self.kind((row, col))
        if kind == SHELF or (kind == GOAL and not allow_goal):
            what = "a shelf" if kind == SHELF else "the goal"
            raise ConfigError(key, f"({row}, {col}) is {what}; must be {wanted}")
        return row, col

    def to_text(self) -> str:
        """The map text this grid parses from (no trailing newline)."""
        return render_ascii(self)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, GridMap) and np.array_equal(self.cells, other.cells)

    def __hash__(self) -> int:
        return hash((self.cells.shape, self.cells.tobytes()))

    def __repr__(self) -> str:
        return f"GridMap({self.rows} x {self.cols}, goal={self.goal}, {int((self.cells == AISLE).sum())} free cells)"


def map_text(value: str) -> str:
    """A map given as its text, or as the path of a text file holding it (one line per row)."""
    if not isinstance(value, str) or "\n" in value:
        return value  # parse_map says what is wrong with a non-text map
    path = Path(value).expanduser()
    if path.is_file():
        return path.read_text()
    if value.strip() and set(value.strip()) <= set(SYMBOLS):
        return value  # a map of one row
    raise ConfigError("map", f"no map file at {value!r}: give the layout's text, or the path of a text file")


def parse_map(text: str, rows: int = DEFAULT_ROWS, cols: int = DEFAULT_COLS) -> GridMap:
    """Parse a text map (see the module doc) that must be ``rows`` x ``cols``; ConfigError with key ``map``.

    Blank lines around the map and spaces around each line are ignored.
    """
    if not isinstance(text, str):
        raise ConfigError("map", f"must be the layout as text, one line per row ({ALLOWED}), got {type(text).__name__}")
    lines = [line.strip() for line in text.strip().splitlines()]
    if not lines:
        raise ConfigError("map", f"is empty; needs {rows} rows of {cols} cells ({ALLOWED})")
    lengths = {len(line) for line in lines}
    if len(lengths) == 1 and (len(lines), len(lines[0])) != (rows, cols):
        raise ConfigError("map", f"is {len(lines)} x {len(lines[0])} cells, needs {rows} x {cols} (rows x cols)")
    for row, line in enumerate(lines):
        if len(line) != cols:
            raise ConfigError("map", f"row {row} has {len(line)} cells, every row needs {cols}")
    if len(lines) != rows:
        raise ConfigError("map", f"has {len(lines)} rows, needs {rows}")
    for row, line in enumerate(lines):
        for col, char in enumerate(line):
            if char not in SYMBOLS:
                raise ConfigError("map", f"row {row}, column {col} has {char!r}; allowed are {ALLOWED}")
    return GridMap(np.array([[SYMBOLS[char] for char in line] for line in lines], dtype=np.int8))


def default_map() -> GridMap:
    """The default 26 x 26 layout, parsed."""
    return parse_map(DEFAULT_MAP)


def free_cells(grid: GridMap) -> list[Cell]:
    """Every aisle cell (the possible starts), row by row."""
    return [(int(r), int(c)) for r, c in np.argwhere(grid.cells == AISLE)]


def independent_loops(grid: GridMap) -> int:
    """How many independent loops the aisle network has (its cycle rank): 0 for a tree."""
    open_cells = grid.cells != SHELF
    edges = int((open_cells[1:] & open_cells[:-1]).sum() + (open_cells[:, 1:] & open_cells[:, :-1]).sum())
    return edges - int(open_cells.sum()) + 1  # the open cells form one connected network (checked on parsing)


def render_ascii(grid: GridMap, path: Iterable[Sequence[int]] | None = None, agent: Sequence[int] | None = None) -> str:
    """The map as text (no trailing newline), with ``path`` drawn on it and the ``agent``'s cell marked.

    Path cells are ``*``, its first cell ``S``; the goal stays ``G``. The agent is ``A``.
    """
    chars = [[CHARS[int(kind)] for kind in row] for row in grid.cells]
    marks = [("path", tuple(cell), "*") for cell in (path or ())]
    if marks:
        marks[0] = ("path", marks[0][1], "S")
    if agent is not None:
        marks.append(("agent", tuple(agent), "A"))
    for key, cell, mark in marks:
        if len(cell) != 2 or not grid.in_bounds(cell):
            raise ValueError(f"{key}: cell {cell} is outside the {grid.rows} x {grid.cols} grid")
        if grid.kind(cell) != GOAL:
            chars[cell[0]][cell[1]] = mark
    return "\n".join("".join(row) for row in chars)
