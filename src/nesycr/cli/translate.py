"""`nesycr translate`: Table 10, a VLM's symbolic states from the views against the observer's."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from nesycr.cli.choices import check_folder, check_seed, model_folder, parse_cell, parse_ints, parse_models
from nesycr.cli.collect import parse_sides
from nesycr.errors import NesycrError

TABLE_FILE = "table10.md"


def translate_command(
    configs: Annotated[Path, typer.Option(help="A folder of reference-format config files, or one file.")],
    model: Annotated[str, typer.Option(help="The model(s), comma-separated: a row each, each its own cache.")],
    category: Annotated[
        str | None, typer.Option(help="The grid cell of a --configs file (default: from its name or episodes).")
    ] = None,
    episodes: Annotated[str | None, typer.Option(help="Only these episode ids, comma-separated.")] = None,
    seeds: Annotated[str, typer.Option(help="Scene seeds, comma-separated.")] = "0",
    side: Annotated[str, typer.Option(help="source, target or both.")] = "both",
    base_url: Annotated[str | None, typer.Option(help="OpenAI-compatible endpoint.")] = None,
    cache_dir: Annotated[Path | None, typer.Option(help="LLM response cache folder (a subfolder per model).")] = None,
    replay: Annotated[bool, typer.Option(help="Answer from the cache only; fail on a miss.")] = False,
    out: Annotated[Path, typer.Option(help="Run folder: a translations.jsonl per model, table10.md.")] = Path(
        "runs/translation"
    ),
    resume: Annotated[bool, typer.Option(help="Continue a run that was stopped.")] = False,
) -> None:
    """Table 10: each scene's symbolic state read from its three views alone; precision, recall, F1."""
    from nesycr.bench.plan import load_configs
    from nesycr.bench.translation import SceneTranslation, plan_scenes, run_translations, translation_table
    from nesycr.reasoning.llm.standin import STANDIN_MODEL
    from nesycr.reasoning.registry import make_reasoner

    console = Console()
    models = parse_models(model)
    if STANDIN_MODEL in models:
        raise typer.BadParameter(
            f"--model {STANDIN_MODEL}: the stand-in reads states from the prompt's text and cannot read "
            "images; Table 10 needs a model that sees the views"
        )
    seed_list = [check_seed(s, "--seeds") for s in parse_ints(seeds, "--seeds")]
    if not seed_list:
        raise typer.BadParameter("--seeds names no seed; give at least one, e.g. --seeds 0")
    check_folder(out, "--out")
    try:
        files = load_configs(configs, cell=parse_cell(category))
        wanted = parse_ints(episodes, "--episodes") if episodes else None
        scenes = plan_scenes(files, seed_list, parse_sides(side), wanted)
        if not scenes:
            what = f"--episodes {episodes} selects no episode of {configs}" if episodes else f"{configs} has no episode"
            raise typer.BadParameter(what)
        runs = []
        for name in models:
            options = {"model": name, **({"base_url": base_url} if base_url else {})}
            if cache_dir is not None:
                options["cache_dir"] = str(cache_dir / model_folder(name))
            if replay:
                options["cache_mode"] = "replay"
            reasoner = make_reasoner("llm", **options)
            if not reasoner.reads_images:
                raise typer.BadParameter(
                    f"--model {name} is sent no images (NESYCR_LLM_IMAGES=0): Table 10 reads states from the views"
                )
            console.rule(f"{name}: {len(scenes)} scenes")

            def show(line: SceneTranslation, name: str = name) -> None:
                said = f"{len(line.predicted)} atoms, {len(line.observed)} observed"
                console.print(f"{name} {line.key}: " + (f"[red]failed[/red] {line.error}" if line.error else said))

            lines = run_translations(scenes, reasoner, name, out / model_folder(name), resume=resume, progress=show)
            keys = {s.key for s in scenes}
            runs.append((name, [line for line in lines if line.key in keys]))
    except NesycrError as error:
        console.print(f"[red]error:[/red] {error}")
        raise typer.Exit(2) from None
    table = translation_table(runs)
    (out / TABLE_FILE).write_text(table)
    console.print(table)
    console.print(f"written to {out / TABLE_FILE}")


def register(app: typer.Typer) -> None:
    app.command("translate")(translate_command)
