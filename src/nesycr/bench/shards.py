"""Engine-free sharding: `nesycr bench --shard K/N` runs every N-th episode, `nesycr report --merge` joins them.

Any scheduler (a Slurm job array, a few terminals, several machines) can run the N shards
as N ordinary bench runs, each in its own folder. A shard records in its `run.json` which
part it is and a digest of the whole run it is part of (every episode's key and
configuration, the method, the reasoner and its options), so a merge can tell shards of
one run from folders that only look alike, and says which setting differs.
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from nesycr.bench.jobs import EpisodeJob
from nesycr.errors import BenchError

MERGED_SETTINGS = ("function", "method", "reasoner", "reasoner_options", "perturbation", "episodes")
"""The settings every shard of one run must share, as run.json names them."""


@dataclass(frozen=True)
class Shard:
    """Part `index` (1-based) of `count`: the episodes at positions index-1, index-1+count, ..."""

    index: int
    count: int

    def __post_init__(self) -> None:
        if not (1 <= self.index <= self.count):
            raise BenchError(f"shard {self.index}/{self.count}: K must be between 1 and N, as in --shard 2/8")

    def select(self, jobs: Sequence[EpisodeJob]) -> list[EpisodeJob]:
        """This shard's jobs, in plan order: the same for every machine, since the plan is deterministic."""
        return [job for position, job in enumerate(jobs) if position % self.count == self.index - 1]

    def __str__(self) -> str:
        return f"{self.index}/{self.count}"


def parse_shard(text: str) -> Shard:
    match = re.fullmatch(r"\s*(\d+)\s*/\s*(\d+)\s*", text)
    if match is None:
        raise BenchError(f"--shard {text!r}: give K/N, shard K of N (1 <= K <= N), e.g. --shard 1/4")
    return Shard(int(match.group(1)), int(match.group(2)))


def run_digest(jobs: Sequence[EpisodeJob]) -> str:
    """What the whole run is: every episode's key and configuration, as one SHA-256."""
    lines = sorted(json.dumps([job.key, job.episode.model_dump(mode="json")], sort_keys=True) for job in jobs)
    return hashlib.sha256("\n".join(lines).encode("utf-8")).hexdigest()


def run_settings(jobs: Sequence[EpisodeJob], function: str, shard: Shard | None, whole: str) -> dict[str, Any]:
    """The run.json of a run (or a shard of one): what a resume must repeat and a merge must share."""
    first = jobs[0] if jobs else None
    return {
        "function": function,
        "jobs": sorted(j.key for j in jobs),
        "method": sorted({j.method for j in jobs}),
        "reasoner": sorted({j.reasoner for j in jobs}),
        "reasoner_options": first.reasoner_options if first is not None else {},
        "perturbation": sorted({j.perturbation or "" for j in jobs}),
        "episodes": whole,
        "shard": [shard.index, shard.count] if shard is not None else None,
    }


def check_mergeable(settings: Sequence[tuple[str, Mapping[str, Any]]]) -> None:
    """Refuse folders that are not all the shards of one run, naming the folder and the setting that differs."""
    if not settings:
        raise BenchError("nothing to merge: pass the shard folders of one run")
    first_name, first = settings[0]
    for name, values in settings:
        if values.get("shard") is None:
            raise BenchError(f"{name} is not a shard (its run.json names no --shard): merge only shard folders")
    count = first["shard"][1]
    for name, values in settings[1:]:
        if values["shard"][1] != count:
            index, of = values["shard"]
            raise BenchError(f"{name} is shard {index}/{of}, but {first_name} is a shard of {count}")
        differing = [key for key in MERGED_SETTINGS if values.get(key) != first.get(key)]
        if differing:
            shown = "; ".join(
                f"{key}: {first.get(key)!r} in {first_name}, {values.get(key)!r} in {name}" for key in differing
            )
            raise BenchError(f"{name} was started with other settings than {first_name}: {shown}")
    indices = [values["shard"][0] for _, values in settings]
    twice = sorted({i for i in indices if indices.count(i) > 1})
    if twice:
        raise BenchError(f"shard {', '.join(map(str, twice))} of {count} is given twice")
    missing = sorted(set(range(1, count + 1)) - set(indices))
    if missing:
        raise BenchError(
            f"shards {', '.join(f'{i}/{count}' for i in missing)} are missing; pass all {count} shard folders "
            "(or report one shard alone, without --merge)"
        )
