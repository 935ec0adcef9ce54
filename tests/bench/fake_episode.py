"""A deterministic, cheap episode function for testing the harness itself."""

from __future__ import annotations

import os
import time

from nesycr.bench.jobs import EpisodeJob
from nesycr.bench.results import EpisodeResult, ErrorRecord, SubtaskResult


def fake_episode(job: EpisodeJob) -> EpisodeResult:
    time.sleep(float(os.environ.get("FAKE_EPISODE_SECONDS", "0.05")))
    tasks = [s.task for s in job.episode.target_subtasks]
    n_ok = (job.episode_id + job.seed) % (len(tasks) + 1)
    outcomes = [SubtaskResult(task=t, outcome="full_success" if i < n_ok else "fail") for i, t in enumerate(tasks)]
    return job.result(
        subtasks=tuple(outcomes),
        goal_label=tuple(tasks),
        goal_sequence=tuple(tasks[:n_ok]),
        timings={"reasoner": 1.0, "symbolic": 0.01, "simulation": 2.0, "total": 3.01},
    )


def exploding_episode(job: EpisodeJob) -> EpisodeResult:
    if job.episode_id == 1:
        raise RuntimeError("boom in episode 1")
    if job.episode_id == 2:
        os._exit(9)
    return fake_episode(job)


def hanging_episode(job: EpisodeJob) -> EpisodeResult:
    if job.episode_id == 0:
        while True:
            time.sleep(0.01)
    return fake_episode(job)


def surrogate_episode(job: EpisodeJob) -> EpisodeResult:
    """Lone surrogates where an episode's texts come from: an error message, and (episode 0) a field
    nothing sanitises, which makes the line itself unwritable."""
    result = fake_episode(job)
    errors = (ErrorRecord(stage="policy", kind="error", message="line 1: ValueError: bad \ud800 text"),)
    if job.episode_id == 0:
        return result.model_copy(update={"goal_label": ("red\udcffcube",), "errors": errors})
    return result.model_copy(update={"errors": errors})


def slow_episode(job: EpisodeJob) -> EpisodeResult:
    """A fake episode of 0.6 s wherever it runs (a Ray worker does not see the driver's later environment)."""
    time.sleep(0.6)
    return fake_episode(job)


def dying_once_episode(job: EpisodeJob) -> EpisodeResult:
    """Episode 1 seed 0 kills its worker the first time it runs (a marker in the job's demo_dir says it did);
    episode 2 kills its worker every time. Every other episode is innocent, however often its worker dies."""
    if job.episode_id == 1 and job.seed == 0:
        assert job.demo_dir is not None, "the test names the marker folder as the job's demo_dir"
        marker = os.path.join(job.demo_dir, f"{job.key.replace('/', '_')}.died")
        if not os.path.exists(marker):
            with open(marker, "w") as handle:
                handle.write("died once\n")
            os._exit(9)
    if job.episode_id == 2:
        os._exit(9)
    return fake_episode(job)


def spanned_episode(job: EpisodeJob) -> EpisodeResult:
    """A 0.5 s episode that writes when it ran into the job's demo_dir, to count episodes in flight."""
    assert job.demo_dir is not None, "the test names the span folder as the job's demo_dir"
    started = time.time()
    time.sleep(0.5)
    with open(os.path.join(job.demo_dir, f"{job.key.replace('/', '_')}.span"), "w") as handle:
        handle.write(f"{started} {time.time()} {os.getpid()}\n")
    return fake_episode(job)
