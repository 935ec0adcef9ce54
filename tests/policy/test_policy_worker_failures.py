"""A worker that crashes, dies by a signal or breaks the protocol still yields a recorded outcome."""

from __future__ import annotations

from pathlib import Path

import pytest

from nesycr.policy import Limits, PolicyStatus, run_policy
from nesycr.policy import sandbox as sandbox_module
from tests.policy.policy_fake_api import FakeApi, child_processes

LIMITS = Limits(cpu_seconds=2, wall_seconds=10, memory_mb=64)

CRASHING = "import sys\nsys.stderr.write('worker bug: no start message handler\\n')\nsys.exit(5)\n"
SIGNALLED = "import os, signal\nos.kill(os.getpid(), signal.SIGSEGV)\n"
GARBAGE = "import os\nos.write(1, b'\\x00\\x00\\x00\\x05hello')\nimport time\ntime.sleep(30)\n"
OVERSIZED = "import os\nos.write(1, b'\\x7f\\x00\\x00\\x00')\nimport time\ntime.sleep(30)\n"
SILENT = "import time\ntime.sleep(30)\n"


@pytest.mark.parametrize(
    ("worker", "status", "says"),
    [
        (CRASHING, PolicyStatus.ERROR, "exited with status 5 before reporting: worker bug"),
        (SIGNALLED, PolicyStatus.KILLED, "killed by SIGSEGV"),
        (GARBAGE, PolicyStatus.KILLED, "broke the protocol: a message that is not UTF-8 JSON"),
        (OVERSIZED, PolicyStatus.KILLED, "broke the protocol: a message of 2130706432 bytes"),
    ],
)
def test_broken_worker_is_recorded(
    worker: str, status: PolicyStatus, says: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    script = tmp_path / "broken_worker.py"
    script.write_text(worker)
    monkeypatch.setattr(sandbox_module, "WORKER", script)
    outcome = run_policy("get_obj_names()", FakeApi().mapping(), LIMITS)
    assert outcome.status is status
    assert says in outcome.message
    assert child_processes() == []


def test_silent_worker_hits_the_wall_clock(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    script = tmp_path / "silent_worker.py"
    script.write_text(SILENT)
    monkeypatch.setattr(sandbox_module, "WORKER", script)
    outcome = run_policy("get_obj_names()", FakeApi().mapping(), Limits(wall_seconds=0.5, memory_mb=64))
    assert outcome.status is PolicyStatus.TIMEOUT
    assert "wall-clock limit (0.5 s plus 0.0 s allowed for 0 API calls)" in outcome.message
    assert outcome.wall_seconds < 3.0
    assert child_processes() == []
