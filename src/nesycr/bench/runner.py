"""Running many episodes: worker processes, a progress bar, an append-only log, resume.

Workers only compute; the parent alone appends to the results file, so lines never
interleave. Each episode function call is guarded: any exception becomes a recorded failure
in the worker, and a worker that dies outright (segfault, out of memory) is detected through
the broken pool, its episode retried once alone and then recorded as failed.
"""

from __future__ import annotations

import ctypes
import fcntl
import importlib
import json
import multiprocessing
import os
import signal
import socket
import sys
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from pathlib import Path

from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from nesycr.bench.defaults import DEFAULT_EPISODE_TIMEOUT
from nesycr.bench.jobs import EpisodeJob
from nesycr.bench.results import EpisodeResult, ResultLog, dump_json, read_results, unwritable
from nesycr.bench.shards import Shard, run_digest, run_settings
from nesycr.errors import BenchError

EpisodeFunction = Callable[[EpisodeJob], EpisodeResult]
EXECUTORS = ("pool", "ray")
DEFAULT_EPISODE_FUNCTION = "nesycr.bench.episode:run_episode"


def resolve_function(spec: str) -> EpisodeFunction:
    module_name, _, attr = spec.partition(":")
    try:
        module = importlib.import_module(module_name)
        fn: EpisodeFunction = getattr(module, attr)
    except (ImportError, AttributeError) as exc:
        raise BenchError(f"cannot load episode function {spec!r}: {exc}") from exc
    return fn


class EpisodeTimeout(BaseException):
    """Raised in the episode's thread when it runs past its time limit.

    A BaseException, like KeyboardInterrupt, so that no stage's error handling inside the
    episode mistakes it for that stage's own failure and carries on.
    """


def _on_alarm(signum: int, frame: object) -> None:
    raise EpisodeTimeout


