"""`nesycr run`: one episode through the whole pipeline, shown step by step."""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.syntax import Syntax
from rich.table import Table

from nesycr.cli.choices import (
    OFFLINE_METHODS,
    check_folder,
    check_method,
    check_reasoner,
    check_seconds,
    check_seed,
    parse_cell,
)
from nesycr.errors import NesycrError
from nesycr.methods.registry import method_names
from nesycr.vocabulary import Cell


def _job(
    config: Path | None,
    cell: Cell | None,
    episode: int | None,
    seed: int,
    method: str,
    reasoner: str,
    options: dict[str, Any],
    out: Path,
    demo_dir: Path | None,
    video: bool,
    perturb: str | None,
) -> Any:
    from nesycr.bench.defaults import DEFAULT_CONFIG_NAME, DEFAULT_EPISODE
    from nesycr.bench.jobs import EpisodeJob, Video
    from nesycr.env.config import load_config_file, parse_config

    if config is None:
        if episode is not None:
            raise typer.BadParameter("--episode needs --config (the default scenario is a single episode)")
        loaded = parse_config([DEFAULT_EPISODE], name=DEFAULT_CONFIG_NAME, source="the built-in scenario")
    else:
        loaded = load_config_file(config, cell=cell)
    chosen = loaded.episodes[0] if episode is None else loaded.episode(episode)
    return EpisodeJob.of(
        loaded,
        chosen,
        seed=seed,
        method=method,
        reasoner=reasoner,
        reasoner_options=options,
        demo_dir=str(demo_dir) if demo_dir else None,
        artifacts_dir=str(out),
        video=Video.ON if video else Video.OFF,
        perturbation=perturb,
    )


def _procedure_diff(before: list[str], after: list[str]) -> str:
    lines = difflib.unified_diff(before, after, "demonstrated", "adapted", lineterm="", n=1000)
    return "\n".join(list(lines)[2:]) or "(unchanged)"


def show(console: Console, run: Any) -> None:
    """Print the demonstrated vs adapted procedure, each exploration, the program and the outcome."""
    spec = run.specification
    demo = run.demonstration
    if demo is not None:
        console.rule("[bold]Demonstration")
        console.print(f"instruction: {demo.instruction}")
        console.print(
            f"source robot: {demo.embodiment.value}; {len(demo.keyframes)} keyframes; "
            f"expert {'succeeded' if demo.result.success else 'FAILED'}"
        )
    if spec is not None:
        console.rule("[bold]Counterfactual adaptation")
        console.print(
            f"target robot: {spec.embodiment.value}; budget {spec.budget_used}/{spec.budget}; "
            f"{'converged' if spec.converged else 'did NOT converge'}"
        )
        for step in spec.trace:
            where = f"action {step.failing_index} {step.failing}" if step.failing is not None else "goal"
            console.print(f"[bold]#{step.iteration}[/] inconsistent at {where}")
            for lit in step.violated:
                console.print(f"    violated: {lit}")
            for lit in step.unmet_goal:
                console.print(f"    unmet goal: {lit}")
            if step.patch is not None:
                console.print("    patch:")
                for line in ("<<<<<<< SEARCH", step.patch.search, "=======", step.patch.replace, ">>>>>>> REPLACE"):
                    for text in line.splitlines() or [""]:
                        console.print(f"      {text}", markup=False, highlight=False)
            console.print(f"    verdict: {step.verdict}")
        console.rule("[bold]Procedure: demonstrated → adapted")
        demonstrated = [op.name for op in spec.demonstrated]
        console.print(_procedure_diff(demonstrated, [op.name for op in spec.procedure]), markup=False, highlight=False)
    if run.program is not None:
        console.rule("[bold]Program")
        console.print(Syntax(run.program.source, "python", line_numbers=True, word_wrap=True))
    console.rule("[bold]Outcome")
    if run.outcome is not None:
        console.print(
            f"policy: {run.outcome.status} ({len(run.outcome.api_calls)} API calls) {run.outcome.message}", markup=False
        )
    for err in run.errors:
        console.print(f"[red]error[/] in {err.stage}: {err.kind}: {err.message}", highlight=False)
    result = run.result
    table = Table("subtask", "outcome")
    for sub in result.subtasks:
        table.add_row(sub.task, sub.outcome)
    console.print(table)
    from nesycr.bench.metrics import normalised_edit_distance

    pd = normalised_edit_distance(result.goal_sequence, result.demo_goal_sequence or result.goal_label)
    console.print(
        f"SR {int(result.success)}  GC {result.goal_condition:.2f}  "
        f"PD {pd:.2f}   achieved: {' → '.join(result.goal_sequence) or '-'}"
    )
    t = result.timings
    console.print(
        f"time: reasoner {t.get('reasoner', 0):.2f}s, symbolic {t.get('symbolic', 0):.3f}s, "
        f"simulation {t.get('simulation', 0):.2f}s, "
        + (f"films {t['video']:.2f}s, " if "video" in t else "")
        + f"total {t.get('total', 0):.2f}s"
    )


