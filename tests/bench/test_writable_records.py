"""Text from programs, models and exceptions can hold lone surrogates; no record may choke on one (#12)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from nesycr.bench.results import ErrorRecord, read_results
from nesycr.bench.runner import run_bench
from nesycr.errors import writable
from nesycr.policy import Limits, run_policy
from tests.bench.test_runner import make_jobs

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def _importable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(ROOT))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))


def test_writable_escapes_lone_surrogates_and_keeps_all_other_text() -> None:
    assert writable("bad \ud800 text") == "bad \\ud800 text"
    assert writable("ünïcødé ✓ 🤖") == "ünïcødé ✓ 🤖"
    writable("\udcff\ud800").encode("utf-8")


def test_an_ascii_program_raising_a_surrogate_is_recorded_faithfully_escaped() -> None:
    outcome = run_policy("raise ValueError('bad \\ud800 text')\n", {}, Limits(cpu_seconds=5, wall_seconds=20))
    assert "\ud800" in outcome.message, "the premise: the message holds the lone surrogate itself"
    record = ErrorRecord(stage="policy", kind=str(outcome.status), message=outcome.message)
    assert "bad \\ud800 text" in json.loads(record.model_dump_json())["message"]


def test_a_line_that_cannot_be_written_becomes_a_recorded_failure_and_resume_is_not_wedged(tmp_path: Path) -> None:
    jobs = [j for j in make_jobs(2) if j.seed == 0]
    run = tmp_path / "run"
    fake = "tests.bench.fake_episode:surrogate_episode"
    results = run_bench(jobs, run, workers=0, function=fake, show_progress=False)
    assert len(results) == 2
    by_id = {r.episode_id: r for r in read_results(run / "results.jsonl")[0]}
    assert not by_id[0].success and [e.stage for e in by_id[0].errors] == ["policy", "record"]
    assert "could not be written" in by_id[0].errors[-1].message and by_id[0].goal_label == ("red\\udcffcube",)
    assert by_id[1].errors[0].message == "line 1: ValueError: bad \\ud800 text"
    again = run_bench(jobs, run, workers=0, resume=True, function=fake, show_progress=False)
    assert len(again) == 2 and len((run / "results.jsonl").read_text().splitlines()) == 2
