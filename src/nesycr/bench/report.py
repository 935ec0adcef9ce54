"""Reports in the paper's layout: rows are the domain-factor categories, columns the complexity
levels, and each cell gives SR, GC and PD; several runs stand one beside another."""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from nesycr.bench.metrics import Metrics, compute_metrics
from nesycr.bench.results import EpisodeResult, read_results
from nesycr.bench.shards import check_mergeable
from nesycr.env.variation import describe as describe_variation
from nesycr.errors import BenchError
from nesycr.vocabulary import AXIS_CATEGORY, CATEGORIES, DENSITIES, DENSITY_LABEL

TIME_KEYS = ("reasoner", "symbolic", "simulation")


@dataclass(frozen=True)
class RunSummary:
    label: str
    results: tuple[EpisodeResult, ...]
    folder: Path | None = None
    """The run folder, where the pages of failing episodes are (None for a bare results file)."""
    settings: Mapping[str, Any] = field(default_factory=dict)
    """Its run.json (empty for a bare results file)."""
    shards: tuple[RunSummary, ...] = ()
    """For a merged run: the shard runs it joins, each with its own folder."""

    def cell(self, category: str, density: str) -> Metrics:
        return compute_metrics(
            [r for r in self.results if AXIS_CATEGORY.get(r.axis) == category and r.density == density]
        )

    def row_total(self, category: str) -> Metrics:
        return compute_metrics([r for r in self.results if AXIS_CATEGORY.get(r.axis) == category])

    @property
    def total(self) -> Metrics:
        return compute_metrics(self.results)

    def mean_seconds(self) -> dict[str, float]:
        n = max(len(self.results), 1)
        return {k: sum(r.timings.get(k, 0.0) for r in self.results) / n for k in (*TIME_KEYS, "total")}


