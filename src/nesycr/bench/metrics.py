"""SR, GC and PD as the paper defines them (supplementary B.3), with standard errors.

Every episode of a run counts: an episode that crashed, timed out or had its program
refused is a failure in SR and GC, never a missing sample (the reference drops them).
The seeds of one episode share its configuration, so they are not independent samples:
each episode's seeds are averaged first, and the standard error is taken over episodes.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Sequence
from dataclasses import dataclass

from nesycr.bench.results import EpisodeResult


def edit_distance(a: Sequence[str], b: Sequence[str]) -> int:
    """Levenshtein distance over whole tokens (insert, delete, substitute cost 1)."""
    previous = list(range(len(b) + 1))
    for i, x in enumerate(a, start=1):
        current = [i]
        for j, y in enumerate(b, start=1):
            current.append(min(previous[j] + 1, current[j - 1] + 1, previous[j - 1] + (x != y)))
        previous = current
    return previous[-1]


def normalised_edit_distance(a: Sequence[str], b: Sequence[str]) -> float:
    return edit_distance(a, b) / max(len(a), len(b), 1)


@dataclass(frozen=True)
class Estimate:
    """A sample mean with its standard error (sample std, ddof=1, over sqrt(n)); None where n < 2."""

    mean: float | None
    stderr: float | None
    n: int

    def percent(self, digits: int = 2) -> str:
        if self.mean is None:
            return "n/a"
        se = "n/a" if self.stderr is None else f"{100 * self.stderr:.{digits}f}"
        return f"{100 * self.mean:.{digits}f} ± {se}"


def estimate(values: Sequence[float]) -> Estimate:
    n = len(values)
    if n == 0:
        return Estimate(None, None, 0)
    mean = sum(values) / n
    if n < 2:
        return Estimate(mean, None, n)
    var = sum((v - mean) ** 2 for v in values) / (n - 1)
    return Estimate(mean, math.sqrt(var) / math.sqrt(n), n)


def clustered_estimate(samples: Sequence[tuple[Hashable, float]]) -> Estimate:
    """Mean and standard error over clusters (each cluster's samples averaged first); n counts clusters."""
    clusters: dict[Hashable, list[float]] = {}
    for key, value in samples:
        clusters.setdefault(key, []).append(value)
    return estimate([sum(values) / len(values) for values in clusters.values()])


def scenario_of(result: EpisodeResult) -> tuple[str, int]:
    """The independent unit of a run: one episode of one config file, whatever its seed."""
    return (result.config, result.episode_id)


def procedure_deviation(result: EpisodeResult) -> float:
    """The paper's PD term: achieved order in the target against the demonstrated order.

    The demonstrated order is the goal sequence the expert achieved in the source episode;
    results recorded without it fall back to the canonical goal label.
    """
    reference = result.demo_goal_sequence or result.goal_label
    return normalised_edit_distance(result.goal_sequence, reference)


def reference_procedure_deviation(result: EpisodeResult) -> float:
    """The reference implementation's PD term: achieved order against the goal label."""
    return normalised_edit_distance(result.goal_label, result.goal_sequence)


@dataclass(frozen=True)
class Metrics:
    sr: Estimate
    gc: Estimate
    pd: Estimate
    """Over successful episodes only, as the paper defines it."""
    pd_reference: Estimate
    """The reference's variant: over every episode, against the goal label."""
    n: int
    errors: int


def compute_metrics(results: Sequence[EpisodeResult]) -> Metrics:
    successes = [r for r in results if r.success]
    return Metrics(
        sr=clustered_estimate([(scenario_of(r), 1.0 if r.success else 0.0) for r in results]),
        gc=clustered_estimate([(scenario_of(r), r.goal_condition) for r in results]),
        pd=clustered_estimate([(scenario_of(r), procedure_deviation(r)) for r in successes]),
        pd_reference=clustered_estimate([(scenario_of(r), reference_procedure_deviation(r)) for r in results]),
        n=len(results),
        errors=sum(1 for r in results if r.errors),
    )
