"""The vocabulary of the warehouse grid: cell kinds, their map characters, and the four moves."""

from __future__ import annotations

SHELF, AISLE, GOAL = 0, 1, 2  # cell kinds, as stored in ``GridMap.cells``
KIND_NAMES = ("shelf", "aisle", "goal")  # indexed by kind: ``info["kind"]`` is the index (info holds numbers)
SYMBOLS = {"#": SHELF, ".": AISLE, "G": GOAL}  # map character -> kind
CHARS = {kind: char for char, kind in SYMBOLS.items()}  # kind -> map character
ALLOWED = "'#' shelf, '.' aisle, 'G' goal"  # for error messages

# Seed 001: action 0 up, 1 right, 2 down, 3 left; a move is a (row, col) offset, row 0 at the top.
ACTIONS = ("up", "right", "down", "left")
MOVES = ((-1, 0), (0, 1), (1, 0), (0, -1))

Cell = tuple[int, int]  # (row, col)