def load_run(path: Path, label: str | None = None) -> RunSummary:
    results_file = path / "results.jsonl" if path.is_dir() else path
    if not results_file.exists():
        raise BenchError(f"no results at {results_file}: pass a run folder written by `nesycr bench`")
    results, _ = read_results(results_file)
    if not results:
        raise BenchError(
            f"{results_file} holds no episode results: pass a run folder (or its results.jsonl) written by "
            "`nesycr bench` that has finished at least one episode"
        )
    folder = path if path.is_dir() else None
    settings: dict[str, Any] = {}
    if folder is not None and (folder / "run.json").is_file():
        try:
            settings = json.loads((folder / "run.json").read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise BenchError(f"{folder / 'run.json'} cannot be read ({exc}); it is not a run's settings") from None
    return RunSummary(label or (path.name if path.is_dir() else path.stem), tuple(results), folder, settings)


def merge_shards(shards: Sequence[RunSummary], label: str | None = None) -> RunSummary:
    """The shards of one run as that run: refused unless they are exactly its N shards, alike in every setting."""
    check_mergeable([(str(s.folder or s.label), s.settings) for s in shards])
    results = tuple(r for s in shards for r in s.results)
    keys = [(r.config, r.episode_id, r.seed, r.method) for r in results]
    if len(set(keys)) != len(keys):
        raise BenchError("two shards hold the same episode; they are not shards of one run")
    methods = "+".join(shards[0].settings.get("method", ())) or shards[0].label
    name = label or f"{methods} ({len(shards)} shards merged)"
    return RunSummary(name, results, None, shards[0].settings, tuple(shards))


ITERATIVE_METHODS = ("critic_v", "statler", "llm_dm", "nesycr")
"""The methods Table 13 compares: those that loop over VLM calls (and, for two, the symbolic tool)."""


def by_method(run: RunSummary) -> tuple[RunSummary, ...]:
    """A run that evaluated several methods (`bench --method a,b`), as one summary per method, in run order."""
    methods = list(dict.fromkeys(r.method for r in run.results))
    if len(methods) < 2:
        return (run,)
    return tuple(
        RunSummary(
            f"{run.label}/{m}" if run.label not in methods else m,
            tuple(r for r in run.results if r.method == m),
            run.folder,
            run.settings,
            run.shards,
        )
        for m in methods
    )


def time_split_table(runs: Sequence[RunSummary]) -> list[str]:
    """Table 13's layout: mean VLM (reasoner) and symbolic seconds per episode, for the iterative methods."""
    rows = [r for r in runs if {x.method for x in r.results} & set(ITERATIVE_METHODS)]
    if not rows:
        return []
    lines = [
        "| Run | VLM (s) | Symbolic (s) | Total (s) | of which planner (s) | episodes |",
        "|---|---|---|---|---|---|",
    ]
    for run in rows:
        seconds = run.mean_seconds()
        n = max(len(run.results), 1)
        planner = sum(float(r.adaptation.get("planner_seconds", 0.0)) for r in run.results) / n
        vlm, symbolic = seconds["reasoner"], seconds["symbolic"]
        lines.append(
            f"| {run.label} | {vlm:.2f} | {symbolic:.2f} | {vlm + symbolic:.2f} | {planner:.2f} | {len(run.results)} |"
        )
    return [
        *lines,
        "",
        "Seconds per episode, mean; Total is VLM + symbolic, as in Table 13 (simulation and rendering apart). "
        "The symbolic time includes LLM-DM's Fast Downward.",
    ]


def markdown_table(runs: Sequence[RunSummary]) -> str:
    header = ["Category", "Run"]
    for d in DENSITIES:
        header += [f"{DENSITY_LABEL[d]} SR", f"{DENSITY_LABEL[d]} GC", f"{DENSITY_LABEL[d]} PD"]
    header += ["n"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for category in CATEGORIES:
        for run in runs:
            row = [category, run.label]
            for d in DENSITIES:
                m = run.cell(category, d)
                row += [m.sr.percent(), m.gc.percent(), m.pd.percent()]
            row.append(str(run.row_total(category).n))
            lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    lines.append("| Run | SR | GC | PD | PD (reference variant) | episodes | with errors |")
    lines.append("|---|---|---|---|---|---|---|")
    for run in runs:
        t = run.total
        lines.append(
            f"| {run.label} | {t.sr.percent()} | {t.gc.percent()} | {t.pd.percent()} | "
            f"{t.pd_reference.percent()} | {t.n} | {t.errors} |"
        )
    lines.append("")
    lines.append(
        "SR, GC, PD in percent, mean ± standard error over episodes (each episode's seeds averaged first). "
        "PD is over successful episodes against the demonstrated achievement order (lower is better); the "
        "reference variant is over all episodes against the goal label."
    )
    lines += ["", *seed_table(runs)]
    split = time_split_table(runs)
    if split:
        lines += ["", *split]
    if any(r.perturbation for run in runs for r in run.results):
        lines += ["", *perturbation_table(runs)]
    tokens = token_table(runs)
    if tokens:
        lines += ["", *tokens]
    return "\n".join(lines) + "\n"


def token_table(runs: Sequence[RunSummary]) -> list[str]:
    """What the model was sent and answered, per stage: mean calls and tokens per episode.

    Only runs whose reasoner counted tokens (the VLM path, the stand-in included) have rows;
    an episode that never called a stage counts as zero for it, so a row sums to the episode's cost.
    """
    lines = ["| Run | stage | calls | input tokens | output tokens |", "|---|---|---|---|---|"]
    rows = 0
    for run in runs:
        n = max(len(run.results), 1)
        usage = [u for r in run.results for u in r.reasoner_usage.values()]
        if not any(u.input_tokens or u.output_tokens for u in usage):
            continue  # the offline reasoner counts calls, not tokens
        stages = sorted({s for r in run.results for s in r.reasoner_usage})
        totals = [0.0, 0.0, 0.0]
        for stage in stages:
            used = [r.reasoner_usage[stage] for r in run.results if stage in r.reasoner_usage]
            means = (
                sum(u.calls for u in used) / n,
                sum(u.input_tokens for u in used) / n,
                sum(u.output_tokens for u in used) / n,
            )
            totals = [t + m for t, m in zip(totals, means, strict=True)]
            lines.append(f"| {run.label} | {stage} | {means[0]:.1f} | {means[1]:,.0f} | {means[2]:,.0f} |")
            rows += 1
        if stages:
            lines.append(f"| {run.label} | all | {totals[0]:.1f} | {totals[1]:,.0f} | {totals[2]:,.0f} |")
    if not rows:
        return []
    return [*lines, "", "Per episode, mean over the run's episodes; tokens as the endpoint reported them."]


def perturbation_table(runs: Sequence[RunSummary]) -> list[str]:
    """Table 12's layout: each run under each scene-graph perturbation it was run with."""
    lines = ["| Run | scene graph | SR | GC | PD | episodes |", "|---|---|---|---|---|---|"]
    for run in runs:
        for kind in sorted({r.perturbation for r in run.results}):
            m = compute_metrics([r for r in run.results if r.perturbation == kind])
            lines.append(
                f"| {run.label} | {kind or 'as observed'} | {m.sr.percent()} | {m.gc.percent()} | "
                f"{m.pd.percent()} | {m.n} |"
            )
    return [*lines, "", "drop=R removes a share R of the demonstration's relations, noise=R adds as many wrong ones."]


def seed_rows(runs: Sequence[RunSummary]) -> list[tuple[str, int, str, int]]:
    """(run, seed, SR, episodes) for every run under each of its seeds."""
    rows = []
    for run in runs:
        for seed in sorted({r.seed for r in run.results}):
            m = compute_metrics([r for r in run.results if r.seed == seed])
            rows.append((run.label, seed, m.sr.percent(), m.n))
    return rows


def seed_table(runs: Sequence[RunSummary]) -> list[str]:
    """SR of every run under each of its seeds, and what a seed varies."""
    lines = ["| Run | seed | SR | episodes |", "|---|---|---|---|"]
    lines += [f"| {label} | {seed} | {sr} | {n} |" for label, seed, sr, n in seed_rows(runs)]
    return [*lines, "", f"What varies: {describe_variation()}."]


def csv_table(runs: Sequence[RunSummary]) -> str:
    out = io.StringIO()
    writer = csv.writer(out)
    writer.writerow(["run", "category", "density", "metric", "mean", "stderr", "n"])
    for run in runs:
        for category in CATEGORIES:
            for d in DENSITIES:
                m = run.cell(category, d)
                for name, est in (("SR", m.sr), ("GC", m.gc), ("PD", m.pd), ("PD_reference", m.pd_reference)):
                    writer.writerow([run.label, category, d, name, est.mean, est.stderr, est.n])
    return out.getvalue()


def plot_success(runs: Sequence[RunSummary], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(CATEGORIES), figsize=(13, 4), sharey=True)
    width = 0.8 / max(len(runs), 1)
    for ax, category in zip(axes, CATEGORIES, strict=True):
        for i, run in enumerate(runs):
            cells = [run.cell(category, d).sr for d in DENSITIES]
            xs = [j + i * width for j in range(len(DENSITIES))]
            ax.bar(
                xs,
                [100 * (c.mean or 0.0) for c in cells],
                width,
                yerr=[100 * (c.stderr or 0.0) for c in cells],
                label=run.label,
                capsize=3,
            )
        ax.set_title(category)
        ax.set_xticks([j + width * (len(runs) - 1) / 2 for j in range(len(DENSITIES))])
        ax.set_xticklabels([DENSITY_LABEL[d] for d in DENSITIES])
        ax.set_ylim(0, 105)
    axes[0].set_ylabel("SR (%)")
    axes[-1].legend(loc="lower right")
    fig.suptitle("Success rate by category and complexity")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_times(runs: Sequence[RunSummary], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    bottoms = [0.0] * len(runs)
    labels = [r.label for r in runs]
    for key in TIME_KEYS:
        values = [r.mean_seconds()[key] for r in runs]
        ax.bar(labels, values, bottom=bottoms, label=key)
        bottoms = [b + v for b, v in zip(bottoms, values, strict=True)]
    ax.set_ylabel("seconds per episode (mean)")
    ax.set_title("Where the time goes")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_report(runs: Sequence[RunSummary], out: Path, *, page: bool = False) -> dict[str, Path]:
    """report.md, report.csv and the plots; with `page`, also index.html (`nesycr.bench.report_page`)."""
    if not runs:
        raise BenchError("no runs to report: pass at least one run folder")
    out.mkdir(parents=True, exist_ok=True)
    files = {
        "markdown": out / "report.md",
        "csv": out / "report.csv",
        "success_plot": out / "success.png",
        "time_plot": out / "time.png",
    }
    files["markdown"].write_text(markdown_table(runs))
    files["csv"].write_text(csv_table(runs))
    plot_success(runs, files["success_plot"])
    plot_times(runs, files["time_plot"])
    if page:
        from nesycr.bench.report_page import report_page  # it imports this module

        files["page"] = out / "index.html"
        files["page"].write_text(report_page(runs, files, out), encoding="utf-8")
    return files
