"""Sharded runs: N shards merged give exactly the whole run's lines, and a merge of strangers is refused by name."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from nesycr.bench.report import load_run, merge_shards
from nesycr.bench.runner import run_bench
from nesycr.bench.shards import Shard, parse_shard
from nesycr.cli.main import app
from nesycr.errors import BenchError
from tests.bench.test_runner import FAKE, ROOT, make_jobs


@pytest.fixture(autouse=True)
def _importable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(ROOT))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))


def _lines(results: list) -> list[str]:  # type: ignore[type-arg]
    return sorted(json.dumps({**r.model_dump(mode="json"), "timings": None}, sort_keys=True) for r in results)


def test_three_shards_merged_are_the_whole_run_line_for_line(tmp_path: Path) -> None:
    jobs = make_jobs(3)  # 6 episodes
    whole = run_bench(jobs, tmp_path / "whole", workers=2, function=FAKE, show_progress=False)
    parts = [tmp_path / f"shard{k}" for k in (1, 2, 3)]
    for k, folder in enumerate(parts, start=1):
        ran = run_bench(jobs, folder, workers=0, function=FAKE, show_progress=False, shard=Shard(k, 3))
        assert len(ran) == 2
    merged = merge_shards([load_run(p) for p in parts])
    assert _lines(list(merged.results)) == _lines(whole)
    assert merged.label == "nesycr (3 shards merged)"


def test_a_shard_resumes_as_itself_and_not_as_another(tmp_path: Path) -> None:
    jobs = make_jobs(3)
    run_bench(jobs, tmp_path / "s", workers=0, function=FAKE, show_progress=False, shard=Shard(1, 2))
    again = run_bench(
        jobs, tmp_path / "s", workers=0, function=FAKE, show_progress=False, shard=Shard(1, 2), resume=True
    )
    assert len(again) == 3
    with pytest.raises(BenchError, match="other episodes, shard"):
        run_bench(jobs, tmp_path / "s", workers=0, function=FAKE, show_progress=False, shard=Shard(2, 2), resume=True)


def test_a_merge_is_refused_naming_what_differs(tmp_path: Path) -> None:
    jobs = make_jobs(2)
    other = [j.model_copy(update={"reasoner": "llm"}) for j in jobs]
    run_bench(jobs, tmp_path / "a", workers=0, function=FAKE, show_progress=False, shard=Shard(1, 2))
    run_bench(other, tmp_path / "b", workers=0, function=FAKE, show_progress=False, shard=Shard(2, 2))
    with pytest.raises(BenchError, match=r"other settings than .*a: reasoner: \['offline'\] in .*\['llm'\] in"):
        merge_shards([load_run(tmp_path / "a"), load_run(tmp_path / "b")])
    run_bench(jobs, tmp_path / "c", workers=0, function=FAKE, show_progress=False, shard=Shard(1, 2))
    with pytest.raises(BenchError, match="shard 1 of 2 is given twice"):
        merge_shards([load_run(tmp_path / "a"), load_run(tmp_path / "c")])
    with pytest.raises(BenchError, match="shards 2/2 are missing"):
        merge_shards([load_run(tmp_path / "a")])
    run_bench(jobs, tmp_path / "plain", workers=0, function=FAKE, show_progress=False)
    with pytest.raises(BenchError, match="is not a shard"):
        merge_shards([load_run(tmp_path / "a"), load_run(tmp_path / "plain")])
    fewer = jobs[:2]
    run_bench(fewer, tmp_path / "d", workers=0, function=FAKE, show_progress=False, shard=Shard(2, 2))
    with pytest.raises(BenchError, match="episodes: "):
        merge_shards([load_run(tmp_path / "a"), load_run(tmp_path / "d")])


def test_shard_text_is_checked() -> None:
    assert parse_shard(" 2/8 ") == Shard(2, 8)
    for bad in ("0/3", "4/3", "3", "a/b", "1/0"):
        with pytest.raises(BenchError, match=r"--shard|between 1 and N"):
            parse_shard(bad)


def test_report_merge_through_the_cli(tmp_path: Path) -> None:
    jobs = make_jobs(2)
    for k in (1, 2):
        run_bench(jobs, tmp_path / f"s{k}", workers=0, function=FAKE, show_progress=False, shard=Shard(k, 2))
    runner = CliRunner()
    out = tmp_path / "report"
    result = runner.invoke(app, ["report", str(tmp_path / "s1"), str(tmp_path / "s2"), "--merge", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "| nesycr (2 shards merged) | 0 | " in (out / "report.md").read_text()
    refused = runner.invoke(app, ["report", str(tmp_path / "s1"), "--merge", "--out", str(out)])
    assert refused.exit_code == 2 and "missing" in refused.output


def test_bench_refuses_a_shard_outside_its_count(tmp_path: Path) -> None:
    from nesycr.bench.defaults import DEFAULT_EPISODE

    config = tmp_path / "default.json"
    config.write_text(json.dumps([DEFAULT_EPISODE]))
    args = ["bench", "--configs", str(config), "--out", str(tmp_path / "b"), "--shard", "5/3"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2 and "between 1 and N" in result.output
    assert not (tmp_path / "b" / "results.jsonl").exists()
