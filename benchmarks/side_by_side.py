"""Two runs over the same scenarios, side by side: outcomes that agree, and tokens per stage.

For the stand-in model (issue #14): a `--reasoner llm --model standin` run must reach the
offline reasoner's outcomes through the prompts alone, and a change to the prompts is
measured by the input tokens per episode it costs, per stage, on the same scenarios.
Usage (from the repository root):

    .venv/bin/python benchmarks/side_by_side.py runs/offline runs/standin
    .venv/bin/python benchmarks/side_by_side.py runs/tokens-before runs/tokens-after

It prints each run's SR over the scenarios both hold, how many scenarios end alike (success
and every subtask's outcome), those that differ, how many result lines are alike in every field
but the timings (a change meant to leave results as they were), and, where the runs counted tokens, the mean
calls and input and output tokens per episode of each stage in both, with the ratio B/A.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from nesycr.bench.metrics import compute_metrics
from nesycr.bench.report import load_run
from nesycr.bench.results import EpisodeResult

Key = tuple[str, int, int]


def _key(result: EpisodeResult) -> Key:
    return (result.config, result.episode_id, result.seed)


def _outcome(result: EpisodeResult) -> tuple[bool, tuple[tuple[str, str], ...]]:
    return result.success, tuple((s.task, s.outcome) for s in result.subtasks)


def _without_timings(result: EpisodeResult) -> dict[str, object]:
    """Every field of a result line but the seconds, which no two runs share."""
    data = result.model_dump(mode="json", exclude={"timings"})
    for usage in data.get("reasoner_usage", {}).values():
        usage.pop("seconds", None)
    data.get("adaptation", {}).pop("planner_seconds", None)
    return data


def _stage_means(results: list[EpisodeResult]) -> dict[str, tuple[float, float, float]]:
    n = max(len(results), 1)
    stages = sorted({stage for r in results for stage in r.reasoner_usage})
    means = {}
    for stage in stages:
        used = [r.reasoner_usage[stage] for r in results if stage in r.reasoner_usage]
        means[stage] = (
            sum(u.calls for u in used) / n,
            sum(u.input_tokens for u in used) / n,
            sum(u.output_tokens for u in used) / n,
        )
    return means


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("first", type=Path, help="run A: a run folder or its results.jsonl")
    parser.add_argument("second", type=Path, help="run B, over the same scenarios")
    args = parser.parse_args()
    a_run, b_run = load_run(args.first), load_run(args.second)
    a = {_key(r): r for r in a_run.results}
    b = {_key(r): r for r in b_run.results}
    shared = sorted(a.keys() & b.keys())
    if not shared:
        raise SystemExit(f"{args.first} and {args.second} share no scenario (config, episode, seed)")
    a_shared, b_shared = [a[k] for k in shared], [b[k] for k in shared]
    print(f"scenarios in both: {len(shared)} (A has {len(a)}, B has {len(b)})")
    for label, run, results in (("A", a_run, a_shared), ("B", b_run, b_shared)):
        print(f"{label} {run.label}: SR {compute_metrics(results).sr.percent()}")
    differ = [k for k in shared if _outcome(a[k]) != _outcome(b[k])]
    print(f"same outcome: {len(shared) - len(differ)}/{len(shared)}")
    for key in differ:
        print(f"  differs: {key[0]} episode {key[1]} seed {key[2]}: A {_outcome(a[key])} / B {_outcome(b[key])}")
    unlike = [k for k in shared if _without_timings(a[k]) != _without_timings(b[k])]
    print(f"result lines alike in every field but the timings: {len(shared) - len(unlike)}/{len(shared)}")
    a_means, b_means = _stage_means(a_shared), _stage_means(b_shared)
    stages = sorted(a_means.keys() | b_means.keys())
    if not any(m[1] for m in (*a_means.values(), *b_means.values())):
        return
    print("\nper episode (mean)   | A calls | A input | A output | B calls | B input | B output | B/A input")
    totals = [0.0] * 6
    for stage in [*stages, "all"]:
        if stage == "all":
            row = tuple(totals)
        else:
            row = (*a_means.get(stage, (0.0, 0.0, 0.0)), *b_means.get(stage, (0.0, 0.0, 0.0)))
            totals = [t + v for t, v in zip(totals, row, strict=True)]
        ratio = f"{row[4] / row[1]:.2f}" if row[1] else "n/a"
        print(
            f"{stage:<20} | {row[0]:7.1f} | {row[1]:7,.0f} | {row[2]:8,.0f} | {row[3]:7.1f} | {row[4]:7,.0f} | "
            f"{row[5]:8,.0f} | {ratio}"
        )


if __name__ == "__main__":
    main()
