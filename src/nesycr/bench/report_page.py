"""The report as one local HTML page: the paper-layout tables, the plots, and every failure by class.

`nesycr report ... --html` writes it as `index.html` beside report.md and the plots. A
failing episode is listed under its class (the stage and kind of its first error, or the
judge's verdict when the program ran to its end) and links to the page `nesycr bench` kept
for it in `<run>/episodes/`. Links are relative, so the report folder and the run folders
can move together.
"""

from __future__ import annotations

import html
import os
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path

from nesycr.bench.plan import episode_page_folder
from nesycr.bench.report import RunSummary, seed_rows
from nesycr.bench.results import EpisodeResult
from nesycr.vocabulary import CATEGORIES, DENSITIES, DENSITY_LABEL

STYLE = """
body { font: 14px/1.45 system-ui, sans-serif; margin: 2em auto; max-width: 80em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.15em; margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: .5em 0; } td, th { padding: .2em .6em; border: 1px solid #ddd; }
td.n { text-align: right; font-variant-numeric: tabular-nums; } img { max-width: 100%; }
.plots { display: grid; grid-template-columns: 3fr 2fr; gap: 1em; align-items: start; } figure { margin: 0; }
.why { color: #555; font-size: .92em; } h3 { font-size: 1em; margin-top: 1.4em; }
"""

JUDGED = "judge: a subtask was not achieved"
"""The class of a failure with no error: the program ran to its end and the checks said no."""


def failure_class(result: EpisodeResult) -> str:
    """Stage and kind of the episode's first error (the earliest cause), else the judge's verdict."""
    if result.errors:
        first = result.errors[0]
        return f"{first.stage}: {first.kind}"
    return JUDGED


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def _metrics_table(runs: Sequence[RunSummary]) -> str:
    head = "".join(f"<th colspan='3'>{_e(DENSITY_LABEL[d])}</th>" for d in DENSITIES)
    sub = "<th>SR</th><th>GC</th><th>PD</th>" * len(DENSITIES)
    rows = []
    for category in CATEGORIES:
        for run in runs:
            cells = "".join(
                f"<td class='n'>{m.sr.percent()}</td><td class='n'>{m.gc.percent()}</td>"
                f"<td class='n'>{m.pd.percent()}</td>"
                for m in (run.cell(category, d) for d in DENSITIES)
            )
            n = run.row_total(category).n
            rows.append(f"<tr><td>{_e(category)}</td><td>{_e(run.label)}</td>{cells}<td class='n'>{n}</td></tr>")
    totals = "".join(
        f"<tr><td>{_e(run.label)}</td><td class='n'>{t.sr.percent()}</td><td class='n'>{t.gc.percent()}</td>"
        f"<td class='n'>{t.pd.percent()}</td><td class='n'>{t.n}</td><td class='n'>{t.errors}</td></tr>"
        for run, t in ((run, run.total) for run in runs)
    )
    return (
        f"<table><tr><th rowspan='2'>Category</th><th rowspan='2'>Run</th>{head}<th rowspan='2'>n</th></tr>"
        f"<tr>{sub}</tr>{''.join(rows)}</table>"
        "<table><tr><th>Run</th><th>SR</th><th>GC</th><th>PD</th><th>episodes</th><th>with errors</th></tr>"
        f"{totals}</table><p class='why'>Percent, mean ± standard error over episodes (each episode's seeds "
        "averaged first); PD over successful episodes, lower is better.</p>"
    )


def _page_link(run: RunSummary, result: EpisodeResult, out: Path) -> str:
    folders = [s.folder for s in run.shards] if run.shards else [run.folder]
    for folder in folders:
        if folder is None:
            continue
        where = episode_page_folder(folder / "episodes", result.config, result.episode_id, result.seed, result.method)
        page = where / "index.html"
        if page.is_file():
            return f"<a href='{_e(Path(os.path.relpath(page, out)).as_posix())}'>page</a>"
    return "<span class='why'>no page kept</span>"


def _failures(runs: Sequence[RunSummary], out: Path) -> str:
    parts = ["<h2>Failures by class</h2>"]
    for run in runs:
        failed = [r for r in run.results if not r.success]
        parts.append(f"<h3>{_e(run.label)}: {len(failed)} of {len(run.results)} episodes failed</h3>")
        by_class: dict[str, list[EpisodeResult]] = defaultdict(list)
        for result in failed:
            by_class[failure_class(result)].append(result)
        for name, results in sorted(by_class.items(), key=lambda item: (-len(item[1]), item[0])):
            rows = []
            for r in sorted(results, key=lambda r: (r.config, r.episode_id, r.seed)):
                outcomes = ", ".join(f"{s.task} {s.outcome}" for s in r.subtasks)
                message = r.errors[0].message if r.errors else ""
                shown = message if len(message) <= 240 else message[:237] + "..."
                rows.append(
                    f"<tr><td>{_e(r.config)}</td><td class='n'>{r.episode_id}</td><td class='n'>{r.seed}</td>"
                    f"<td>{_e(outcomes)}</td><td class='why'>{_e(shown)}</td><td>{_page_link(run, r, out)}</td></tr>"
                )
            parts.append(
                f"<p><b>{_e(name)}</b> ({len(results)})</p><table><tr><th>config</th><th>episode</th><th>seed</th>"
                f"<th>subtasks</th><th>message</th><th></th></tr>{''.join(rows)}</table>"
            )
    return "".join(parts)


def report_page(runs: Sequence[RunSummary], files: dict[str, Path], out: Path) -> str:
    """The page's HTML; `files` are the report's own files in `out` (the plots are shown)."""
    seeds = "".join(
        f"<tr><td>{_e(label)}</td><td class='n'>{seed}</td><td class='n'>{sr}</td><td class='n'>{n}</td></tr>"
        for label, seed, sr, n in seed_rows(runs)
    )
    plots = "".join(
        f"<figure><img src='{_e(files[key].name)}' alt='{_e(key)}'></figure>"
        for key in ("success_plot", "time_plot")
        if key in files
    )
    links = "".join(f"<li><a href='{_e(p.name)}'>{_e(p.name)}</a></li>" for k, p in files.items() if k != "page")
    return (
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>"
        f"<title>nesycr report: {_e(', '.join(r.label for r in runs))}</title><style>{STYLE}</style></head><body>"
        f"<h1>Report: {_e(', '.join(r.label for r in runs))}</h1>"
        f"<h2>SR, GC and PD by category and complexity</h2>{_metrics_table(runs)}"
        f"<h2>SR per seed</h2><table><tr><th>Run</th><th>seed</th><th>SR</th><th>episodes</th></tr>{seeds}</table>"
        f"<h2>Plots</h2><div class='plots'>{plots}</div>{_failures(runs, out)}"
        f"<h2>Files</h2><ul>{links}</ul></body></html>\n"
    )
