"""`nesycr bench`: many episodes in parallel, resumable, one JSON line each."""

from __future__ import annotations

import math
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from nesycr.bench.defaults import DEFAULT_EPISODE_TIMEOUT
from nesycr.cli.choices import (
    check_folder,
    check_reasoner,
    check_seconds,
    check_seed,
    model_folder,
    parse_cell,
    parse_ints,
    parse_methods,
    parse_models,
)
from nesycr.errors import NesycrError


@contextmanager
def _environment(values: dict[str, str]) -> Iterator[None]:
    """These environment variables while the run lasts (its worker processes inherit them), then as before."""
    saved = {k: os.environ.get(k) for k in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def bench_command(
    method: Annotated[
        str,
        typer.Option(help="Method(s) to evaluate on the same scenarios: a name, a comma-separated list, or all."),
    ] = "nesycr",
    configs: Annotated[
        Path | None, typer.Option(help="A folder of reference-format config files, or one file.")
    ] = None,
    category: Annotated[
        str | None,
        typer.Option(help="The grid cell of a --configs file, e.g. obst_low (default: from its name or episodes)."),
    ] = None,
    grid: Annotated[bool, typer.Option(help="Use our generated grid of 220 configurations.")] = False,
    grid_seed: Annotated[int, typer.Option(help="Seed of the generated grid.")] = 0,
    seeds: Annotated[str, typer.Option(help="Scene seeds, comma-separated.")] = "0,1",
    episodes: Annotated[str | None, typer.Option(help="Only these episode ids, comma-separated.")] = None,
    workers: Annotated[int, typer.Option(help="Worker processes (default: one per core; 0 runs inline).")] = -1,
    out: Annotated[Path, typer.Option(help="Run folder (results.jsonl, run.json, demos).")] = Path("runs/bench"),
    resume: Annotated[bool, typer.Option(help="Continue a run that was stopped.")] = False,
    episode_timeout: Annotated[
        float, typer.Option(help="Seconds before a hung episode is stopped and recorded as failed.")
    ] = DEFAULT_EPISODE_TIMEOUT,
    time_limit: Annotated[
        float | None,
        typer.Option(help="Seconds for the whole run: no episode starts after them; --resume continues."),
    ] = None,
    reasoner: Annotated[str, typer.Option(help="offline or llm.")] = "offline",
    model: Annotated[
        str | None,
        typer.Option(
            help="Model for --reasoner llm; several, comma-separated, run one after another (Table 11); "
            "'standin' is the offline reasoner answering the rendered prompts."
        ),
    ] = None,
    base_url: Annotated[str | None, typer.Option(help="OpenAI-compatible endpoint for --reasoner llm.")] = None,
    cache_dir: Annotated[Path | None, typer.Option(help="LLM response cache folder.")] = None,
    replay: Annotated[bool, typer.Option(help="Answer LLM calls from the cache only; fail on a miss.")] = False,
    demo_dir: Annotated[
        Path | None, typer.Option(help="Cache of source demonstrations (default: <out>/demos).")
    ] = None,
    video: Annotated[
        str, typer.Option(help="off, or failures: film each failing episode beside its page in <out>/episodes.")
    ] = "off",
    perturb: Annotated[
        str | None,
        typer.Option(help="drop=R or noise=R: remove, or add wrong, relations in the demonstration (Table 12)."),
    ] = None,
    concurrency: Annotated[
        int | None,
        typer.Option(help="Episodes in flight at once (default: one per worker); above the workers, in threads."),
    ] = None,
    max_rpm: Annotated[
        float | None, typer.Option(help="Requests per minute the whole run may send to the model.")
    ] = None,
    max_tpm: Annotated[
        float | None, typer.Option(help="Tokens per minute the whole run may spend (input and output).")
    ] = None,
    executor: Annotated[
        str, typer.Option(help="pool (worker processes here) or ray (Ray tasks; pip install 'nesycr\\[ray]').")
    ] = "pool",
    address: Annotated[
        str | None, typer.Option(help="With --executor ray: the cluster to join (default: start a local one).")
    ] = None,
    shard: Annotated[
        str | None,
        typer.Option(help="K/N: run only every N-th episode, from the K-th (merge with `nesycr report --merge`)."),
    ] = None,
) -> None:
    """Evaluate a method on reference configs or our grid; SR/GC/PD with `nesycr report`."""
    arguments = dict(locals())
    from nesycr.bench.jobs import Video
    from nesycr.bench.metrics import compute_metrics
    from nesycr.bench.perturbation import parse_perturbation
    from nesycr.bench.plan import load_configs, plan_jobs
    from nesycr.bench.runner import run_bench
    from nesycr.bench.shards import parse_shard
    from nesycr.methods.registry import make_method
    from nesycr.reasoning.registry import make_reasoner

    console = Console()
    if grid == (configs is not None):
        raise typer.BadParameter("give exactly one of --configs FOLDER and --grid")
    check_reasoner(reasoner)
    methods = parse_methods(method, reasoner)
    check_seconds(episode_timeout, "--episode-timeout")
    if time_limit is not None:
        check_seconds(time_limit, "--time-limit")
    seed_list = [check_seed(s, "--seeds") for s in parse_ints(seeds, "--seeds")]
    if not seed_list:
        raise typer.BadParameter("--seeds names no seed; give at least one, e.g. --seeds 0")
    wanted = parse_ints(episodes, "--episodes") if episodes else None
    check_folder(out, "--out")
    if demo_dir is not None:
        check_folder(demo_dir, "--demo-dir")
    cell = parse_cell(category)
    if concurrency is not None and concurrency < 1:
        raise typer.BadParameter(f"--concurrency {concurrency}: give 1 or more episodes in flight")
    for value, name in ((max_rpm, "--max-rpm"), (max_tpm, "--max-tpm")):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise typer.BadParameter(f"{name} must be a positive number per minute, got {value}")
    if executor not in ("pool", "ray"):
        raise typer.BadParameter(f"--executor {executor!r}: give pool or ray")
    if address is not None and executor != "ray":
        raise typer.BadParameter("--address is the Ray cluster to join: it goes with --executor ray")
    if video not in (Video.OFF, Video.FAILURES):
        raise typer.BadParameter(f"--video {video!r}: give off or failures (`nesycr run` films its one episode)")
    models = parse_models(model) if model else []
    if len(models) > 1:
        if reasoner != "llm":
            raise typer.BadParameter("several --model names compare models (Table 11): they need --reasoner llm")
        # Table 11: a run folder per model over the same scenarios and demonstrations, each model its own cache
        console.print(f"{len(models)} models, a run folder each in {out}: {', '.join(models)}")
        for name in models:
            folder = model_folder(name)
            console.rule(name)
            bench_command(
                **{
                    **arguments,
                    "model": name,
                    "out": out / folder,
                    "cache_dir": cache_dir / folder if cache_dir is not None else None,
                    "demo_dir": demo_dir or out / "demos",
                }
            )
        console.print(f"compare them: nesycr report {' '.join(str(out / model_folder(m)) for m in models)}")
        return
    options: dict[str, str] = {k: v for k, v in (("model", model), ("base_url", base_url)) if v is not None}
    if cache_dir is not None:
        options["cache_dir"] = str(cache_dir)
    if replay:
        options["cache_mode"] = "replay"
    # the run's request budget and a 429's back-off, shared by every episode through one file in the run folder
    budget = {
        "NESYCR_LLM_MAX_RPM": max_rpm,
        "NESYCR_LLM_MAX_TPM": max_tpm,
        "NESYCR_LLM_RATE_FILE": out / "llm-rate.json",
    }
    with _environment({k: str(v) for k, v in budget.items() if v is not None}):
        try:
            # a missing key, a bad setting or a method that cannot run with this reasoner fails here, before any work
            for name in methods:
                make_method(name, reasoner=make_reasoner(reasoner, **options))
            if perturb is not None:
                perturb = str(parse_perturbation(perturb))
            files = load_configs(configs, grid_seed=grid_seed, cell=cell)
            per_method = [
                plan_jobs(
                    files,
                    seeds=seed_list,
                    method=name,
                    reasoner=reasoner,
                    reasoner_options=options,
                    demo_dir=demo_dir or out / "demos",
                    pages_dir=out / "episodes",
                    video=Video(video),
                    perturbation=perturb,
                    episodes=wanted,
                )
                for name in methods
            ]
            # scenario by scenario, every method in turn: each demonstration is recorded once, then read from the cache
            jobs = [job for same_scenario in zip(*per_method, strict=True) for job in same_scenario]
            if not jobs:
                ids = sorted({e.episode_id for f in files for e in f.episodes})
                shown = ", ".join(map(str, ids[:10])) + (", ..." if len(ids) > 10 else "")
                raise typer.BadParameter(f"--episodes {episodes} selects no episode; the configs' ids are {shown}")
            part = parse_shard(shard) if shard is not None else None
            n_workers = (os.cpu_count() or 1) if workers < 0 else workers
            share = f" (shard {part}: {len(part.select(jobs))} of {len(jobs)})" if part is not None else ""
            where = f"{n_workers} worker(s)" if executor == "pool" else f"Ray at {address or 'a local cluster'}"
            console.print(f"{len(jobs)} episodes{share}, {where}, results in {out}/results.jsonl")
            results = run_bench(
                jobs,
                out,
                workers=n_workers,
                resume=resume,
                episode_timeout=episode_timeout,
                time_limit_s=time_limit,
                shard=part,
                executor=executor,
                address=address,
                concurrency=concurrency,
            )
        except NesycrError as exc:
            console.print(f"[red]error:[/] {exc}")
            raise typer.Exit(2) from exc
    for name in methods:
        m = compute_metrics([r for r in results if r.method == name])
        who = f"{name}: " if len(methods) > 1 else ""
        console.print(f"{who}SR {m.sr.percent()}  GC {m.gc.percent()}  PD {m.pd.percent()}  ({m.n} episodes)")


def register(app: typer.Typer) -> None:
    app.command("bench")(bench_command)
