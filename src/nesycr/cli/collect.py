"""`nesycr collect`: record expert demonstrations for a config file, a selection of it, or the grid.

Each demonstration goes to `OUT/<config>/episode_<id>_<side>_seed_<seed>/` (manifest.json +
frames), the layout `nesycr bench --demo-dir OUT` and `nesycr run --demo-dir OUT` read, so a
collection is reused there. A folder that already holds a manifest is skipped unless
`--overwrite`, so an interrupted collection resumes where it stopped. The command exits with
status 1 when any expert run failed: such demonstrations are still written, marked failed in
their manifest.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from nesycr.cli.choices import check_folder, check_seed, parse_cell
from nesycr.env.config import ConfigFile, EpisodeConfig, Side
from nesycr.errors import ConfigError, NesycrError
from nesycr.vocabulary import Cell

SIDE_CHOICES = ("source", "target", "both")


def parse_selection(text: str) -> list[tuple[int, int | None]]:
    """ "3", "0:5", "2:", "1,4,7:9" -> half-open episode-id ranges (stop None = to the end)."""
    ranges: list[tuple[int, int | None]] = []
    for raw in text.split(","):
        item = raw.strip()
        try:
            if ":" in item:
                start_text, stop_text = item.split(":", 1)
                start = int(start_text) if start_text.strip() else 0
                stop = int(stop_text) if stop_text.strip() else None
            else:
                start = int(item)
                stop = start + 1
        except ValueError:
            raise ConfigError(
                f"--episodes {text!r}: {item!r} is neither an episode id nor a range; write e.g. 3, 0:5, 2: or 1,4,7:9"
            ) from None
        if start < 0 or (stop is not None and stop <= start):
            raise ConfigError(f"--episodes {text!r}: the range {item!r} is empty or negative")
        ranges.append((start, stop))
    return ranges


def select_episodes(config: ConfigFile, selection: str | None) -> tuple[EpisodeConfig, ...]:
    """The file's episodes whose ids fall in the selection (all of them without one)."""
    if selection is None:
        return config.episodes
    ranges = parse_selection(selection)
    chosen = tuple(
        ep
        for ep in config.episodes
        if any(start <= ep.episode_id and (stop is None or ep.episode_id < stop) for start, stop in ranges)
    )
    if not chosen:
        ids = [ep.episode_id for ep in config.episodes]
        raise ConfigError(f"{config.name}: --episodes {selection!r} selects none of its episode ids {ids}")
    return chosen


def load_configs(path: Path | None, grid: bool, grid_seed: int, cell: Cell | None = None) -> tuple[ConfigFile, ...]:
    """A config file, every *.json of a folder, or (with --grid) our generated grid."""
    if grid == (path is not None):
        raise ConfigError("give either a config file (or folder of them) or --grid, not both and not neither")
    from nesycr.bench.plan import load_configs as load_source

    return load_source(path, grid_seed=grid_seed, cell=cell)


def parse_sides(choice: str) -> tuple[Side, ...]:
    if choice not in SIDE_CHOICES:
        raise ConfigError(f"--side {choice!r}: use one of {', '.join(SIDE_CHOICES)}")
    return (Side.SOURCE, Side.TARGET) if choice == "both" else (Side(choice),)


def scenarios(
    configs: tuple[ConfigFile, ...], selection: str | None, sides: tuple[Side, ...]
) -> Iterator[tuple[ConfigFile, EpisodeConfig, Side]]:
    for config in configs:
        for episode in select_episodes(config, selection):
            for side in sides:
                yield config, episode, side


def collect_command(
    config: Annotated[
        Path | None, typer.Argument(help="A config file (reference format) or a folder of them.")
    ] = None,
    grid: Annotated[bool, typer.Option("--grid", help="Record our generated grid instead of a file.")] = False,
    category: Annotated[
        str | None, typer.Option(help="The grid cell of CONFIG, e.g. obst_low (default: from its name or episodes).")
    ] = None,
    grid_seed: Annotated[int, typer.Option(help="Seed of the generated grid (with --grid).")] = 0,
    episodes: Annotated[
        str | None, typer.Option(help="Episode ids to record: 3, 0:5, 2: or 1,4,7:9 (default: all).")
    ] = None,
    side: Annotated[str, typer.Option(help="Which side of each episode: source, target or both.")] = "source",
    seed: Annotated[int, typer.Option(help="Scenario seed (the paper's benchmark uses 0 and 1).")] = 0,
    out: Annotated[Path, typer.Option(help="Folder for the demonstrations.")] = Path("demos"),
    images: Annotated[bool, typer.Option("--images/--no-images", help="Render the three views.")] = True,
    overwrite: Annotated[bool, typer.Option(help="Re-record folders that already hold a demonstration.")] = False,
) -> None:
    """Record scripted-expert demonstrations (keyframes, states, views) into OUT."""
    from nesycr.env.demonstration import demonstration_folder, is_saved, record_demonstration, save

    console = Console()
    check_seed(seed, "--seed")
    check_seed(grid_seed, "--grid-seed")
    check_folder(out, "--out")
    try:
        configs = load_configs(config, grid, grid_seed, parse_cell(category))
        chosen = list(scenarios(configs, episodes, parse_sides(side)))
    except NesycrError as error:
        console.print(f"[red]error:[/red] {error}")
        raise typer.Exit(2) from None
    failed: list[str] = []
    recorded = skipped = 0
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=console) as progress:
        bar = progress.add_task("collecting", total=len(chosen))
        for config_file, episode, which in chosen:
            folder = demonstration_folder(out, config_file.name, episode.episode_id, which, seed)
            label = f"{config_file.name} ep{episode.episode_id} {which.value}"
            progress.update(bar, description=label)
            if is_saved(folder) and not overwrite:
                skipped += 1
                progress.advance(bar)
                continue
            scenario = config_file.scenario(episode.episode_id, which, seed)
            demo = record_demonstration(scenario, frames_dir=folder if images else None, config_name=config_file.name)
            save(demo, folder)
            recorded += 1
            if not demo.result.success:
                failed.append(f"{label}: {demo.result.error or demo.result.subtask_results}")
            progress.advance(bar)
    summary = Table(title=f"demonstrations in {out}")
    for column in ("recorded", "skipped (already there)", "expert failed"):
        summary.add_column(column, justify="right")
    summary.add_row(str(recorded), str(skipped), str(len(failed)))
    console.print(summary)
    for line in failed:
        console.print(f"[red]failed[/red] {line}")
    if failed:
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    app.command("collect")(collect_command)
