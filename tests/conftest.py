import os
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import pytest

# Keep generated networks out of the user's cache and shared across this session's tests.
os.environ.setdefault("TMARL_CACHE", os.path.join(tempfile.gettempdir(), "tmarl-test-cache"))


def _run_cli(
    module: str, *args: str, cwd: str | Path | None = None, timeout_s: float = 600
) -> subprocess.CompletedProcess:
    """``python -m module args...`` in a fresh process, as a user runs it; output captured."""
    command = [sys.executable, "-m", module, *args]
    return subprocess.run(command, capture_output=True, text=True, cwd=cwd, timeout=timeout_s)


@pytest.fixture(scope="session")
def run_cli() -> Callable[..., subprocess.CompletedProcess]:
    """Run an entry point as a user would: ``run_cli("experiments.evaluate", "env=ring", ...)``."""
    return _run_cli


def _refusal(module: str, args: list[str]) -> str | None:
    """The one line ``python -m module args`` is refused with, worked out in this process exactly as the
    entry point does before Hydra starts (``experiments.cli.refusal``): no process start per case."""
    import importlib

    from experiments import cli, configs, schema

    schema.register(*configs.schemas())
    entry = importlib.import_module(module)
    problem = cli.refusal(module.rsplit(".", 1)[1], entry.check, args)
    return None if problem is None else f"error: {problem}"


@pytest.fixture(scope="session")
def assert_refused_in_one_line() -> Callable[[str, list[str], str, Path], None]:
    """``check(module, overrides, start, run_dir)``: refused in one line starting ``start``, no run dir made.

    In this process (the entry point's own pre-check); ``tests/test_cli.py`` runs the real command line
    for a few of them, exit status and stderr included."""

    def check(module: str, overrides: list[str], start: str, run_dir: Path) -> None:
        problem = _refusal(module, [*overrides, f"hydra.run.dir={run_dir}"])
        assert problem is not None and "\n" not in problem and problem.startswith(start), problem
        assert not run_dir.exists()

    return check
