"""A launched run's process group goes with the process that launched it (experiments.subprocess_train)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

# the launcher: experiments.cli's SIGTERM handling, then a run that starts a grandchild and waits on it
LAUNCHER = """
import sys
from experiments.cli import exit_on_sigterm
from experiments.subprocess_train import run_as_group
exit_on_sigterm()
grandchild = "import subprocess, sys; p = subprocess.Popen(['sleep', '300']); print(p.pid, flush=True); p.wait()"
with open(sys.argv[1], "w") as log:
    run_as_group([sys.executable, "-c", grandchild], log)
"""


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"  # a zombie has exited; only its parent has yet to reap it


def wait_for(condition, timeout_s: float = 20.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize("stop", [signal.SIGTERM, signal.SIGINT])
def test_a_stopped_launcher_takes_its_runs_grandchildren_with_it(tmp_path, stop):
    """SIGTERM kills the run's group; Ctrl-C is passed on to it (a run saves its checkpoint on it)."""
    log = tmp_path / "run.log"
    launcher = subprocess.Popen([sys.executable, "-c", LAUNCHER, str(log)])
    try:
        assert wait_for(lambda: log.exists() and log.read_text().strip() != ""), "the run never started"
        grandchild = int(log.read_text().split()[0])
        assert alive(grandchild)
        launcher.send_signal(stop)
        assert launcher.wait(timeout=20) != 0
        assert wait_for(lambda: not alive(grandchild)), "the run's grandchild outlived its launcher"
    finally:
        launcher.kill()
        if log.exists() and log.read_text().strip():
            pid = int(log.read_text().split()[0])
            if alive(pid):
                os.kill(pid, signal.SIGKILL)
