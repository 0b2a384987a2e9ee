import os
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import pytest

# Keep generated networks out of the user's cache and shared across this session's tests.
os.environ.setdefault("TMARL_CACHE", os.path.join(tempfile.gettempdir(), "tmarl-test-cache"))


def _run_cli(module: str, *args: str, cwd: str | Path | None = None) -> subprocess.CompletedProcess:
    """``python -m module args...`` in a fresh process, as a user runs it; output captured."""
    return subprocess.run([sys.executable, "-m", module, *args], capture_output=True, text=True, cwd=cwd, timeout=600)


@pytest.fixture(scope="session")
def run_cli() -> Callable[..., subprocess.CompletedProcess]:
    """Run an entry point as a user would: ``run_cli("experiments.evaluate", "env=ring", ...)``."""
    return _run_cli


@pytest.fixture(scope="session")
def assert_refused_in_one_line() -> Callable[[str, list[str], str, Path], None]:
    """``check(module, overrides, start, run_dir)``: exit 2, one stderr line starting ``start``, no run dir made."""

    def check(module: str, overrides: list[str], start: str, run_dir: Path) -> None:
        result = _run_cli(module, *overrides, f"hydra.run.dir={run_dir}")
        assert result.returncode == 2, result.stderr
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(start), result.stderr
        assert "Traceback" not in result.stderr + result.stdout
        assert not run_dir.exists()

    return check
