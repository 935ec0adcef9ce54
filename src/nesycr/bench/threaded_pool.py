"""Many episodes in flight on few cores: worker processes that each run several episodes in threads.

A VLM-bound episode spends most of its time waiting on the model, so `--concurrency N` keeps
N episodes going on `--workers W` processes, N/W threads each: the threads of a process
share its core while they simulate and wait side by side while the model answers (an HTTP
wait releases the GIL). The parent assigns every job to one worker's own queue, so it knows
what each worker holds: when a worker dies, its unfinished episodes run again once (each
alone, on a fresh worker, as with the process pool), and a second death is their recorded
failure. Results come back one by one, and the parent alone writes them.
"""

from __future__ import annotations

import multiprocessing
import os
import queue as queues
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

from nesycr.bench.jobs import EpisodeJob
from nesycr.bench.results import EpisodeResult

POLL_S = 0.2
"""How often the parent looks for dead workers while it waits for results."""


def _worker_main(function: str, threads: int, timeout: float | None, jobs: Any, events: Any, parent: int) -> None:
    from nesycr.bench.runner import die_with_parent, guarded_call

    die_with_parent(parent)
    with ThreadPoolExecutor(max_workers=threads, thread_name_prefix="nesycr-episode") as pool:

        def run(job: EpisodeJob) -> None:
            events.put((job.key, guarded_call(function, job, timeout)))

        while (job := jobs.get()) is not None:
            pool.submit(run, job)


@dataclass
class _Worker:
    process: Any
    jobs: Any
    solo: bool
    holding: dict[str, EpisodeJob] = field(default_factory=dict)


def run_threaded(
    pending: Sequence[EpisodeJob],
    function: str,
    workers: int,
    concurrency: int,
    record: Callable[[EpisodeResult], None],
    timeout: float | None,
    past: Callable[[], bool],
) -> None:
    """Run `pending` with at most `concurrency` episodes in flight over `workers` processes."""
    context = multiprocessing.get_context("spawn")
    events = context.Queue()
    threads = -(-concurrency // max(workers, 1))
    todo = deque(pending)
    suspects: set[str] = set()
    recorded: set[str] = set()
    pool: list[_Worker] = []

    def start(solo: bool) -> _Worker:
        jobs = context.Queue()
        size = 1 if solo else threads
        process = context.Process(
            target=_worker_main, args=(function, size, timeout, jobs, events, os.getpid()), daemon=True
        )
        process.start()
        worker = _Worker(process, jobs, solo)
        pool.append(worker)
        return worker

    def assign() -> None:
        while todo and not past():
            job = todo[0]
            if job.key in suspects:  # its worker died: it runs alone, so a second death is its own
                worker = start(solo=True)
            else:
                normal = [w for w in pool if not w.solo and w.process.is_alive()]
                free = [w for w in normal if len(w.holding) < threads]
                if free:
                    worker = min(free, key=lambda w: len(w.holding))
                elif len(normal) < workers:
                    worker = start(solo=False)
                else:
                    return
            todo.popleft()
            worker.holding[job.key] = job
            worker.jobs.put(job)

    def take(key: str, result: EpisodeResult) -> None:
        for worker in pool:
            if worker.holding.pop(key, None) is not None and worker.solo:
                worker.jobs.put(None)
        if key not in recorded:
            recorded.add(key)
            record(result)

    def drain() -> None:
        while True:
            try:
                take(*events.get_nowait())
            except queues.Empty:
                return

    def bury(worker: _Worker) -> None:
        drain()  # whatever it finished before it died counts
        pool.remove(worker)
        for key, job in worker.holding.items():
            if key in suspects:
                take(key, job.failure("worker", "WorkerDied", "the worker process died running this episode"))
            else:
                suspects.add(key)
                todo.appendleft(job)

    try:
        assign()
        while any(w.holding for w in pool) or (todo and not past()):
            try:
                take(*events.get(timeout=POLL_S))
            except queues.Empty:
                for worker in [w for w in pool if not w.process.is_alive()]:
                    bury(worker)
            for worker in [w for w in pool if w.solo and not w.holding]:
                pool.remove(worker)
            assign()
    finally:
        for worker in pool:
            worker.jobs.put(None)
        for worker in pool:
            worker.process.join(timeout=30)
            if worker.process.is_alive():
                worker.process.kill()
