"""The symbolic benchmark script runs end to end on a small case (it checks both simulators agree)."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "symbolic.py"


def test_benchmark_runs_and_prints_the_ratio() -> None:
    if importlib.util.find_spec("unified_planning") is None or importlib.util.find_spec("pypddl_datasets") is None:
        pytest.skip("unified-planning or pypddl-datasets is not installed")
    result = subprocess.run(
        [
            sys.executable,
            str(SCRIPT),
            "--domains",
            "gripper",
            "--lengths",
            "10",
            "30",
            "--min-seconds",
            "0",
            "--min-repeats",
            "1",
        ],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].split()[:2] == ["domain", "actions"]
    assert [line.split()[:2] for line in lines[1:3]] == [["gripper", "10"], ["gripper", "30"]]
    assert lines[-1].startswith("ratio: min ")
