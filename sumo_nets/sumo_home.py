"""Locate the SUMO command-line tools that ship with the eclipse-sumo wheel.

libsumo needs no binary, but building networks needs ``netconvert``, which only the
eclipse-sumo package provides. ``import sumo`` also points SUMO_HOME at that package.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path


def sumo_binary(name: str) -> Path:
    """Return the path of a SUMO tool such as ``netconvert``; raise if it is missing."""
    try:
        import sumo  # noqa: F401  (sets SUMO_HOME as a side effect)

        candidate = Path(sumo.SUMO_HOME) / "bin" / name
        if candidate.exists():
            return candidate
    except ImportError:
        pass
    found = shutil.which(name, path=os.path.join(os.environ.get("SUMO_HOME", ""), "bin"))
    if found is None:
        raise RuntimeError(f"SUMO tool '{name}' not found: install the eclipse-sumo package")
    return Path(found)


def cache_dir() -> Path:
    """Where generated networks live: $TMARL_CACHE, else $XDG_CACHE_HOME/tmarl, else ~/.cache/tmarl."""
    root = os.environ.get("TMARL_CACHE")
    if root:
        return Path(root)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return Path(xdg) / "tmarl" if xdg else Path.home() / ".cache" / "tmarl"
