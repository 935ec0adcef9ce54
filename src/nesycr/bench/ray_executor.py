"""Episodes as Ray tasks on a local or remote Ray cluster (`nesycr bench --executor ray`).

The driver alone writes results.jsonl, exactly as with the process pool: every task
returns its result line, and `record` appends it. Each task runs `guarded_call`, so an
exception or a run past the episode's time limit is already a recorded failure on the
worker. A worker (or node) that dies mid-episode makes Ray run the task once more; a second
death is recorded as the episode's failure, so no line is lost or doubled.

On a cluster, every node needs nesycr installed (the same version) and must see the run's
`--demo-dir` and `--cache-dir` at the same paths, for example on a shared file system: the
demonstrations and the VLM answers are then recorded once and read everywhere.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Sequence
from typing import Any

from nesycr.bench.jobs import EpisodeJob
from nesycr.bench.results import EpisodeResult
from nesycr.errors import ConfigError

IN_FLIGHT_PER_CPU = 2
"""Tasks submitted per cluster CPU: enough to keep every CPU busy, few enough to stop at a time limit."""


def load_ray() -> Any:
    try:
        return importlib.import_module("ray")
    except ImportError:
        raise ConfigError(
            "--executor ray needs Ray, which is not installed: pip install 'nesycr[ray]' (or use --executor pool)"
        ) from None


def run_in_ray(
    pending: Sequence[EpisodeJob],
    function: str,
    record: Callable[[EpisodeResult], None],
    timeout: float | None,
    past: Callable[[], bool],
    *,
    address: str | None = None,
    cpus: int | None = None,
) -> None:
    """Run `pending` as Ray tasks; `cpus` sizes a local cluster started here (ignored with `address`)."""
    ray = load_ray()
    from nesycr.bench.runner import guarded_call

    started_here = not ray.is_initialized()
    if started_here:
        options: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
        if address is None and cpus is not None:
            options["num_cpus"] = max(cpus, 1)
        try:
            ray.init(address=address, **options)
        except (ConnectionError, RuntimeError, ValueError) as exc:
            raise ConfigError(
                f"cannot start or reach the Ray cluster at {address or 'a new local one'}: {exc}"
            ) from None
    try:
        task = ray.remote(max_retries=1, retry_exceptions=False)(guarded_call)
        limit = max(int(ray.cluster_resources().get("CPU", 1)), 1) * IN_FLIGHT_PER_CPU
        queue = list(reversed(pending))
        in_flight: dict[Any, EpisodeJob] = {}
        while queue or in_flight:
            while queue and len(in_flight) < limit and not past():
                job = queue.pop()
                in_flight[task.remote(function, job, timeout)] = job
            if not in_flight:
                return
            ready, _ = ray.wait(list(in_flight), num_returns=1)
            for ref in ready:
                job = in_flight.pop(ref)
                try:
                    result = ray.get(ref)
                except (ray.exceptions.WorkerCrashedError, ray.exceptions.NodeDiedError) as exc:
                    message = f"the Ray worker died running this episode, twice ({type(exc).__name__})"
                    result = job.failure("worker", "WorkerDied", message)
                except ray.exceptions.RayError as exc:
                    result = job.failure("worker", type(exc).__name__, str(exc).strip().splitlines()[0])
                record(result)
    finally:
        if started_here:
            ray.shutdown()
