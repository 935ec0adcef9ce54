"""`--concurrency`: more episodes in flight than worker processes, in their threads, with the pool's guarantees."""

from __future__ import annotations

from pathlib import Path

import pytest

from nesycr.bench.runner import run_bench
from nesycr.errors import BenchError
from tests.bench.test_runner import FAKE, lines, make_jobs


def in_flight(spans: Path) -> tuple[int, int]:
    """The most episodes running at one moment, and the processes they ran in."""
    rows = [tuple(map(float, p.read_text().split())) for p in spans.glob("*.span")]
    peak = max(sum(1 for s, e, _ in rows if s <= start < e) for start, _, _ in rows)
    return peak, len({pid for _, _, pid in rows})


def test_eight_episodes_in_flight_on_two_workers_give_the_pool_s_lines(tmp_path: Path) -> None:
    spans = tmp_path / "spans"
    spans.mkdir()
    jobs = [j.model_copy(update={"demo_dir": str(spans)}) for j in make_jobs(8)]
    spanned = "tests.bench.fake_episode:spanned_episode"
    run_bench(jobs, tmp_path / "threads", workers=2, concurrency=8, function=spanned, show_progress=False)
    peak, processes = in_flight(spans)
    assert peak >= 5 and processes == 2, (peak, processes)  # 8 in flight at best; more than the 2 workers
    run_bench(jobs, tmp_path / "pool", workers=2, function=spanned, show_progress=False)
    assert lines(tmp_path / "threads") == lines(tmp_path / "pool")


def test_a_dead_worker_s_threads_run_again_once_then_are_recorded(tmp_path: Path) -> None:
    markers = tmp_path / "markers"
    markers.mkdir()
    jobs = [j.model_copy(update={"demo_dir": str(markers)}) for j in make_jobs(4)]
    results = run_bench(
        jobs,
        tmp_path / "run",
        workers=2,
        concurrency=6,
        function="tests.bench.fake_episode:dying_once_episode",
        show_progress=False,
    )
    assert sorted(r.key for r in results) == sorted(j.key for j in jobs), "every episode once, none lost or doubled"
    died = {(r.episode_id, r.seed): r.errors for r in results if r.errors}
    # episode 2 dies every time; episode 1 seed 0 once, unless a neighbour thread's death cut its first run
    # short before it could die on its own, so that its own death was its second
    assert {(2, 0), (2, 1)} <= set(died) <= {(2, 0), (2, 1), (1, 0)}, died
    assert all(e[0].kind == "WorkerDied" for e in died.values())
    assert not any(r.errors for r in results if r.episode_id in (0, 3) or (r.episode_id, r.seed) == (1, 1))


def test_a_hung_episode_in_a_thread_is_stopped_at_its_limit(tmp_path: Path) -> None:
    jobs = make_jobs(3)
    results = run_bench(
        jobs,
        tmp_path / "run",
        workers=1,
        concurrency=4,
        function="tests.bench.fake_episode:hanging_episode",
        show_progress=False,
        episode_timeout=1.0,
    )
    hung = [r for r in results if r.episode_id == 0]
    assert len(results) == len(jobs) and len(hung) == 2
    assert all(r.errors[0].kind == "EpisodeTimeout" for r in hung)
    assert all(not r.errors for r in results if r.episode_id != 0)


def test_a_threaded_run_stopped_at_its_time_limit_resumes_to_the_same_lines(tmp_path: Path) -> None:
    slow = "tests.bench.fake_episode:slow_episode"
    jobs = make_jobs(8)
    with pytest.raises(BenchError, match="--resume"):
        run_bench(jobs, tmp_path / "run", workers=1, concurrency=3, function=slow, show_progress=False, time_limit_s=3)
    assert 0 < len((tmp_path / "run" / "results.jsonl").read_text().splitlines()) < len(jobs)
    run_bench(jobs, tmp_path / "run", workers=1, concurrency=3, function=slow, show_progress=False, resume=True)
    run_bench(jobs, tmp_path / "inline", workers=0, function=FAKE, show_progress=False)
    assert lines(tmp_path / "run") == lines(tmp_path / "inline")


def test_concurrency_needs_pool_workers(tmp_path: Path) -> None:
    with pytest.raises(BenchError, match="--concurrency above the workers"):
        run_bench(make_jobs(1), tmp_path / "run", workers=0, concurrency=4, function=FAKE, show_progress=False)