def run_command(
    config: Annotated[Path | None, typer.Option(help="A config file (reference format); default: built-in.")] = None,
    category: Annotated[
        str | None, typer.Option(help="The grid cell of --config, e.g. comb_low (default: from its name or episodes).")
    ] = None,
    episode: Annotated[int | None, typer.Option(help="episode_id within --config (default: its first).")] = None,
    seed: Annotated[int, typer.Option(help="Scene seed.")] = 0,
    method: Annotated[
        str,
        typer.Option(help=f"One of {', '.join(method_names())}; only {', '.join(OFFLINE_METHODS)} run offline."),
    ] = "nesycr",
    reasoner: Annotated[str, typer.Option(help="offline (default, no network) or llm.")] = "offline",
    model: Annotated[
        str | None,
        typer.Option(help="Model name for --reasoner llm; 'standin' is the offline reasoner answering the prompts."),
    ] = None,
    base_url: Annotated[str | None, typer.Option(help="OpenAI-compatible endpoint for --reasoner llm.")] = None,
    cache_dir: Annotated[Path | None, typer.Option(help="LLM response cache folder.")] = None,
    replay: Annotated[bool, typer.Option(help="Answer LLM calls from the cache only; fail on a miss.")] = False,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("runs/demo"),
    demo_dir: Annotated[Path | None, typer.Option(help="Reuse/record demonstrations here.")] = None,
    time_limit: Annotated[float | None, typer.Option(help="Seconds the episode may take in all.")] = None,
    video: Annotated[
        bool, typer.Option(help="Film the demonstration and the program (MP4, front and overview cameras).")
    ] = True,
    perturb: Annotated[
        str | None, typer.Option(help="drop=R or noise=R: perturb the demonstration's scene graphs (Table 12).")
    ] = None,
) -> None:
    """Record (or load) the demonstration, adapt it to the target, write the program, run it, judge it."""
    from nesycr.bench.episode import execute_episode
    from nesycr.bench.runner import EpisodeTimeout
    from nesycr.bench.runner import time_limit as time_limit_of
    from nesycr.methods.registry import make_method
    from nesycr.reasoning.registry import make_reasoner

    console = Console()
    check_method(method)
    check_reasoner(reasoner)
    check_seed(seed, "--seed")
    if time_limit is not None:
        check_seconds(time_limit, "--time-limit")
    check_folder(out, "--out")
    if demo_dir is not None:
        check_folder(demo_dir, "--demo-dir")
    cell = parse_cell(category)
    options: dict[str, Any] = {}
    if model is not None:
        options["model"] = model
    if base_url is not None:
        options["base_url"] = base_url
    if cache_dir is not None:
        options["cache_dir"] = str(cache_dir)
    if replay:
        options["cache_mode"] = "replay"
    try:
        # a missing key, a bad setting or a method that cannot run with this reasoner fails here, before any work
        make_method(method, reasoner=make_reasoner(reasoner, **options))
        job = _job(config, cell, episode, seed, method, reasoner, options, out, demo_dir, video, perturb)
        films = ", filming" if video else ""
        working = console.status(f"running the episode (demonstration, adaptation, synthesis, execution{films})...")
        with working, time_limit_of(time_limit):
            run = execute_episode(job, render=True)
    except EpisodeTimeout:
        console.print(f"[red]error:[/] the episode ran past --time-limit {time_limit:g} s and was stopped")
        raise typer.Exit(2) from None
    except NesycrError as exc:
        console.print(f"[red]error:[/] {exc}")
        raise typer.Exit(2) from exc
    show(console, run)
    films = ", demonstration_*.mp4, execution_*.mp4" if video else ""
    console.print(
        f"written to {out}/: index.html (open it), specification.json, program.py, result.json, outcome.json, "
        f"before_*.png, after_*.png{films}"
    )
    if run.result is None or not run.result.success:
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    app.command("run")(run_command)
