"""`nesycr render`: the three views of an episode's initial scene, plain and name-tagged, as PNG."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from nesycr.cli.choices import check_folder, check_seed, parse_cell
from nesycr.cli.collect import parse_sides
from nesycr.env.config import load_config_file
from nesycr.errors import NesycrError


def render_command(
    config: Annotated[Path, typer.Argument(help="A config file in the reference format.")],
    category: Annotated[
        str | None, typer.Option(help="The grid cell of CONFIG, e.g. obst_low (default: from its name or episodes).")
    ] = None,
    episode: Annotated[int, typer.Option(help="The episode id.")] = 0,
    side: Annotated[str, typer.Option(help="source, target or both.")] = "source",
    seed: Annotated[int, typer.Option(help="Scenario seed.")] = 0,
    out: Annotated[Path, typer.Option(help="Folder for the PNG files.")] = Path("renders"),
) -> None:
    """Write <config>_ep<id>_<side>_<view>.png and ..._<view>_tagged.png for top, front and back."""
    from nesycr.env.scenario import render_initial_views

    console = Console()
    check_seed(seed, "--seed")
    check_folder(out, "--out")
    try:
        config_file = load_config_file(config, cell=parse_cell(category))
        written: list[Path] = []
        for which in parse_sides(side):
            scenario = config_file.scenario(episode, which, seed)
            prefix = f"{config_file.name}_ep{episode}_{which.value}"
            written.extend(render_initial_views(scenario, out, prefix=prefix))
    except NesycrError as error:
        console.print(f"[red]error:[/red] {error}")
        raise typer.Exit(2) from None
    for path in written:
        console.print(str(path))


def register(app: typer.Typer) -> None:
    app.command("render")(render_command)