@contextmanager
def time_limit(seconds: float | None) -> Iterator[None]:
    """Interrupt the calling thread after `seconds` of wall-clock time; None: no limit.

    The main thread gets SIGALRM; another thread (`--concurrency`) gets `EpisodeTimeout` raised
    in it asynchronously, which lands at its next Python instruction (a long C call finishes first).
    """
    if seconds is None:
        yield
        return
    if threading.current_thread() is not threading.main_thread():
        with _thread_time_limit(seconds):
            yield
        return
    previous = signal.signal(signal.SIGALRM, _on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


@contextmanager
def _thread_time_limit(seconds: float) -> Iterator[None]:
    target = ctypes.c_ulong(threading.get_ident())
    guard = threading.Lock()
    finished = False

    def fire() -> None:
        with guard:  # never after the block is left
            if not finished:
                ctypes.pythonapi.PyThreadState_SetAsyncExc(target, ctypes.py_object(EpisodeTimeout))

    timer = threading.Timer(seconds, fire)
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        with guard:
            finished = True
        timer.cancel()


def guarded_call(spec: str, job: EpisodeJob, timeout: float | None = None) -> EpisodeResult:
    """Run one episode; whatever it raises, or a run past `timeout`, becomes its recorded failure."""
    start = time.perf_counter()
    try:
        with time_limit(timeout):
            result = resolve_function(spec)(job)
    except EpisodeTimeout:
        message = f"the episode ran past its limit of {timeout:.0f} s and was stopped"
        return job.failure("episode", "EpisodeTimeout", message, time.perf_counter() - start)
    except Exception as exc:  # the episode's line must exist whatever went wrong
        tail = "".join(traceback.format_exception_only(type(exc), exc)).strip()
        return job.failure("episode", type(exc).__name__, tail, time.perf_counter() - start)
    if result.key != job.key:
        message = f"episode function returned {result.key} for {job.key}"
        return job.failure("episode", "BenchError", message)
    return result


PR_SET_PDEATHSIG = 1
"""Linux prctl option: the signal a process gets when its parent dies."""


def die_with_parent(parent: int) -> None:
    """A pool worker's initializer: end with the run, however the run ends.

    A parent killed with SIGKILL cannot shut its pool down, and its workers would go on
    simulating for nobody. On Linux the kernel sends them SIGKILL when the parent dies; the
    check of the parent's pid covers a parent that died before the request was made.
    """
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:
        os._exit(1)


@contextmanager
def run_lock(run_dir: Path) -> Iterator[None]:
    """One writer per run folder: an exclusive lock on `run_dir/.lock`, held while the run lasts.

    The kernel drops it however the holder dies, so a killed run never leaves the folder locked;
    a second `bench` or `--resume` on the folder fails at once and names the holder.
    """
    try:
        run_dir.mkdir(parents=True, exist_ok=True)
        fd = os.open(run_dir / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise BenchError(f"cannot use {run_dir} as a run folder: {exc.strerror}; choose another --out") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 256, 0).decode("utf-8", "replace").strip() or "another process"
            raise BenchError(
                f"{run_dir} is in use by {holder}; wait until that run ends, or use another --out"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"nesycr bench (pid {os.getpid()} on {socket.gethostname()})".encode(), 0)
        yield
    finally:
        os.close(fd)


SETTING_WORDS = {
    "jobs": "episodes",
    "episodes": "episode configurations",
    "reasoner_options": "reasoner options",
    "function": "episode function",
    "method": "method",
}


def prepare_run(
    run_dir: Path, jobs: Sequence[EpisodeJob], function: str, resume: bool, shard: tuple[Shard, str] | None = None
) -> ResultLog:
    """Check or write run.json; `shard` is the part and the digest of the whole run it belongs to."""
    settings_path = run_dir / "run.json"
    part, whole = shard if shard is not None else (None, run_digest(jobs))
    settings = run_settings(jobs, function, part, whole)
    if settings_path.exists() or settings_path.is_symlink():
        if not resume:
            raise BenchError(f"{run_dir} already holds a run; pass --resume to continue it, or another --out")
        try:
            previous = json.loads(settings_path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise BenchError(
                f"{settings_path} cannot be read ({exc}); it is not a run's settings, so this folder cannot be "
                "resumed: start a new run folder"
            ) from None
        # a run.json written before a setting was recorded is compared on what it has
        if not isinstance(previous, dict) or "jobs" not in previous:
            raise BenchError(f"{settings_path} is not a run's settings; start a new run folder")
        differing = [SETTING_WORDS.get(k, k) for k in settings if k in previous and previous[k] != settings[k]]
        if differing:
            raise BenchError(
                f"{run_dir} holds a run with other {', '.join(differing)}; resume it with the same "
                "arguments, or start a new run folder"
            )
    else:
        if (run_dir / "results.jsonl").exists():
            raise BenchError(f"{run_dir}/results.jsonl exists without run.json; use another --out")
        dump_json(settings_path, settings)
    return ResultLog(run_dir / "results.jsonl")


def run_bench(
    jobs: Sequence[EpisodeJob],
    run_dir: Path,
    *,
    workers: int = 1,
    resume: bool = False,
    function: str = DEFAULT_EPISODE_FUNCTION,
    episode_timeout: float | None = DEFAULT_EPISODE_TIMEOUT,
    show_progress: bool = True,
    on_result: Callable[[EpisodeResult], None] | None = None,
    time_limit_s: float | None = None,
    shard: Shard | None = None,
    executor: str = "pool",
    address: str | None = None,
    concurrency: int | None = None,
) -> list[EpisodeResult]:
    """Run every job not yet in the run folder; return all results of the run in file order.

    `executor` is "pool" (worker processes on this machine; `workers` 0 runs inline) or
    "ray" (Ray tasks on the cluster at `address`, or on a local one of `workers` CPUs). With the
    pool, `concurrency` above `workers` keeps that many episodes in flight, in threads of the
    worker processes (`nesycr.bench.threaded_pool`), for runs that mostly wait on a model.

    With `time_limit_s`, no episode starts once that many seconds have passed (those running
    finish, each within its own timeout); the run then ends with a `BenchError` that says how
    far it got, and `resume` runs the rest. With `shard`, `jobs` is the whole run and only
    the shard's part of it runs here (`nesycr.bench.shards`).
    """
    part = (shard, run_digest(jobs)) if shard is not None else None
    if shard is not None:
        jobs = shard.select(jobs)
    if executor not in EXECUTORS:
        raise BenchError(f"unknown executor {executor!r}; choose one of: {', '.join(EXECUTORS)}")
    if concurrency is not None and concurrency > max(workers, 1) and (executor != "pool" or workers <= 0):
        raise BenchError(
            "--concurrency above the workers runs episodes in threads of pool workers: use --executor pool with "
            "--workers 1 or more (a Ray cluster runs one episode per CPU; give it more CPUs instead)"
        )
    keys = [j.key for j in jobs]
    if len(set(keys)) != len(keys):
        raise BenchError("the job list repeats an episode; each (config, episode, seed, method) runs once")
    stop_at = None if time_limit_s is None else time.monotonic() + time_limit_s
    with run_lock(run_dir):
        results = _run_locked(
            jobs,
            run_dir,
            workers,
            resume,
            function,
            episode_timeout,
            show_progress,
            on_result,
            stop_at,
            part,
            (executor, address),
            concurrency,
        )
    if stop_at is not None and len(results) < len(jobs):
        raise BenchError(
            f"the time limit of {time_limit_s:g} s was reached: {len(results)} of {len(jobs)} episodes are done "
            f"and recorded in {run_dir}; run again with --resume for the rest"
        )
    return results


def _run_locked(
    jobs: Sequence[EpisodeJob],
    run_dir: Path,
    workers: int,
    resume: bool,
    function: str,
    episode_timeout: float | None,
    show_progress: bool,
    on_result: Callable[[EpisodeResult], None] | None,
    stop_at: float | None,
    part: tuple[Shard, str] | None,
    executor: tuple[str, str | None] = ("pool", None),
    concurrency: int | None = None,
) -> list[EpisodeResult]:
    log = prepare_run(run_dir, jobs, function, resume, part)
    pending = [j for j in jobs if j.key not in log]
    done_before = len(jobs) - len(pending)
    progress = Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("SR {task.fields[sr]}"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        disable=not show_progress,
    )
    successes = sum(1 for r in log.results if r.success)

    def record(result: EpisodeResult) -> None:
        nonlocal successes
        try:
            log.append(result)
        except (ValueError, UnicodeError) as exc:
            result = unwritable(result, exc)
            log.append(result)
        successes += int(result.success)
        finished = len(log.results)
        progress.update(task, advance=1, sr=f"{100 * successes / max(finished, 1):.1f}%")
        if on_result is not None:
            on_result(result)

    with progress:
        task = progress.add_task("episodes", total=len(jobs), completed=done_before, sr="-")
        if executor[0] == "ray":
            from nesycr.bench.ray_executor import run_in_ray

            cpus = workers if workers > 0 else None
            run_in_ray(
                pending, function, record, episode_timeout, lambda: _past(stop_at), address=executor[1], cpus=cpus
            )
        elif concurrency is not None and concurrency > workers:
            from nesycr.bench.threaded_pool import run_threaded

            run_threaded(pending, function, workers, concurrency, record, episode_timeout, lambda: _past(stop_at))
        elif workers <= 0:
            for job in pending:
                if _past(stop_at):
                    break
                record(guarded_call(function, job, episode_timeout))
        else:
            _run_in_pool(pending, function, workers, record, episode_timeout, stop_at)
    return read_results(run_dir / "results.jsonl")[0]


def _run_in_pool(
    pending: Sequence[EpisodeJob],
    function: str,
    workers: int,
    record: Callable[[EpisodeResult], None],
    timeout: float | None,
    stop_at: float | None = None,
) -> None:
    queue = deque(pending)
    suspects: set[str] = set()
    while queue and not _past(stop_at):
        # A job that was in flight when a worker died runs alone next, so a second death is its own.
        solo = queue[0].key in suspects
        size = 1 if solo else min(workers, len(queue))
        broken = _drain(queue, function, size, record, solo, timeout, stop_at)
        for job in reversed(broken):
            if job.key in suspects:
                message = "the worker process died running this episode"
                record(job.failure("worker", "WorkerDied", message))
            else:
                suspects.add(job.key)
                queue.appendleft(job)


def _past(stop_at: float | None) -> bool:
    return stop_at is not None and time.monotonic() >= stop_at


def _drain(
    queue: deque[EpisodeJob],
    function: str,
    size: int,
    record: Callable[[EpisodeResult], None],
    solo: bool,
    timeout: float | None,
    stop_at: float | None = None,
) -> list[EpisodeJob]:
    """Run jobs from the queue until it is empty (or one job, when solo); return the jobs lost
    to a broken pool."""
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(
        max_workers=size, mp_context=context, initializer=die_with_parent, initargs=(os.getpid(),)
    ) as pool:
        in_flight: dict[Future[EpisodeResult], EpisodeJob] = {}
        budget = 1 if solo else len(queue)

        def fill() -> None:
            """Submit up to the pool's size. A pool that broke meanwhile refuses the job, which goes
            back to the queue unrun (not a suspect); the in-flight futures then report the break."""
            nonlocal budget
            while queue and len(in_flight) < size and budget and not _past(stop_at):
                job = queue.popleft()
                try:
                    future = pool.submit(guarded_call, function, job, timeout)
                except BrokenProcessPool:
                    queue.appendleft(job)
                    return
                budget -= 1
                in_flight[future] = job

        fill()
        while in_flight:
            finished, _ = wait(in_flight, return_when=FIRST_COMPLETED)
            lost: list[EpisodeJob] = []
            for fut in finished:
                job = in_flight.pop(fut)
                try:
                    record(fut.result())
                except BrokenProcessPool:
                    lost.append(job)
            if lost:
                return lost + list(in_flight.values())
            fill()
    return []
