"""The Ray executor against the process pool and merged shards, worker deaths, timeouts and resume.

One local Ray cluster of 2 CPUs serves the module (`ray.init(num_cpus=2)`); the executor
leaves a cluster it did not start running. Episodes are the harness's fake ones, so what is
compared is the runner: which lines are written, once each.
"""

from __future__ import annotations

import importlib.util
import json
import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from nesycr.bench.report import load_run, merge_shards
from nesycr.bench.runner import run_bench
from nesycr.bench.shards import Shard
from nesycr.errors import BenchError, ConfigError
from tests.bench.test_runner import FAKE, ROOT, lines, make_jobs

pytestmark = pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="Ray (nesycr[ray]) is not installed")


@pytest.fixture(scope="module")
def cluster() -> Iterator[None]:
    import ray

    previous = os.environ.get("PYTHONPATH", "")
    os.environ["PYTHONPATH"] = os.pathsep.join([str(ROOT), previous])  # the workers import tests.bench.fake_episode
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        yield
    finally:
        ray.shutdown()
        os.environ["PYTHONPATH"] = previous


def test_pool_ray_and_merged_shards_write_the_same_lines(cluster: None, tmp_path: Path) -> None:
    jobs = make_jobs(3)
    run_bench(jobs, tmp_path / "pool", workers=2, function=FAKE, show_progress=False)
    run_bench(jobs, tmp_path / "ray", function=FAKE, show_progress=False, executor="ray")
    for k in range(1, 4):
        run_bench(jobs, tmp_path / f"s{k}", workers=1, function=FAKE, show_progress=False, shard=Shard(k, 3))
    merged = merge_shards([load_run(tmp_path / f"s{k}") for k in range(1, 4)])
    merged_lines = sorted(json.dumps(r.model_dump(mode="json"), sort_keys=True) for r in merged.results)
    assert lines(tmp_path / "pool") == lines(tmp_path / "ray") == merged_lines
    assert len(merged_lines) == len(jobs)


@pytest.mark.slow  # Ray takes about a minute to notice two dead workers and start others
def test_a_worker_that_dies_mid_episode_costs_one_retry_then_a_recorded_failure(cluster: None, tmp_path: Path) -> None:
    markers = tmp_path / "markers"
    markers.mkdir()
    jobs = [j.model_copy(update={"demo_dir": str(markers)}) for j in make_jobs(3)]
    results = run_bench(
        jobs,
        tmp_path / "run",
        function="tests.bench.fake_episode:dying_once_episode",
        show_progress=False,
        executor="ray",
    )
    assert sorted(r.key for r in results) == sorted(j.key for j in jobs), "every episode once, none lost or doubled"
    by_id = {(r.episode_id, r.seed): r for r in results}
    assert not by_id[(1, 0)].errors and not by_id[(1, 1)].errors, "episode 1 ran again after its worker died"
    assert len(list(markers.iterdir())) == 1
    for seed in (0, 1):
        (error,) = by_id[(2, seed)].errors
        assert error.stage == "worker" and error.kind == "WorkerDied" and "twice" in error.message


def test_a_hung_episode_is_stopped_on_its_ray_worker(cluster: None, tmp_path: Path) -> None:
    jobs = make_jobs(2)
    results = run_bench(
        jobs,
        tmp_path / "run",
        function="tests.bench.fake_episode:hanging_episode",
        show_progress=False,
        executor="ray",
        episode_timeout=2.0,
    )
    hung = [r for r in results if r.episode_id == 0]
    assert len(results) == len(jobs) and all(r.errors[0].kind == "EpisodeTimeout" for r in hung)


def test_a_ray_run_stopped_at_its_time_limit_resumes_to_the_pool_s_lines(cluster: None, tmp_path: Path) -> None:
    slow = "tests.bench.fake_episode:slow_episode"
    jobs = make_jobs(6)
    with pytest.raises(BenchError, match="--resume"):
        run_bench(jobs, tmp_path / "ray", function=slow, show_progress=False, executor="ray", time_limit_s=0.3)
    partial = (tmp_path / "ray" / "results.jsonl").read_text().splitlines()
    assert 0 < len(partial) < len(jobs)
    run_bench(jobs, tmp_path / "ray", function=slow, show_progress=False, executor="ray", resume=True)
    run_bench(jobs, tmp_path / "pool", workers=0, function=slow, show_progress=False)
    assert lines(tmp_path / "ray") == lines(tmp_path / "pool")


def test_without_ray_the_executor_is_refused_naming_the_extra(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    from nesycr.bench import ray_executor

    def missing(name: str) -> object:
        raise ImportError(name)

    monkeypatch.setattr(ray_executor.importlib, "import_module", missing)
    with pytest.raises(ConfigError, match=r"pip install 'nesycr\[ray\]'"):
        run_bench(make_jobs(1), tmp_path / "run", function=FAKE, show_progress=False, executor="ray")
