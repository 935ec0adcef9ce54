"""`nesycr report`: tables and plots from one or more run folders."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from nesycr.errors import NesycrError


def report_command(
    runs: Annotated[list[Path], typer.Argument(help="Run folders written by `nesycr bench`.")],
    out: Annotated[Path, typer.Option(help="Folder for report.md, report.csv and the plots.")] = Path("runs/report"),
    label: Annotated[list[str] | None, typer.Option(help="A label per run, in order (default: folder names).")] = None,
    merge: Annotated[
        bool, typer.Option("--merge", help="The folders are the shards of one run (`bench --shard K/N`): join them.")
    ] = False,
    html: Annotated[
        bool, typer.Option("--html", help="Also write index.html: the tables, the plots, failures linked by class.")
    ] = False,
) -> None:
    """Write the paper-layout SR/GC/PD table (Markdown, CSV) and plots for the given runs."""
    from nesycr.bench.report import by_method, load_run, merge_shards, write_report

    console = Console()
    labels = list(label or [])
    if merge and len(labels) > 1:
        raise typer.BadParameter(f"{len(labels)} labels for one merged run: give at most one")
    if labels and not merge and len(labels) != len(runs):
        raise typer.BadParameter(f"{len(labels)} labels for {len(runs)} runs: give one per run")
    try:
        if merge:
            summaries = [merge_shards([load_run(p) for p in runs], labels[0] if labels else None)]
        else:
            summaries = [load_run(p, labels[i] if labels else None) for i, p in enumerate(runs)]
        files = write_report([one for s in summaries for one in by_method(s)], out, page=html)
    except NesycrError as exc:
        console.print(f"[red]error:[/] {exc}")
        raise typer.Exit(2) from exc
    console.print(files["markdown"].read_text())
    for name, path in files.items():
        console.print(f"{name}: {path}")


def register(app: typer.Typer) -> None:
    app.command("report")(report_command)
