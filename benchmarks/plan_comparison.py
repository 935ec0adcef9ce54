"""Methods side by side on the same scenarios: SR per cell, plan lengths, and a planner's time.

Reads bench run folders (or results.jsonl files) of different methods over the same
scenarios and prints, per grid cell, each method's SR, GC and PD; then, over the scenarios
both a method and the first one (the reference method, NeSyCR) specified with a plan that
converged symbolically, the ratio of their plan lengths (operators); and the classical
planner's seconds per episode where a method records them (LLM-DM's Fast Downward).
Usage (from the repository root):

    .venv/bin/python benchmarks/plan_comparison.py runs/nesycr runs/llm_dm runs/no_adaptation
    .venv/bin/python benchmarks/plan_comparison.py runs/nesycr-seed0,runs/nesycr-seed1 runs/llm_dm
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

from nesycr.bench.metrics import compute_metrics, scenario_of
from nesycr.bench.report import RunSummary, load_run
from nesycr.bench.results import EpisodeResult
from nesycr.vocabulary import AXIS_CATEGORY, DENSITIES

Key = tuple[str, int, int]


def _key(result: EpisodeResult) -> Key:
    config, episode = scenario_of(result)
    return config, episode, result.seed


def _plan_lengths(results: list[EpisodeResult]) -> dict[Key, int]:
    return {_key(r): int(r.adaptation["operators"]) for r in results if r.adaptation.get("converged")}


def _joined(spec: str) -> RunSummary:
    """One method's results from one folder, or from several (`a,b`: say seed 0 here, seed 1 there)."""
    parts = [load_run(Path(p)) for p in spec.split(",")]
    results = tuple(r for part in parts for r in part.results)
    keys = [(r.config, r.episode_id, r.seed, r.method) for r in results]
    if len(set(keys)) != len(keys):
        raise SystemExit(f"{spec}: the folders hold the same episode twice")
    return RunSummary("+".join(p.label for p in parts), results)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "runs", nargs="+", help="run folders, the first the reference method; a,b joins folders of one method"
    )
    args = parser.parse_args()
    runs = [_joined(spec) for spec in args.runs]
    names = [f"{r.label} ({r.results[0].method})" for r in runs]
    categories = sorted({AXIS_CATEGORY[r.axis] for r in runs[0].results})
    print("| cell | " + " | ".join(names) + " |")
    print("|---|" + "---|" * len(runs))
    for category in categories:
        for density in DENSITIES:
            cells = []
            for run in runs:
                m = run.cell(category, density)
                cells.append(f"SR {m.sr.percent(1)} GC {m.gc.percent(1)} PD {m.pd.percent(1)} (n {m.n})")
            print(f"| {category} {density} | " + " | ".join(cells) + " |")
    totals = [run.total for run in runs]
    print(
        "| all | "
        + " | ".join(f"SR {t.sr.percent(1)} GC {t.gc.percent(1)} PD {t.pd.percent(1)}" for t in totals)
        + " |"
    )
    print()
    reference = _plan_lengths(list(runs[0].results))
    print("| method | both converged | mean operators (method / reference) | ratio | planner s: median, mean, max |")
    print("|---|---:|---|---:|---|")
    for name, run in zip(names, runs, strict=True):
        mine = _plan_lengths(list(run.results))
        both = sorted(set(mine) & set(reference))
        planner = [float(r.adaptation["planner_seconds"]) for r in run.results if "planner_seconds" in r.adaptation]
        times = (
            f"{statistics.median(planner):.2f}, {statistics.fmean(planner):.2f}, {max(planner):.2f}" if planner else "-"
        )
        if not both:
            print(f"| {name} | 0 | - | - | {times} |")
            continue
        a = statistics.fmean(mine[k] for k in both)
        b = statistics.fmean(reference[k] for k in both)
        print(f"| {name} | {len(both)} | {a:.1f} / {b:.1f} | {a / b:.2f} | {times} |")
    failed = {name: compute_metrics(list(run.results)).errors for name, run in zip(names, runs, strict=True)}
    print()
    print("episodes with a recorded error: " + ", ".join(f"{n} {e}" for n, e in failed.items()))


if __name__ == "__main__":
    main()
